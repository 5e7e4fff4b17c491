"""A peer baseline: brax's own ARS (``brax.training.agents.ars``, a linear policy by design) on
our cliff through ``pixels2legs.learn.brax_env``, against our trainer's default hierarchical policy,
each for the same minutes of training, both scored on the same fresh worlds.

    python experiments/brax_ars.py [--minutes 10] [--brax-timesteps N] [--directions 1024]
        [--top 512] [--eval-episodes 256] [--small]

brax's ARS: flat observations (the LL's robot and TG inputs, no camera), the 15 LL outputs as
actions (zeros are the nominal trot, like our LL at its start), observations normalized, one
episode per perturbation of our episode length, our step size and noise. It stops at a number
of env steps, not a clock: unless ``--brax-timesteps`` is given, ``--minutes`` becomes as many
epochs as fit at the pace of a timed run of brax's wrapped env (``brax_pace``). An epoch always
computes whole episodes but counts only the steps lived, so the budget is those epochs' steps
times the share of its computed steps our trainer lived in its minutes (both start at the
nominal trot). Without that share brax trained twice the minutes asked (2026-12-21). The table
gives what brax ran. Our trainer, first: ``python -m pixels2legs.train --task cliff`` (the hrl
policy, default config) with ``--minutes``. Training seconds are the
iterations' own for both (ours as ``train`` logs them; brax's as its epochs times its last
epoch's time, brax's own walltime counting two compiles of its epoch); ``compile_s`` is the
rest. Both are then scored on ``--eval-episodes`` fresh worlds (``EVALUATION_SEED``)
of 12 s episodes, and the script checks that the two drew the same worlds. The two trainings
run one after the other: a call takes twice ``--minutes`` plus the compiles (brax compiles its
epoch twice, out of the persistent cache) and the evaluations.

Writes ``cliff.csv``, ``cliff.md`` (per trainer: iterations, env steps, training seconds, steps
per second, evaluation return and endings, with the card and date) and ``meta.json`` into
``experiments/results/brax_ars/`` (with ``--small``: ``experiments/work/small/brax_ars/``).
``--stop-after`` is refused: a brax run cannot be resumed.
"""

import json
import shutil
import time
import types

import jax
import jax.numpy as jnp
import numpy as np
from common import SMALL, Experiment, machine, parser

from pixels2legs.apps import train
from pixels2legs.envs import tasks, world
from pixels2legs.learn import ars, brax_env, policy, progress, runs
from pixels2legs.learn.evaluation import Evaluation, EVALUATION_SEED, summarize
from brax import envs  # noqa: I001  (after pixels2legs, which imports MJX quietly)
from brax.training.agents.ars import train as brax_ars

TASK = "cliff"
EVAL_SECONDS = 12.0
SMALL_SIZES = {"episode_length": 100, "eval_steps": 200, "eval_episodes": 4, "directions": 2,
               "top": 1, "brax_eval_envs": 2}  # --small: our trainer runs common.SMALL
SMALL_EPOCHS = int(SMALL[SMALL.index("--iterations") + 1])  # brax's, as many as ours
PACE_STEPS = 200  # steps of the timed run that turns --minutes into brax epochs


class EpochClock(envs.Wrapper):
    """When each of brax ARS's epochs began: it resets its batch of training envs once per
    epoch and device, and this notes the host's clock there (a host callback; it keeps brax's
    training program out of the persistent compilation cache)."""

    def __init__(self, env):
        super().__init__(env)
        self.times: list[float] = []

    def reset(self, rng):
        jax.debug.callback(self._tick)
        return self.env.reset(rng)

    def _tick(self):
        self.times.append(time.perf_counter())

    def epochs(self) -> list[float]:
        return self.times[::jax.local_device_count()]


def epoch_seconds(starts: list[float], end: float) -> float | None:
    """An epoch's time, compiles apart: brax compiles its epoch before the first and again
    before the second (its state's sharding changes), so from the second epoch's start on."""
    return (end - starts[1]) / (len(starts) - 1) if len(starts) >= 2 else None


