"""Benchmarks: ``python -m pixels2legs.bench PART``.

Parts (one or more; ``worlds`` compares against ``physics`` rows of the same process):
  physics  bare ``mjx.step`` of the Laikago on flat ground, vmapped over a batch and scanned
           over steps, with open-loop PMTG trot targets (each env at its own phase): env steps
           per second and compile time, per batch size and solver setting.
  worlds   each task's ``step`` (every env in its own world, terminations and rewards, no
           policy) with the same controls, its share of bare physics at the same batch, the
           time of one depth image for all envs, and the depth error against MuJoCo C.
  paper    the paper's table (goal finding, HL period 1, 50, 150, 300, variable): inference
           time of one control step for one robot (HL pass / n + LL and PMTG step, each the
           median of ``--calls`` jitted calls; run with JAX_PLATFORMS=cpu for the CPU figure),
           effective policy size, and training speed at ``--directions``, beside the paper's.
  cpu      the CPU alternative: MuJoCo C stepping the same model open loop (no policy) with
           ``mujoco.rollout`` on every core of the machine, per batch size.
  train    whole ARS iterations of the default training config (rays, CNN, LL, PMTG,
           physics, ARS update) per task and number of directions: compile time, env steps
           lived per second, steps computed per second (finished envs wait for the batch's
           last one), peak device memory, beside bare physics at the same batch. With several
           ``--directions`` it also plots steps/s against the batch (``scaling.png``).
  profile  where an iteration of the train part's config spends its time: the full iteration
           and variants that each leave one stage out (``--leave-out``: rays, cnn, ll,
           physics, ars; see ``pixels2legs.bench.profiling``), with each stage's share.
  devices  the train part's config on 1, 2, 4, ... of the host's devices (``--device-counts``),
           weak scaling (``--directions`` per device) and strong (``--directions`` in all):
           steps/s, efficiency, and for strong scaling the parameters' largest difference
           from one device's (``pixels2legs.bench.multidevice``; ``devices.png``).

Each part prints a markdown table and writes JSON (and the same table) into ``--out``.
Timings are wall-clock around ``block_until_ready``, after a compiled warm-up run; the figure
is the median of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import os
import statistics
import time
from datetime import date
from pathlib import Path

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from matplotlib.figure import Figure
from mujoco import rollout as mj_rollout

from pixels2legs.bench import multidevice, profiling
from pixels2legs.envs import camera, pmtg, robot, sim, tasks
from pixels2legs.formatting import count, markdown_table, rate
from pixels2legs.learn import ars, policy, rollout, trainer, xla_options
from pixels2legs.bench.timing import device_name, timed_training, train_config, write_results
from pixels2legs.envs._quiet_mjx import mjx
from pixels2legs.precision import precise

TROT = pmtg.make_params(**pmtg.NOMINAL)


@dataclasses.dataclass(frozen=True)
class Solver:
    iterations: int
    ls_iterations: int

    @classmethod
    def parse(cls, text: str) -> Solver:
        try:
            iterations, ls_iterations = (int(v) for v in text.split("/"))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"solver {text!r} is not ITERATIONS/LS_ITERATIONS, e.g. 1/4") from None
        if iterations < 1 or ls_iterations < 1:
            raise argparse.ArgumentTypeError(f"solver {text!r}: both counts must be at least 1")
        return cls(iterations, ls_iterations)

    def __str__(self) -> str:
        return f"{self.iterations}/{self.ls_iterations}"


def make_physics_program(mx: mjx.Model, num_steps: int):
    """A jitted function (data, table, shifts) -> data that runs ``num_steps`` batched steps."""

    def run(data, table, shifts):
        def physics_step(data, t):
            index = jnp.mod(t + shifts, table.shape[0])
            ctrl = table[index]
            return jax.vmap(mjx.step, in_axes=(None, 0))(mx, data.replace(ctrl=ctrl)), None

        data, _ = jax.lax.scan(physics_step, data, jnp.arange(num_steps))
        return data

    return jax.jit(precise(run))


def time_physics(solver: Solver | None, batch: int, num_steps: int, repeats: int) -> dict:
    model = robot.load()
    if solver is None:
        solver = Solver(int(model.opt.iterations), int(model.opt.ls_iterations))
    model.opt.iterations, model.opt.ls_iterations = solver.iterations, solver.ls_iterations
    mx = mjx.put_model(model)
    table, shifts = trot_table(float(model.opt.timestep), batch)
    one = sim.standing_data(model, mx)
    data = jax.tree.map(lambda x: jnp.broadcast_to(x, (batch, *x.shape)), one)

    compile_s, seconds, out, _ = time_program(make_physics_program(mx, num_steps),
                                              (data, table, shifts), repeats)
    finite = bool(jnp.all(jnp.isfinite(out.qpos)))
    return {"solver": str(solver), "batch": batch, "steps": num_steps, "compile_s": compile_s,
            "run_s": seconds, "env_steps_per_s": batch * num_steps / seconds, "finite": finite}


def time_cpu_rollout(batch: int, num_steps: int, repeats: int) -> dict:
    """MuJoCo C on all cores (``mujoco.rollout``), the same trot controls, no policy."""
    model = robot.load()
    threads = os.cpu_count() or 1
    data = mujoco.MjData(model)
    data.qpos[:] = robot.standing_qpos(model)
    data.ctrl[:] = robot.DEFAULT_POSE
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    table, shifts = (np.asarray(x) for x in trot_table(float(model.opt.timestep), batch))
    steps = (np.arange(num_steps)[None, :] + shifts[:, None]) % table.shape[0]
    control = table[steps]  # (batch, steps, nu)
    initial = np.tile(state, (batch, 1))
    datas = [mujoco.MjData(model) for _ in range(threads)]
    seconds = []
    with mj_rollout.Rollout(nthread=threads) as runner:
        for _ in range(repeats + 1):  # the first run warms the thread pool
            began = time.perf_counter()
            states, _ = runner.rollout(model, datas, initial, control)
            seconds.append(time.perf_counter() - began)
    run_s = statistics.median(seconds[1:])
    return {"threads": threads, "batch": batch, "steps": num_steps, "run_s": run_s,
            "env_steps_per_s": batch * num_steps / run_s,
            "finite": bool(np.all(np.isfinite(states)))}


def time_program(function, args, repeats: int):
    """(compile seconds, median run seconds, output, compiled program) of a jitted function."""
    start = time.perf_counter()
    program = function.lower(*args).compile()
    compile_s = time.perf_counter() - start
    jax.block_until_ready(program(*args))
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = jax.block_until_ready(program(*args))
        times.append(time.perf_counter() - start)
    return compile_s, statistics.median(times), out, program


def trot_table(timestep: float, batch: int):
    """One trot cycle of targets and a random phase shift per env (open-loop controls)."""
    period = int(round(1.0 / (float(TROT.frequency) * timestep)))
    table = sim.pmtg_targets(TROT, period, timestep)
    return table, jax.random.randint(jax.random.key(0), (batch,), 0, period)


def make_task_program(task, num_steps: int):
    """A jitted function (states, table, shifts) -> states stepping every env's own world."""

    def run(states, table, shifts):
        def task_step(states, t):
            actions = table[jnp.mod(t + shifts, table.shape[0])]
            return jax.vmap(task.step)(states, actions), None

        states, _ = jax.lax.scan(task_step, states, jnp.arange(num_steps))
        return states

    return jax.jit(precise(run))


