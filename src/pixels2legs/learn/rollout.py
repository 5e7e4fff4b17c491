"""Hierarchical episodes: the HL on a grid of LL steps, the LL and PMTG every step, as one program.

How the HL's timing maps onto the program. An episode is a ``lax.while_loop`` over *blocks* of
``Schedule.block`` LL steps; each block starts with one HL pass (depth rays and CNN) for every
env of the batch, then runs an inner ``lax.scan`` of the LL, PMTG and physics for ``block``
steps. The HL therefore runs once per block, never per step: an env whose command is not yet
due keeps it (and the HL's memory, with ``hl_memory``) and the new HL output is dropped (a
select, which is cheap: the cost is the HL pass itself). The loop stops as soon as every env of
the batch has finished, but a block always runs whole: where the episode's length is no multiple
of the block, envs that finish inside a block stay frozen to its end (1000 steps at period 300
cost 1200). No per-step history is kept: memory grows with the batch, not with the episode
length.

- Fixed period P (1, 50, 150, 300): block = P, and every HL pass is used.
- Held (``--hl-hold P``, an option): the variable schedule with the HL's duration output held at
  P (``policy.held``), so the HL decides every P steps as at a fixed period P. Periods and the
  variable schedule then share one program (``sweep --variant``), at the variable one's HL cost.
- Variable: block = ``grid`` (50 by default). The HL's first output u in [-1, 1] gives a
  duration d = 50 + 250 (u + 1) / 2 LL steps, rounded to the nearest multiple of the grid, so
  d is one of 50, 100, ..., 300 (1.7 to 10 Hz) and the HL decides exactly when its own duration
  runs out. The paper's range survives whole; only its resolution is 50 steps (0.1 s), which
  matches its own finding that fixed periods of 50, 150 and 300 all learn. A finer grid
  (``--hl-grid 10``) gives 26 durations at five times the HL cost.

``Schedule.block`` is also the lower bound of the HL cost: one pass per ``block`` steps for every
env, used or not. The flat CNN is a period-1 schedule whose "HL" is its convolutional feature.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
from flax import struct

from pixels2legs.envs import pmtg, robot, tasks
from pixels2legs.learn import ars, policy
from pixels2legs.envs.world import EnvState, World
from pixels2legs.precision import precise

MIN_DURATION, MAX_DURATION = 50, 300
FIXED_PERIODS = (1, 50, 150, 300)


@dataclasses.dataclass(frozen=True)
class Schedule:
    hl_period: str | int = "variable"  # "variable" or one of FIXED_PERIODS
    grid: int = 50  # LL steps between HL passes of the variable schedule
    unroll: int = 1  # LL steps per turn of the block's scan (a speed setting)

    def __post_init__(self):
        if self.hl_period != "variable" and self.hl_period not in FIXED_PERIODS:
            raise ValueError(f"HL period {self.hl_period!r} is not variable or one of "
                             f"{', '.join(map(str, FIXED_PERIODS))}")
        if self.hl_period == "variable" and not 1 <= self.grid <= MIN_DURATION:
            raise ValueError(f"HL grid {self.grid} must lie in [1, {MIN_DURATION}] LL steps")
        if self.unroll < 1:
            raise ValueError(f"scan unroll {self.unroll} must be at least 1 LL step")

    @property
    def variable(self) -> bool:
        return self.hl_period == "variable"

    @property
    def block(self) -> int:
        return self.grid if self.variable else int(self.hl_period)


def parse_period(text: str) -> str | int:
    """An HL period from the command line: "variable" or one of FIXED_PERIODS."""
    if text != "variable" and not text.isdigit():
        raise ValueError(f"HL period {text!r} is not variable or one of "
                         f"{', '.join(map(str, FIXED_PERIODS))}")
    return text if text == "variable" else int(text)


def duration_steps(unit, grid: int):
    """The HL's duration output in [-1, 1] as LL steps on the grid, in [50, 300]."""
    steps = MIN_DURATION + (jnp.clip(unit, -1.0, 1.0) + 1.0) / 2.0 * (MAX_DURATION - MIN_DURATION)
    every = durations(grid)
    return jnp.clip(jnp.round(steps / grid) * grid, every[0], every[-1]).astype(jnp.int32)