def sizes(args) -> dict:
    """Episode lengths, evaluation and brax's population; ``dt``, the seconds of an LL step."""
    dt = float(tasks.make(TASK).model.opt.timestep)
    if args.small:
        return {**SMALL_SIZES, "dt": dt}
    return {"episode_length": world.MAX_STEPS, "eval_steps": round(EVAL_SECONDS / dt),
            "eval_episodes": args.eval_episodes, "directions": args.directions,
            "top": args.top, "brax_eval_envs": 16, "dt": dt}


def brax_options(size: dict, args) -> dict:
    """brax ARS's settings: our population and step, one episode per perturbation."""
    return {"episode_length": size["episode_length"], "number_of_directions": size["directions"],
            "top_directions": size["top"], "step_size": args.step_size,
            "exploration_noise_std": args.noise, "normalize_observations": True,
            "num_eval_envs": size["brax_eval_envs"], "num_evals": 1, "seed": args.seed}


def brax_run(timesteps: int, options: dict) -> dict:
    """One brax ARS training call on the cliff; its policy, speed and epochs (iterations)."""
    env = brax_env.BraxTask(tasks.make(TASK, max_steps=options["episode_length"]))
    wrapped = envs.training.wrap(env, episode_length=options["episode_length"])
    clock, seen = EpochClock(wrapped), []
    began = time.perf_counter()
    make_policy, params, metrics = brax_ars.train(
        clock, wrap_env=False, eval_env=wrapped, num_timesteps=timesteps,
        progress_fn=lambda steps, m: seen.append((steps, time.perf_counter(), m)), **options)
    steps, evaluated, last = seen[-1]
    starts, walltime = clock.epochs(), float(last["training/walltime"])
    # the last epoch ended where the final evaluation, which follows it, began
    epoch_s = epoch_seconds(starts, evaluated - float(last["eval/epoch_eval_time"]))
    train_s = walltime if epoch_s is None else len(starts) * epoch_s  # None: compiles in
    return {"make_policy": make_policy, "params": params, "iterations": len(starts),
            "env_steps": steps, "train_s": train_s, "compile_s": walltime - train_s,
            "walltime_s": walltime, "wall_s": time.perf_counter() - began, "epoch_s": epoch_s,
            "brax_eval_return": float(last["eval/episode_reward"])}


def epoch_steps(options: dict) -> int:
    """Env steps one brax ARS epoch computes (and counts, where no episode ends early)."""
    return 2 * options["number_of_directions"] * options["episode_length"]


def brax_pace(options: dict) -> float:
    """Seconds of one brax ARS epoch, estimated: brax's wrapped env with a linear policy for
    every perturbation, ``PACE_STEPS`` steps timed once compiled, scaled to an episode."""
    length = options["episode_length"]
    env = envs.training.wrap(brax_env.BraxTask(tasks.make(TASK, max_steps=length)),
                             episode_length=length)
    envs_count, steps = 2 * options["number_of_directions"], min(PACE_STEPS, length)
    weights = jnp.zeros((envs_count, env.observation_size, env.action_size))

    def run(keys):
        def one(state, _):
            return env.step(state, jnp.einsum("no,noa->na", state.obs, weights)), state.obs
        return jax.lax.scan(one, env.reset(keys), length=steps)[1]

    keys = jax.random.split(jax.random.PRNGKey(0), envs_count)
    program = jax.jit(run).lower(keys).compile()
    jax.block_until_ready(program(keys))
    began = time.perf_counter()
    jax.block_until_ready(program(keys))
    return (time.perf_counter() - began) * length / steps


