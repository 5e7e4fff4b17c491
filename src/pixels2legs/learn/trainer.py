"""The training program: one ARS iteration over the whole population as one jitted XLA program.

``TrainConfig`` is the resolved configuration of a run (frozen dataclasses with working
defaults). ``Trainer`` builds, once per program-shaping part of a config, the task, the policy,
the hierarchical rollout, the optimizer strategy (``optimizers``) and ``iteration(state) ->
(state, IterationLog)``: ask, every perturbation's episodes, tell and the observation statistics,
all in one program; it keeps the programs compiled for it (``program``), so they live as long as
the trainer does. ``Trainers`` holds the trainers of the last few program shapes; ``iterate``
runs a program against an iteration count and a wall-clock budget. The population
(directions x 2 signs x episodes envs) is sharded along its direction axis with ``jax.sharding``
over every device JAX sees (all hosts' under ``jax.distributed``) or the first ``devices`` of
them; on one device the constraint is a no-op.
"""

from __future__ import annotations

import dataclasses
import time

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct
from jax.flatten_util import ravel_pytree
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from pixels2legs.envs import maze, tasks, world
from pixels2legs.learn import (ars, curriculum, hl_rule, optimizers, policy, rollout,
                               xla_options)
from pixels2legs.envs.world import Reason
from pixels2legs.precision import precise