def time_task(name: str, batch: int, num_steps: int, repeats: int, settings=None) -> dict:
    """Env steps/s of a task without a policy, and the time of one depth image for all envs."""
    settings = settings or {}
    task = tasks.make(name, max_steps=10 * num_steps, **settings)
    states = jax.jit(jax.vmap(task.reset))(jax.random.split(jax.random.key(1), batch))
    table, shifts = trot_table(float(task.model.opt.timestep), batch)
    compile_s, seconds, out, _ = time_program(make_task_program(task, num_steps),
                                              (states, table, shifts), repeats)
    depth_compile_s, depth_s, _, depth = time_program(jax.jit(jax.vmap(task.depth)), (out,),
                                                      repeats)
    label = name + "".join(f" {k}={v}" for k, v in settings.items())
    return {"task": label, "batch": batch, "steps": num_steps, "compile_s": compile_s,
            "run_s": seconds, "env_steps_per_s": batch * num_steps / seconds,
            "depth_ms": 1e3 * depth_s, "depth_compile_s": depth_compile_s,
            "depth_max_error_m": depth_error_against_c(task, states, depth(states)),
            "finite": bool(jnp.all(jnp.isfinite(out.data.qpos)))}


def depth_error_against_c(task, states, images, envs: int = 4) -> float:
    """Largest |MJX - MuJoCo C| depth (m) over every pixel of the first ``envs`` images of
    freshly reset states (whose kinematics match their qpos)."""
    worst = 0.0
    for i in range(envs):
        one = jax.tree.map(lambda x, i=i: np.asarray(x[i]), states)
        reference = camera.reference_depth(task.model, one.world.geom_pos, one.world.geom_quat,
                                           one.data.qpos, task.head, task.camera)
        mjx_depth = np.asarray(images[i]) * task.camera.max_range
        worst = max(worst, float(np.max(np.abs(mjx_depth - reference))))
    return worst