def brax_timesteps(exp: Experiment, options: dict, lived_share: float) -> tuple[int, dict | None]:
    """The step budget: ``--brax-timesteps``, or the steps lived in ``--minutes`` of epochs at
    ``brax_pace`` (capped at ``--iterations`` epochs, or ``SMALL_EPOCHS``) when episodes live
    ``lived_share`` of their computed steps."""
    if exp.args.brax_timesteps:
        return exp.args.brax_timesteps, None
    epoch_s = brax_pace(options)
    cap = SMALL_EPOCHS if exp.args.small else exp.args.iterations
    epochs = max(1, min(cap, int(60.0 * exp.args.minutes / epoch_s)))
    steps = max(1, round(epochs * epoch_steps(options) * lived_share))
    return steps, {"epoch_s_estimated": round(epoch_s, 3), "epochs_planned": epochs,
                   "lived_share": round(lived_share, 3)}


def train_ours(exp: Experiment) -> tuple[runs.Run, dict]:
    """Our trainer's default hierarchical policy on the cliff for ``--minutes``."""
    run_dir = exp.work / "pixels2legs"
    shutil.rmtree(run_dir, ignore_errors=True)
    argv = ["--task", TASK, "--seed", str(exp.args.seed), "--run-dir", str(run_dir)]
    argv += SMALL if exp.args.small else ["--iterations", str(exp.args.iterations)]
    minutes = None if exp.args.small else exp.args.minutes
    exp.record("train", argv + ([] if minutes is None else ["--minutes", f"{minutes:g}"]))
    run = train.prepare(train.parse_args(argv))
    began = time.perf_counter()
    run.state = runs.train(run, quiet=True, minutes=minutes)
    rows = progress.read_rows(run_dir / progress.CSV_FILE)
    seconds = sum(float(r["seconds"]) for r in rows)
    lived = float(np.mean([float(r["lived_share"]) for r in rows]))
    return run, {"iterations": len(rows), "env_steps": int(rows[-1]["env_steps"]),
                 "train_s": seconds, "wall_s": time.perf_counter() - began, "lived_share": lived,
                 "compile_s": run.trainer.compile_seconds,
                 "envs_per_iteration": run.trainer.envs}


def eval_keys(episodes: int):
    """The fresh worlds both are scored on: those ``pixels2legs.apps.evaluate`` draws."""
    return jax.random.split(jax.random.key(EVALUATION_SEED), (1, episodes))


def score_ours(run: runs.Run, size: dict):
    """Our trained policy on the evaluation worlds (``eval_keys``), as ``evaluate`` runs it."""
    evaluation = Evaluation(run.run_dir).on(max_steps=size["eval_steps"])
    return evaluation.run(size["eval_episodes"], EVALUATION_SEED)


def score_brax(make_policy, params, size: dict):
    """brax's policy on the evaluation worlds: returns, lengths, endings, worlds."""
    env = brax_env.BraxTask(tasks.make(TASK, max_steps=size["eval_steps"]))
    act = make_policy(params)

    def episode(key):
        def one(carry, _):
            state, total = carry
            state = env.step(state, act(state.obs, key)[0])
            return (state, total + state.reward), None  # a finished episode earns 0
        (state, total), _ = jax.lax.scan(one, (env.reset(key), jnp.float32(0)),
                                         length=size["eval_steps"])
        end = state.pipeline_state.env
        return total, end.step, end.metrics.reason, end.world.geom_pos

    return jax.device_get(jax.jit(jax.vmap(episode))(eval_keys(size["eval_episodes"])[0]))


def row(name: str, params: int, trained: dict, scored: dict, size: dict) -> dict:
    steps_per_s = trained["env_steps"] / max(trained["train_s"], 1e-9)
    return {"trainer": name, "policy_params": params, "iterations": trained["iterations"],
            "envs_per_iteration": trained["envs_per_iteration"],
            "env_steps": trained["env_steps"], "train_s": round(trained["train_s"], 1),
            "compile_s": round(trained["compile_s"], 1),
            "env_steps_per_s": round(steps_per_s), "eval_episodes": scored["episodes"],
            "eval_s": round(size["eval_steps"] * size["dt"], 2),
            "eval_mean_return": round(scored["mean_return"], 3),
            "eval_std_return": round(scored["std_return"], 3),
            "success_rate": round(scored["success_rate"], 3),
            "off_cliff_rate": round(scored["off_cliff_rate"], 3),
            "fall_rate": round(scored["fall_rate"], 3), **machine_row()}