@dataclasses.dataclass(frozen=True)
class TrainConfig:
    task: str = "cliff"
    policy: policy.PolicyConfig = policy.PolicyConfig()
    schedule: rollout.Schedule = rollout.Schedule()
    ars: ars.ARSConfig = ars.ARSConfig()
    max_steps: int = world.MAX_STEPS
    curriculum: curriculum.Curriculum = curriculum.Curriculum()
    seed: int = 0
    iterations: int = 200
    checkpoint_every: int = 10
    ll_from: str | None = None  # checkpoint whose LL is loaded
    finetune_ll: bool = False  # train the loaded LL instead of freezing it
    keep_ll_stats: bool = False  # a fine-tuned LL keeps its loaded input statistics
    ll_noise_scale: float = 1.0  # the LL's ARS directions times this (1: the paper's one nu)
    task_frame: str = "world"  # axes of the HL's task input, where the task has one
    hl_start: str = "fresh"  # how the HL starts: one of hl_rule.HL_STARTS
    pillars: int | None = None  # pillars in a maze task's arena (None: the task's own)
    goal_distance: float | None = None  # goal finding: goals this far off, any direction
    goal_reward: str = "paper"  # goal finding's reward weight w: one of maze.GOAL_REWARDS
    init_from: str | None = None  # checkpoint whose whole policy and statistics the run starts at

    def __post_init__(self):
        if self.task not in tasks.names():
            raise ValueError(f"unknown task {self.task!r}; choose one of "
                             f"{', '.join(tasks.names())}")
        if self.task_frame != "world" and not has_task_frame(self.task):
            raise ValueError(f"--task-frame {self.task_frame}: the {self.task} task has no "
                             "task input to turn; leave --task-frame out")
        if not self.policy.hierarchical and self.schedule.hl_period == "variable":
            object.__setattr__(self, "schedule", rollout.Schedule(hl_period=1))  # its default
        for name, value, least in (("max steps", self.max_steps, 1),
                                   ("iterations", self.iterations, 0),
                                   ("checkpoint every", self.checkpoint_every, 1)):
            if value < least:
                raise ValueError(f"{name} {value} must be at least {least}")
        self._check_pillars()
        self._check_goal()
        self._check_init_from()
        if self.finetune_ll and self.ll_from is None:
            raise ValueError("--finetune-ll needs --ll-from CHECKPOINT")
        if self.keep_ll_stats and not self.finetune_ll:
            raise ValueError("--keep-ll-stats: a frozen LL (or none) keeps its statistics "
                             "anyway; add --ll-from CHECKPOINT --finetune-ll or leave it out")
        self._check_ll_noise_scale()
        self._check_hl_start()
        self._check_hl_hold()
        optimizers.check(self.ars.optimizer)

    def _check_pillars(self) -> None:
        if self.pillars is None:
            return
        if not has_task_frame(self.task):
            raise ValueError(f"--pillars {self.pillars}: the {self.task} task has no pillars; "
                             "leave --pillars out")
        if self.pillars < 0:
            raise ValueError(f"--pillars {self.pillars} must not be negative (0: an open arena)")

    def _check_goal(self) -> None:
        if self.goal_reward not in maze.GOAL_REWARDS:
            raise ValueError(f"--goal-reward {self.goal_reward!r} is not one of "
                             f"{', '.join(maze.GOAL_REWARDS)}")
        if self.goal_reward != "paper" and self.task != "goal":
            raise ValueError(f"--goal-reward {self.goal_reward}: only goal finding has a goal, "
                             f"not {self.task}; leave --goal-reward out")
        if self.goal_distance is None:
            return
        if self.task != "goal":
            raise ValueError(f"--goal-distance {self.goal_distance}: only goal finding has a "
                             f"goal, not {self.task}; leave --goal-distance out")
        if self.pillars != 0:
            raise ValueError(f"--goal-distance {self.goal_distance} draws goals in the open "
                             "arena; add --pillars 0")

    def _check_init_from(self) -> None:
        if self.init_from is None:
            return
        if self.hl_start != "fresh":
            raise ValueError(f"--init-from {self.init_from} gives the HL; leave out --hl-start "
                             f"{self.hl_start}")
        if self.policy.latent_active is not None:
            raise ValueError(f"--init-from {self.init_from} takes every weight as saved; leave "
                             "out --latent-active")

    def _check_ll_noise_scale(self) -> None:
        if not 0 < self.ll_noise_scale < float("inf"):
            raise ValueError(f"--ll-noise-scale {self.ll_noise_scale} must be a positive number")
        if self.ll_noise_scale != 1.0 and self.ll_from is not None and not self.finetune_ll:
            raise ValueError(f"--ll-noise-scale {self.ll_noise_scale}: the loaded LL is frozen "
                             "and gets no noise; add --finetune-ll or leave the scale out")

    def _check_hl_start(self) -> None:
        if self.hl_start not in hl_rule.HL_STARTS:
            raise ValueError(f"--hl-start {self.hl_start!r} is not one of "
                             f"{', '.join(hl_rule.HL_STARTS)}")
        if self.hl_start == "fresh":
            return
        if not has_task_frame(self.task):
            raise ValueError(f"--hl-start {self.hl_start} steers between pillars; the "
                             f"{self.task} task has none (use maze or goal)")
        if self.ll_from is None:
            raise ValueError(f"--hl-start {self.hl_start} needs an LL that walks: add --ll-from "
                             "CHECKPOINT (or a shipped policy, e.g. --ll-from cliff)")
        if self.policy.latent_dim < 2:
            raise ValueError(f"--hl-start {self.hl_start} steers in a latent of at least 2 "
                             f"dimensions; this run has {self.policy.latent_dim}")
        if self.policy.latent_active is not None:
            raise ValueError(f"--hl-start {self.hl_start} fits every command dimension; leave "
                             "out --latent-active (use --latent-dim)")

    def _check_hl_hold(self) -> None:
        hold, schedule = self.policy.hl_hold, self.schedule
        if hold is None:
            return
        if not schedule.variable:
            raise ValueError(f"--hl-hold {hold} holds the variable schedule's duration; leave "
                             f"out --hl-period {schedule.hl_period} (or --hl-hold)")
        every = rollout.durations(schedule.grid)
        if hold not in every:
            raise ValueError(f"--hl-hold {hold} must be a multiple of --hl-grid {schedule.grid} "
                             f"from {every[0]} to {every[-1]} LL steps")
        for flag, value, default in (("--init-from", self.init_from, None),
                                     ("--hl-start", self.hl_start, "fresh")):
            if value != default:
                raise ValueError(f"{flag} {value} sets the HL's duration weights; leave out "
                                 f"--hl-hold {hold}")

    # the parts of a config that shape the compiled program
    PROGRAM_FIELDS = ("task", "policy", "schedule", "ars", "max_steps", "curriculum",
                      "task_frame", "pillars", "goal_distance", "goal_reward")

    @property
    def program(self) -> tuple:
        """The parts of the config that shape the compiled program (the policy's active
        latent dimensions and held duration do not: like the seed, they only set the starting
        state)."""
        parts = {name: getattr(self, name) for name in self.PROGRAM_FIELDS}
        parts["policy"] = dataclasses.replace(self.policy, latent_active=None, hl_hold=None)
        return tuple(parts.values())

    @property
    def program_config(self) -> TrainConfig:
        """This config with every field that does not shape the program at its default."""
        return TrainConfig(**dict(zip(self.PROGRAM_FIELDS, self.program)))

    @property
    def scoring(self) -> TrainConfig:
        """This config as its policies are scored (``evaluate``, a sweep's scores): on the
        paper's reward, whatever reward it trains on."""
        return dataclasses.replace(self, goal_reward="paper")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        """A config from ``to_dict``'s form; fields left out (also inside the parts) keep
        their defaults, so a preset names only what it changes."""
        data = dict(data)
        data["policy"] = policy.PolicyConfig(**data.get("policy", {}))
        data["schedule"] = rollout.Schedule(**data.get("schedule", {}))
        data["ars"] = ars.ARSConfig(**data.get("ars", {}))
        data["curriculum"] = curriculum.Curriculum(**data.get("curriculum", {}))
        return cls(**data)