def physics_table(rows: list[dict]) -> str:
    return markdown_table(
        ["solver (iterations/ls)", "batch", "env steps/s", "compile (s)", "run (s)", "finite"],
        [[r["solver"], r["batch"], rate(r["env_steps_per_s"]), f"{r['compile_s']:.1f}",
          f"{r['run_s']:.3f}", r["finite"]] for r in rows])


def worlds_table(rows: list[dict], physics: dict) -> str:
    def cells(r):
        bare = physics[r["batch"]]["env_steps_per_s"]
        return [r["task"], r["batch"], rate(r["env_steps_per_s"]), rate(bare),
                f"{r['env_steps_per_s'] / bare:.0%}", f"{r['depth_ms']:.1f}",
                f"{r['depth_max_error_m']:.1e}", f"{r['compile_s']:.1f}"]

    return markdown_table(["task", "batch", "env steps/s", "bare physics",
                           "share of bare physics", "depth image, all envs (ms)",
                           "depth error vs MuJoCo C (m)", "compile (s)"], [cells(r) for r in rows])


def run_physics(args: argparse.Namespace) -> list[dict]:
    rows = []
    for solver in args.solver:
        for batch in args.batch:
            row = time_physics(solver, batch, args.steps, args.repeats)
            rows.append(row)
            print(f"solver {row['solver']} batch {batch}: {rate(row['env_steps_per_s'])} "
                  f"env steps/s, compile {row['compile_s']:.1f} s", flush=True)
            write_results(args.out, "physics", rows, physics_table(rows))
    print(physics_table(rows))
    return rows


def physics_by_batch(rows: list[dict]) -> dict:
    """Bare-physics rows of the first solver setting, by batch."""
    return {r["batch"]: r for r in rows if r["solver"] == rows[0]["solver"]}


def run_worlds(args: argparse.Namespace, physics_rows: list[dict]) -> None:
    """Each task at each batch, beside bare physics of the same batch from this process."""
    physics = physics_by_batch(physics_rows)
    for batch in args.worlds_batch:
        if batch not in physics:
            physics[batch] = time_physics(None, batch, args.steps, args.repeats)
    rows = []
    for batch in args.worlds_batch:
        for name in args.task:
            row = time_task(name, batch, args.steps, args.repeats, args.setting)
            rows.append(row)
            print(f"{name} batch {batch}: {rate(row['env_steps_per_s'])} env steps/s, "
                  f"depth {row['depth_ms']:.1f} ms, error {row['depth_max_error_m']:.1e} m",
                  flush=True)
            write_results(args.out, "worlds", rows, worlds_table(rows, physics))
    print(worlds_table(rows, physics))