def machine_row() -> dict:
    info = machine()
    return {"card": info["card"], "date": info["date"]}


def brax_summary(scored) -> dict:
    returns, length, reason, _ = scored
    episodes = types.SimpleNamespace(returns=returns, length=length, reason=reason,
                                     decisions=np.zeros_like(length))
    return summarize(TASK, episodes)


def main() -> None:
    p = parser(__doc__)
    defaults = ars.ARSConfig()
    p.add_argument("--brax-timesteps", type=int, default=None,
                   help="brax ARS's env-step budget (default: --minutes, measured)")
    for flag, value in (("--directions", defaults.directions), ("--top", defaults.top),
                        ("--step-size", defaults.step_size), ("--noise", defaults.noise)):
        p.add_argument(flag, type=type(value), default=value,
                       help="brax ARS's (ours runs its default config); default: ours")
    p.add_argument("--seed", type=int, default=0, help="of both trainings")
    p.add_argument("--eval-episodes", type=int, default=256, help="evaluation worlds")
    args = p.parse_args()
    if args.stop_after is not None:
        p.error("--stop-after: a brax ARS run cannot be resumed; lower --minutes instead")
    exp = Experiment("brax_ars", args)
    rows, shared = compare(exp, sizes(args))
    exp.add_tables({TASK: rows}, **shared)


def say(line: str) -> None:
    """A progress line, at once: a call cut short still shows how far it got."""
    print(f"brax_ars: {line}", flush=True)


def compare(exp: Experiment, size: dict) -> tuple[list[dict], dict]:
    """Each trainer trained, then scored at once, its row printed as it comes (a call cut
    short keeps what it finished): ours first, whose lived share sets brax's step budget."""
    run, ours = train_ours(exp)
    say(f"ours trained: {ours['iterations']} iterations; scoring it")
    our_episodes = score_ours(run, size)
    hrl = policy.parameter_counts(run.config.policy, run.trainer.task.task_obs_dim)["total"]
    our_row = row("pixels2legs ARS (hrl)", hrl, ours, summarize(TASK, our_episodes), size)
    say(json.dumps(our_row))
    options = brax_options(size, exp.args)
    timesteps, calibration = brax_timesteps(exp, options, ours["lived_share"])
    exp.commands.append(f"brax.training.agents.ars.runs.train(BraxTask({TASK}), "
                        f"num_timesteps={timesteps}, "
                        + ", ".join(f"{k}={v}" for k, v in options.items()) + ")")
    say(f"brax ARS: {timesteps} env steps planned ({calibration})")
    brax = brax_run(timesteps, options)
    brax["envs_per_iteration"] = 2 * size["directions"]
    say(f"brax ARS trained: {brax['walltime_s']:.0f} s of brax's walltime; scoring it")
    brax_scored = score_brax(brax["make_policy"], brax["params"], size)
    same = np.array_equal(np.asarray(our_episodes.world.geom_pos)[0], brax_scored[3])
    if not same:
        raise SystemExit("brax_ars: the two evaluations drew different worlds")
    linear = brax_env.BraxTask(tasks.make(TASK)).observation_size * policy.LL_OUTPUTS
    rows = [row("brax ARS (linear, flat obs)", linear, brax, brax_summary(brax_scored), size),
            our_row]
    say(json.dumps(rows[0]))
    shared = {"brax_options": options, "brax_timesteps": timesteps,
              "brax_calibration": calibration, "brax_own_eval_return": brax["brax_eval_return"],
              "brax_epoch_s": brax["epoch_s"] and round(brax["epoch_s"], 3),
              "brax_walltime_s": round(brax["walltime_s"], 1),
              "brax_wall_s": round(brax["wall_s"], 1), "ours_wall_s": round(ours["wall_s"], 1),
              "same_eval_worlds": same}
    return rows, shared


if __name__ == "__main__":
    main()