def durations(grid: int) -> range:
    """The durations in LL steps that ``duration_steps`` gives on ``grid``."""
    return range(math.ceil(MIN_DURATION / grid) * grid, (MAX_DURATION // grid) * grid + 1, grid)


def duration_unit(steps: int) -> float:
    """The HL's duration output in [-1, 1] that ``duration_steps`` turns into ``steps``."""
    return 2.0 * (steps - MIN_DURATION) / (MAX_DURATION - MIN_DURATION) - 1.0


def ll_control(tg: pmtg.PMTGState, ll_out, dt: float):
    """Motor targets (TG targets plus residuals) and the advanced TG from the LL's outputs."""
    params = pmtg.params_from_action(ll_out[robot.NUM_MOTORS:])
    targets, tg = pmtg.step(tg, params, dt)
    return targets + policy.RESIDUAL_SCALE * ll_out[:robot.NUM_MOTORS], tg


@struct.dataclass
class Walker:
    """One env's episode in progress."""

    env: EnvState
    tg: pmtg.PMTGState
    command: jax.Array  # the HL's last command
    memory: jax.Array  # the HL's memory from its last decision ((0,) without hl_memory)
    until_hl: jax.Array  # LL steps before the HL decides again
    episode_return: jax.Array
    decisions: jax.Array  # HL decisions taken
    sums: ars.ObservationSums  # of the raw observations the policy saw


@struct.dataclass
class Episodes:
    """Per-env results, shaped (directions, episodes)."""

    returns: jax.Array
    length: jax.Array  # LL steps lived
    reason: jax.Array  # world.Reason
    progress: jax.Array
    distance_to_goal: jax.Array
    decisions: jax.Array
    sums: ars.ObservationSums
    blocks: jax.Array  # blocks the batch ran before every episode had ended
    world: World  # each episode's world (for pictures; unused outputs cost nothing under jit)
    path: jax.Array | None  # (..., blocks, 4): x, y, 1 where the HL decided, and the trunk's
    # yaw, at each block's start; NaN after the end


class Hierarchy:
    """A task, a policy and a schedule: ``run(params, normalizer, keys) -> Episodes``."""

    def __init__(self, task: tasks.Task, pol: policy.Policy, schedule: Schedule):
        if task.camera.resolution != pol.config.resolution:
            raise ValueError(f"policy {pol.config.kind!r} needs a {pol.config.resolution}x"
                             f"{pol.config.resolution} image; the task's camera gives "
                             f"{task.camera.resolution}")
        if not pol.config.hierarchical and schedule.block != 1:
            raise ValueError(f"the flat cnn policy acts every step; HL period "
                             f"{schedule.hl_period} applies to hierarchical policies only")
        self.task, self.policy, self.schedule = task, pol, schedule
        self.dt = float(task.model.opt.timestep)
        self.num_blocks = math.ceil(task.max_steps / schedule.block)

    @property
    def obs_dim(self) -> int:
        return self.task.task_obs_dim + policy.LL_ROBOT_INPUTS + policy.TG_INPUTS

    def observe(self, walker: Walker) -> jax.Array:
        """Raw observation: task input, then the LL's robot and TG inputs."""
        env = walker.env
        return jnp.concatenate([env.task_obs, robot.ll_observation(env.data),
                                pmtg.observation(walker.tg)])

    def start(self, key) -> Walker:
        dim = self.obs_dim
        return Walker(env=self.task.reset(key), tg=pmtg.init(),
                      command=jnp.zeros(self.policy.command_dim),
                      memory=self.policy.initial_memory(), until_hl=jnp.int32(0),
                      episode_return=jnp.float32(0), decisions=jnp.int32(0),
                      sums=ars.ObservationSums(jnp.float32(0), jnp.zeros(dim), jnp.zeros(dim)))

    def think(self, params, norm: ars.Normalizer, walker: Walker) -> policy.HighOutput:
        """One HL pass: the depth image and the HL network."""
        task_obs = norm(self.observe(walker))[:self.task.task_obs_dim]
        return self.policy.high(params, self.task.depth(walker.env), task_obs, walker.memory)

    def act(self, params, norm: ars.Normalizer, walker: Walker):
        """One LL step without the physics: (motor targets, advanced TG, raw observation)."""
        ctrl, tg = self.low_level(params, norm, walker.env.data, walker.tg, walker.command)
        return ctrl, tg, self.observe(walker)

    def low_level(self, params, norm: ars.Normalizer, data, tg: pmtg.PMTGState, command):
        """(motor targets, advanced TG) of the LL following ``command`` from ``data``; the LL
        reads no task input, so any MJX data of the robot will do (flat ground included)."""
        raw = jnp.concatenate([robot.ll_observation(data), pmtg.observation(tg)])
        ll_norm = jax.tree.map(lambda x: x[self.task.task_obs_dim:], norm)
        return ll_control(tg, self.policy.low(params, command, ll_norm(raw)), self.dt)

    def duration(self, out: policy.HighOutput) -> jax.Array:
        """LL steps until the HL decides again after ``out``: its own choice, or the period."""
        if self.schedule.variable:
            return duration_steps(out.duration, self.schedule.grid)
        return jnp.full(jnp.shape(out.duration), self.schedule.block, jnp.int32)

    def decide(self, params, norm: ars.Normalizer, walker: Walker) -> tuple[Walker, jax.Array]:
        """The HL pass at a block start; returns the walker and whether it took a decision."""
        out = self.think(params, norm, walker)
        due = (walker.until_hl <= 0) & ~walker.env.done
        duration = self.duration(out)
        walker = walker.replace(command=jnp.where(due, out.command, walker.command),
                                memory=jnp.where(due, out.memory, walker.memory),
                                until_hl=jnp.where(due, duration, walker.until_hl),
                                decisions=walker.decisions + due)
        return walker, due

    def ll_step(self, params, norm: ars.Normalizer, walker: Walker) -> Walker:
        ctrl, tg, raw = self.act(params, norm, walker)
        alive = ~walker.env.done
        env = self.task.step(walker.env, ctrl)
        live = alive.astype(jnp.float32)
        sums = ars.ObservationSums(walker.sums.count + live, walker.sums.total + live * raw,
                                   walker.sums.squares + live * raw ** 2)
        return walker.replace(env=env, tg=jax.tree.map(lambda a, b: jnp.where(alive, b, a),
                                                       walker.tg, tg),
                              until_hl=walker.until_hl - 1,
                              episode_return=walker.episode_return + env.reward, sums=sums)

    def block(self, params, norm, walker: Walker):
        walker, due = self.decide(params, norm, walker)
        data = walker.env.data
        mark = jnp.concatenate([robot.trunk_xy(data), due[None].astype(jnp.float32),
                                robot.trunk_yaw(data)[None]])
        mark = jnp.where(walker.env.done, jnp.nan, mark)

        def one(w, _):
            return self.ll_step(params, norm, w), None

        walker, _ = jax.lax.scan(one, walker, length=self.schedule.block,
                                 unroll=self.schedule.unroll)
        return walker, mark

    @precise
    def run(self, params, norm: ars.Normalizer, keys, trace: bool = False,
            horizon=None) -> Episodes:
        """Episodes for ``params`` with a leading axis D and ``keys`` (D, E) of worlds, cut
        after the block that reaches ``horizon`` LL steps (traced; default: whole episodes).
        A cut episode keeps what it earned and reports ``Reason.RUNNING``."""
        def over_batch(f):
            return jax.vmap(jax.vmap(f, (None, None, 0)), (0, None, 0))

        walkers = jax.vmap(jax.vmap(self.start))(keys)
        path = jnp.full(keys.shape[:2] + (self.num_blocks, 4), jnp.nan) if trace else None
        horizon = self.task.max_steps if horizon is None else horizon

        def running(carry):
            i, w, _ = carry
            return ((i < self.num_blocks) & (i * self.schedule.block < horizon)
                    & ~jnp.all(w.env.done))

        def advance(carry):
            i, w, p = carry
            w, mark = over_batch(self.block)(params, norm, w)
            if trace:
                p = p.at[:, :, i].set(mark)
            return i + 1, w, p

        blocks, walkers, path = jax.lax.while_loop(running, advance,
                                                   (jnp.int32(0), walkers, path))
        return summarize(walkers, blocks, path)


def summarize(walkers: Walker, blocks, path) -> Episodes:
    env = walkers.env
    return Episodes(returns=walkers.episode_return, length=env.step, reason=env.metrics.reason,
                    progress=env.metrics.progress, distance_to_goal=env.metrics.distance_to_goal,
                    decisions=walkers.decisions, sums=walkers.sums, blocks=blocks, world=env.world,
                    path=path)