# The paper's goal-finding table: inference time (s), effective size, training timesteps/s.
PAPER_TABLE = {1: (0.03, 3256, 210.2), 50: (0.0007, 359.1, 1977.3),
               150: (0.0003, 319.7, 1689.8), 300: (0.0002, 309.8, 1803.8),
               "variable": (0.00055, 328.2, 1774.2)}


def median_call_seconds(function, argument, calls: int) -> float:
    jax.block_until_ready(function(argument))  # compiles
    times = []
    for _ in range(calls):
        began = time.perf_counter()
        jax.block_until_ready(function(argument))
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def time_inference(name: str, calls: int) -> dict:
    """Seconds of one HL pass and of one LL + PMTG step for one robot (no physics)."""
    program = trainer.trainer_for(trainer.TrainConfig(task=name))
    hierarchy = program.hierarchy
    params = program.unravel(program.initial_state(0).theta)
    norm = ars.normalizer(ars.stats_init(hierarchy.obs_dim))
    walker = jax.jit(hierarchy.start)(jax.random.key_data(jax.random.key(0)))
    think = jax.jit(precise(lambda w: hierarchy.think(params, norm, w)))
    act = jax.jit(precise(lambda w: hierarchy.act(params, norm, w)[0]))
    counts = policy.parameter_counts(program.config.policy, program.task.task_obs_dim)
    return {"hl_s": median_call_seconds(think, walker, calls),
            "ll_s": median_call_seconds(act, walker, calls), "counts": counts}


def run_paper(args: argparse.Namespace) -> None:
    """With ``--train-iterations 0`` only inference is timed (the CPU run); the variable
    schedule's steps per decision are then the middle of its range."""
    inference = time_inference(args.paper_task, args.calls)
    rows = []
    for period in args.periods:
        train = None
        if args.train_iterations > 0:
            train = time_training(args.paper_task, args.directions[0], args.train_iterations,
                                  args.train_episodes, args.train_max_steps,
                                  rollout.Schedule(hl_period=period))
        n = period
        if period == "variable":
            middle = (rollout.MIN_DURATION + rollout.MAX_DURATION) / 2
            n = train["steps_per_decision"] if train else middle
        rows.append({"hl_period": period, "steps_per_decision": n, **inference,
                     "control_step_s": inference["hl_s"] / n + inference["ll_s"],
                     "effective_size": policy.effective_size(inference["counts"], n),
                     "training": train})
        print(f"HL period {period}: control step {rows[-1]['control_step_s'] * 1e3:.3f} ms"
              + (f", training {rate(train['env_steps_per_s'])} steps/s" if train else ""),
              flush=True)
        write_results(args.out, "paper", rows, paper_table(rows))
    print(paper_table(rows))


def paper_table(rows: list[dict]) -> str:
    def cells(r):
        paper_s, paper_size, paper_speed = PAPER_TABLE[r["hl_period"]]
        first = [r["hl_period"], f"{r['steps_per_decision']:.0f}", f"{r['control_step_s']:.2e}",
                 f"{paper_s:.2e}", f"{paper_s / r['control_step_s']:.0f}x",
                 f"{r['effective_size']:.1f}", paper_size]
        if r["training"] is None:
            return first + ["", "", f"{paper_speed:.1f}", ""]
        lived, computed = (r["training"][k] for k in ("env_steps_per_s", "computed_steps_per_s"))
        return first + [rate(lived), rate(computed), f"{paper_speed:.1f}",
                        f"{lived / paper_speed:.0f}x"]

    return markdown_table(["HL period", "LL steps per HL pass", "control step (s)", "paper (s)",
                           "paper / ours", "effective size", "paper", "training steps/s (lived)",
                           "computed", "paper", "lived / paper"], [cells(r) for r in rows])