@struct.dataclass
class IterationLog:
    mean_return: jax.Array
    max_return: jax.Array
    mean_length: jax.Array
    env_steps: jax.Array  # LL steps lived by the whole population this iteration
    computed_steps: jax.Array  # LL steps the program ran (finished envs wait for the last one)
    mean_decisions: jax.Array  # HL decisions per episode
    reasons: jax.Array  # (len(Reason),) share of episodes ending for each reason
    horizon: jax.Array  # LL steps at which the episodes were cut (the curriculum's)


def has_task_frame(name: str) -> bool:
    """Whether the task called ``name`` has a task input whose frame can be chosen."""
    return hasattr(tasks.default_config(name), "task_frame")


def make_task(config: TrainConfig) -> tasks.Task:
    """The config's task with its episode length, the camera resolution the policy reads and,
    where it has a task input, that input's frame, the number of pillars (None: the task's
    own), and goal finding's goal distance (None: the corners) and reward."""
    name = config.task
    cam = dataclasses.replace(tasks.default_config(name).camera,
                              resolution=config.policy.resolution)
    maze_settings = {"task_frame": config.task_frame} if has_task_frame(name) else {}
    if config.pillars is not None:
        maze_settings["num_pillars"] = config.pillars
    if config.goal_distance is not None:
        maze_settings["goal_distance"] = config.goal_distance
    if config.goal_reward != "paper":
        maze_settings["goal_reward"] = config.goal_reward
    return tasks.make(name, max_steps=config.max_steps, camera=cam, **maze_settings)