def cpu_table(rows: list[dict]) -> str:
    return markdown_table(["threads", "batch", "env steps/s", "run (s)", "finite"],
                          [[r["threads"], r["batch"], rate(r["env_steps_per_s"]),
                            f"{r['run_s']:.3f}", r["finite"]] for r in rows])


def run_cpu(args: argparse.Namespace) -> None:
    rows = []
    for batch in args.batch:
        rows.append(time_cpu_rollout(batch, args.steps, args.repeats))
        print(f"MuJoCo C, {rows[-1]['threads']} threads, batch {batch}: "
              f"{rate(rows[-1]['env_steps_per_s'])} env steps/s", flush=True)
        write_results(args.out, "cpu", rows, cpu_table(rows))
    print(cpu_table(rows))


def plot_scaling(rows: list[dict], physics: dict, path: Path, title: str | None = None) -> None:
    """Training steps/s (computed and lived) and bare physics against the batch."""
    fig = Figure(figsize=(7, 4.5), constrained_layout=True)
    axis = fig.subplots()
    for task in sorted({r["task"] for r in rows}):
        mine = sorted((r for r in rows if r["task"] == task), key=lambda r: r["batch"])
        batches = [r["batch"] for r in mine]
        axis.plot(batches, [r["computed_steps_per_s"] for r in mine], "o-",
                  label=f"{task}: training, computed")
        axis.plot(batches, [r["env_steps_per_s"] for r in mine], "s--",
                  label=f"{task}: training, lived")
    bare = sorted(physics.items())
    axis.plot([b for b, _ in bare], [r["env_steps_per_s"] for _, r in bare], "k^:",
              label="bare mjx.step")
    axis.set(xscale="log", yscale="log", xlabel="envs per iteration (batch)",
             ylabel="env steps per second", title=title or f"{device_name()}, {date.today()}")
    axis.grid(alpha=0.3, which="both")
    axis.legend()
    fig.savefig(path, dpi=90)


def time_training(name: str, directions: int, iterations: int, episodes: int,
                  max_steps: int, schedule: rollout.Schedule = rollout.Schedule(),
                  xla: str = xla_options.DEFAULT) -> dict:
    config = train_config(name, directions, episodes, max_steps, schedule)
    return timed_training(config, iterations, xla=xla)[0]


def training_table(rows: list[dict], physics: dict) -> str:
    def cells(r):
        bare = physics[r["batch"]]["env_steps_per_s"] if r["batch"] in physics else None
        memory = r["peak_device_bytes"]
        return [r["task"], r["directions"], r["batch"], r.get("xla", xla_options.DEFAULT),
                r.get("unroll", 1), f"{statistics.median(r['iteration_s']):.2f}",
                rate(r["env_steps_per_s"]), rate(r["computed_steps_per_s"]),
                "n/a" if bare is None else rate(bare),
                "n/a" if bare is None else f"{r['computed_steps_per_s'] / bare:.0%}",
                f"{r['mean_length']:.0f}",
                f"{r['compile_s']:.1f}", "n/a" if memory is None else f"{memory / 2 ** 30:.2f}"]

    return markdown_table(["task", "directions", "batch", "XLA options", "unroll",
                           "iteration (s)", "lived env steps/s",
                           "computed steps/s", "bare physics", "computed / bare",
                           "mean episode length", "compile (s)", "peak memory (GiB)"],
                          [cells(r) for r in rows])


def run_training(args: argparse.Namespace, physics_rows: list[dict]) -> None:
    physics = physics_by_batch(physics_rows)
    rows = []
    variants = [(d, name, xla, unroll) for d in args.directions for name in args.train_task
                for xla in args.xla for unroll in args.unroll]
    for directions, name, xla, unroll in variants:
        row = time_training(name, directions, args.train_iterations, args.train_episodes,
                            args.train_max_steps, rollout.Schedule(unroll=unroll), xla)
        if row["batch"] not in physics and not args.no_bare_physics:
            physics[row["batch"]] = time_physics(None, row["batch"], args.steps, args.repeats)
        rows.append(row)
        print(f"train {name} x {directions} directions, XLA {xla}, unroll {unroll}: "
              f"{statistics.median(row['iteration_s']):.2f} s per iteration, "
              f"{rate(row['env_steps_per_s'])} lived, {rate(row['computed_steps_per_s'])} "
              f"computed steps/s, compile {row['compile_s']:.1f} s", flush=True)
        write_results(args.out, "train", rows, training_table(rows, physics))
        if len(rows) > 1 and physics and len(args.xla) == len(args.unroll) == 1:
            plot_scaling(rows, physics, args.out / "scaling.png")
    print(training_table(rows, physics))


def run_profile(args: argparse.Namespace) -> None:
    """The full iteration of the first train task and direction count, then each variant."""
    config = train_config(args.train_task[0], args.directions[0], args.train_episodes,
                          args.train_max_steps)
    rows = []
    for stage in (None, *args.leave_out):
        rows.append(profiling.time_variant(config, stage, args.train_iterations))
        print(f"without {rows[-1]['left_out']}: {rows[-1]['iteration_s']:.3f} s per iteration, "
              f"compile {rows[-1]['compile_s']:.1f} s", flush=True)
        write_results(args.out, "profile", rows, profile_table(config, rows))
    print(profile_table(config, rows))


def profile_table(config: trainer.TrainConfig, rows: list[dict]) -> str:
    full = rows[0]
    cells = [["nothing (the full iteration)", f"{full['iteration_s']:.3f}",
              count(full['computed_steps']), "", "", f"{full['compile_s']:.1f}"]]
    explained = 0.0
    for r in profiling.stage_shares(rows):
        explained += r["share"]
        cells.append([r["left_out"], f"{r['iteration_s']:.3f}",
                      count(r['computed_steps']), f"{r['stage_s']:.3f}",
                      f"{r['share']:.0%}", f"{r['compile_s']:.1f}"])
    if len(rows) > 1:
        cells.append(["(the rest: loop, selects, sums, TG, overlap)", "", "",
                      f"{(1 - explained) * full['iteration_s']:.3f}", f"{1 - explained:.0%}", ""])
    title = (f"{config.task}, {config.ars.directions} directions x 2 x {config.ars.episodes} "
             f"episodes, HL {config.schedule.hl_period}, {config.max_steps} steps\n\n")
    return title + markdown_table(["stage left out", "iteration (s)", "computed LL steps",
                                   "stage's time per iteration (s)", "share of the iteration",
                                   "compile (s)"], cells)


def parse_setting(text: str) -> tuple[str, object]:
    field, _, value = text.partition("=")
    if not field or not value:
        raise argparse.ArgumentTypeError(f"setting {text!r} is not FIELD=VALUE")
    try:
        return field, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        return field, value


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("part", nargs="+",
                        choices=["physics", "worlds", "paper", "cpu", "train", "profile",
                                 "devices"])
    parser.add_argument("--out", type=Path, default=Path("bench-results"))
    add_physics_arguments(parser.add_argument_group("physics timing"))
    add_training_arguments(
        parser.add_argument_group("training (train, profile, devices and paper parts)"))
    paper = parser.add_argument_group("HL inference (paper part)")
    paper.add_argument("--paper-task", default="goal", choices=list(tasks.names()),
                       help="task of the paper part (its training too)")
    paper.add_argument("--periods", type=rollout.parse_period, nargs="+",
                       default=[1, 50, 150, 300, "variable"], help="HL periods")
    paper.add_argument("--calls", type=int, default=1000, help="timed calls per inference")
    args = parser.parse_args(argv)
    args.setting = dict(args.setting)
    problem = argument_problem(args)
    if problem:
        parser.error(problem)
    return args