class Trainer:
    """Everything compiled for one ``TrainConfig.program``; use ``trainer_for(config)``.

    ``hierarchy_type`` swaps in another rollout (the profile's variants that leave a stage out);
    ``devices`` shards the population over the first that many devices (default: all);
    ``xla`` names the set of XLA options its programs compile with (``xla_options.SETS``).
    """

    def __init__(self, config: TrainConfig, hierarchy_type: type = rollout.Hierarchy,
                 devices: int | None = None, xla: str = xla_options.DEFAULT):
        self.config = config
        self.compiler_options = xla_options.compiler_options(xla)
        self.task = make_task(config)
        self.policy = policy.Policy(config.policy, self.task.task_obs_dim)
        self.hierarchy = hierarchy_type(self.task, self.policy, config.schedule)
        self.strategy = optimizers.make(config.ars)
        self.template = self.policy.init(jax.random.key(0))
        _, self.unravel = ravel_pytree(self.template)
        if devices is not None and not 1 <= devices <= jax.device_count():
            raise ValueError(f"{devices} devices asked for, but JAX sees {jax.device_count()}")
        self.mesh = Mesh(np.array(jax.devices()[:devices]), ("population",))
        devices = self.mesh.size
        if config.ars.population % devices:
            raise ValueError(f"population 2 x {config.ars.directions} directions does not split "
                             f"over {devices} devices; use a multiple of {devices} directions")
        self.iteration = self.jit(self._iteration, donate_argnums=0)
        # (params, normalizer, keys, trace) -> Episodes, traced once per trainer
        self.episodes = self.jit(self.hierarchy.run, static_argnums=3)
        self._programs: dict = {}
        self.compile_seconds = 0.0

    def compiled(self, state: ars.ARSState):
        """The iteration compiled ahead of time for ``state``'s shapes (once per trainer)."""
        program, self.compile_seconds = self.program(
            "iteration", lambda: self.iteration.lower(state).compile())
        return program

    def program(self, key, build):
        """(``build()``'s program, the seconds it took), built once per ``key`` and kept for
        this trainer's lifetime: what its sweeps and scores compile lives with it."""
        if key not in self._programs:
            began = time.perf_counter()
            self._programs[key] = build(), time.perf_counter() - began
        return self._programs[key]

    def jit(self, function, **kwargs):
        """``jax.jit`` with this trainer's XLA options."""
        return jax.jit(function, compiler_options=self.compiler_options or None, **kwargs)

    @property
    def envs(self) -> int:
        return self.config.ars.population * self.config.ars.episodes

    def ravel(self, params) -> jax.Array:
        return ravel_pytree(params)[0]

    def per_level(self, params, high: float, low: float) -> jax.Array:
        """A flat vector shaped like ``params``: ``high`` on the HL's coordinates, ``low`` on
        the LL's."""
        return self.ravel({"high": jax.tree.map(lambda x: jnp.full_like(x, high), params["high"]),
                           "low": jax.tree.map(lambda x: jnp.full_like(x, low), params["low"])})

    def initial_state(self, seed: int, ll_params=None, freeze_ll: bool = False,
                      ll_stats: ars.RunningStats | None = None,
                      ll_noise_scale: float = 1.0, keep_ll_stats: bool = False,
                      latent_active: int | None = None,
                      hl_hold: int | None = None) -> ars.ARSState:
        """A fresh ARS state; ``ll_params`` replaces the LL (frozen with ``freeze_ll``), whose
        directions are ``ll_noise_scale`` times the HL's; ``ll_stats`` become the LL's input
        statistics, which stay fixed where the LL is frozen or with ``keep_ll_stats``. With
        ``latent_active`` (a run's ``--latent-active``) the weights of the other command
        dimensions start and stay at zero, and with ``hl_hold`` (``--hl-hold``) the HL's
        duration output at that many LL steps (``policy.held``)."""
        params = self.policy.init(jax.random.key(seed))
        if ll_params is not None:
            params = {**params, "low": jax.tree.map(jnp.asarray, ll_params)}
        held = self.ravel(policy.held(params, dataclasses.replace(
            self.config.policy, latent_active=latent_active, hl_hold=hl_hold)))
        unit = None if hl_hold is None else rollout.duration_unit(hl_hold)
        theta = jnp.where(held, self.ravel(policy.held_values(params, unit)), self.ravel(params))
        trainable = (self.per_level(params, 1.0, 0.0 if freeze_ll else 1.0) > 0) & ~held
        scale = self.per_level(params, 1.0, ll_noise_scale)
        horizon = self.config.curriculum.first(self.config.max_steps, self.config.schedule.block)
        state = self.strategy.init(theta, jax.random.key_data(jax.random.key(seed + 1)),
                                   self.hierarchy.obs_dim, trainable, horizon, scale)
        if ll_stats is not None:
            state = transplant_ll_stats(state, ll_stats, self.task.task_obs_dim,
                                        freeze_ll or keep_ll_stats)
        return state

    def shard(self, x):
        return jax.lax.with_sharding_constraint(
            x, NamedSharding(self.mesh, PartitionSpec("population")))

    def replicated(self, tree):
        """``tree`` on every device of the mesh, as the iteration leaves its state: inputs
        placed alike (trained or restored from a checkpoint) share one compiled program."""
        return jax.device_put(tree, NamedSharding(self.mesh, PartitionSpec()))

    def _iteration(self, state: ars.ARSState):
        return self.step(state, self.config.ars.rates)

    @precise
    def step(self, state: ars.ARSState, rates: ars.Rates):
        """One iteration of the strategy with ``rates`` in place of the config's step size and
        noise."""
        cfg = self.config.ars
        k_worlds = jax.random.fold_in(state.key, 1)
        population, deltas, state = self.strategy.ask(state, rates)
        worlds = jax.random.split(k_worlds, (cfg.directions, cfg.episodes))
        keys = self.shard(jnp.concatenate([worlds, worlds]))  # + and - twins share worlds
        params = jax.vmap(self.unravel)(self.shard(population))
        horizon = state.horizon
        episodes = self.hierarchy.run(params, ars.normalizer(state.obs), keys, horizon=horizon)
        state = self.strategy.tell(state, deltas, jnp.mean(episodes.returns, axis=1), rates)
        state = self.strategy.observe(state, episodes.sums)
        state = state.replace(horizon=self.config.curriculum.next(
            horizon, curriculum.survived_share(episodes.reason), self.config.max_steps,
            self.config.schedule.block))
        return state, iteration_log(episodes, self.config.schedule.block, horizon)