def add_physics_arguments(group) -> None:
    group.add_argument("--task", nargs="+", default=list(tasks.names()),
                       choices=list(tasks.names()), help="tasks of the worlds part")
    group.add_argument("--batch", type=int, nargs="+", default=[1024, 4096, 16384])
    group.add_argument("--worlds-batch", type=int, nargs="+", default=[16384, 4096],
                       help="batch sizes of the worlds part")
    group.add_argument("--steps", type=int, default=1000, help="physics steps per timed run")
    group.add_argument("--repeats", type=int, default=3)
    group.add_argument("--solver", type=Solver.parse, nargs="+", default=[None],
                       help="ITERATIONS/LS_ITERATIONS, one or more (default: the MJCF's own)")
    group.add_argument("--setting", type=parse_setting, nargs="*", default=[],
                       metavar="FIELD=VALUE", help="task config overrides for the worlds part")


def add_training_arguments(group) -> None:
    defaults = trainer.TrainConfig()
    group.add_argument("--train-task", nargs="+", default=["cliff"], choices=list(tasks.names()))
    group.add_argument("--directions", type=int, nargs="+", default=[defaults.ars.directions],
                       help="ARS directions (batch = 6 x directions)")
    group.add_argument("--train-iterations", type=int, default=3)
    group.add_argument("--train-episodes", type=int, default=defaults.ars.episodes,
                       help="episodes per perturbation")
    group.add_argument("--train-max-steps", type=int, default=defaults.max_steps,
                       help="episode length")
    group.add_argument("--xla", nargs="+", default=[xla_options.DEFAULT],
                       choices=list(xla_options.SETS),
                       help="XLA option sets of the train part (pixels2legs.learn.xla_options)")
    group.add_argument("--unroll", type=int, nargs="+", default=[defaults.schedule.unroll],
                       help="LL steps per turn of the rollout's scan, train part")
    group.add_argument("--no-bare-physics", action="store_true",
                       help="train part: leave out the bare physics beside each batch")
    group.add_argument("--leave-out", nargs="+", default=list(profiling.STAGES),
                       choices=list(profiling.STAGES), help="stages of the profile part")
    group.add_argument("--device-counts", type=int, nargs="+", default=None,
                       help="devices of the devices part (default: 1, 2, 4, ... up to all)")
    group.add_argument("--scaling", nargs="+", default=["weak", "strong"],
                       choices=["weak", "strong"], help="scalings of the devices part")


def argument_problem(args: argparse.Namespace) -> str | None:
    """What is wrong with the parsed arguments, as one line, or None."""
    if min(args.batch + args.worlds_batch) < 1 or args.steps < 1 or args.repeats < 1:
        return "--batch, --worlds-batch, --steps and --repeats must be positive"
    if min(args.directions) < 1 or args.calls < 1 or args.train_episodes < 1:
        return "--directions, --calls and --train-episodes must be positive"
    if min(args.unroll) < 1:
        return "--unroll must be at least 1"
    if args.train_iterations < 0 or args.train_max_steps < 1:
        return "--train-iterations must be at least 0 and --train-max-steps at least 1"
    if args.train_iterations == 0 and ({"train", "profile", "devices"} & set(args.part)):
        return "the train, profile and devices parts need --train-iterations of at least 1"
    return None


def main(argv=None) -> None:
    args = parse_args(argv)
    print(f"pixels2legs bench {' '.join(args.part)} on {device_name()}", flush=True)
    physics_rows = run_physics(args) if "physics" in args.part else []
    if "worlds" in args.part:
        run_worlds(args, physics_rows)
    if "paper" in args.part:
        run_paper(args)
    if "cpu" in args.part:
        run_cpu(args)
    if "train" in args.part:
        run_training(args, physics_rows)
    if "profile" in args.part:
        run_profile(args)
    if "devices" in args.part:
        try:
            multidevice.run_devices(args)
        except ValueError as error:
            raise SystemExit(f"error: {error}") from None


if __name__ == "__main__":
    main()