def iteration_log(episodes: rollout.Episodes, block: int, horizon) -> IterationLog:
    reasons = jax.nn.one_hot(episodes.reason.reshape(-1), len(Reason)).mean(axis=0)
    return IterationLog(mean_return=jnp.mean(episodes.returns),
                        max_return=jnp.max(jnp.mean(episodes.returns, axis=1)),
                        mean_length=jnp.mean(episodes.length),
                        env_steps=jnp.sum(episodes.length),
                        computed_steps=episodes.blocks * block * episodes.length.size,
                        mean_decisions=jnp.mean(episodes.decisions), reasons=reasons,
                        horizon=jnp.asarray(horizon, jnp.int32))


def transplant_ll_stats(state: ars.ARSState, source: ars.RunningStats, task_obs_dim: int,
                        freeze: bool) -> ars.ARSState:
    """Carry a loaded LL's input statistics (the last LL inputs of the observation)."""
    n = state.obs.mean.shape[0] - task_obs_dim
    obs = jax.tree.map(lambda mine, theirs: mine.at[task_obs_dim:].set(theirs[-n:]),
                       state.obs, source)
    frozen = state.obs_frozen.at[task_obs_dim:].set(freeze)
    return state.replace(obs=obs, obs_frozen=frozen)


class Trainers:
    """The trainers of the last ``size`` program shapes (with their compiled programs), so that
    runs of one shape share one compilation; ``clear`` lets them go."""

    def __init__(self, size: int = 8):
        self.size = size
        self._held: dict = {}

    def get(self, config: TrainConfig, devices: int | None = None,
            xla: str = xla_options.DEFAULT) -> Trainer:
        key = (config.program, devices, xla)
        trainer = self._held.pop(key, None) or self._build(config, devices, xla)
        self._held[key] = trainer  # the most recently used last
        while len(self._held) > self.size:
            self._held.pop(next(iter(self._held)))
        return trainer

    @staticmethod
    def _build(config: TrainConfig, devices: int | None, xla: str) -> Trainer:
        return Trainer(config.program_config, devices=devices, xla=xla)

    def clear(self) -> None:
        self._held.clear()


TRAINERS = Trainers()  # this process's; an app may hold its own


def trainer_for(config: TrainConfig, devices: int | None = None,
                xla: str = xla_options.DEFAULT) -> Trainer:
    """The trainer of ``config``'s program on the first ``devices`` devices (all by default)
    with XLA option set ``xla``, from ``TRAINERS``."""
    return TRAINERS.get(config, devices, xla)


def iterate(program, state, last: int, minutes: float | None = None):
    """Apply ``program`` (state -> (state, stats)) until the iteration reaches ``last`` or
    ``minutes`` of wall clock have passed. Yields ``(state, stats on the host, the iteration's
    seconds, out_of_time)``; a stacked state of sweep members counts by their shared iteration.
    """
    deadline = None if minutes is None else time.perf_counter() + 60.0 * minutes
    while int(np.max(state.iteration)) < last:
        began = time.perf_counter()
        state, stats = program(state)
        stats = jax.device_get(stats)
        seconds = time.perf_counter() - began
        out_of_time = deadline is not None and time.perf_counter() > deadline
        yield state, stats, seconds, out_of_time
        if out_of_time:
            return
