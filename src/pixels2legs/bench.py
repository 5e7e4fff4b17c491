"""Benchmarks: ``python -m pixels2legs.bench PART``.

Parts:
  physics  bare ``mjx.step`` of the Laikago, vmapped over a batch and scanned over steps, with
           open-loop PMTG trot targets (each env at its own phase): env steps per second and
           compile time, per batch size and solver setting.

Each part prints a markdown table and writes JSON (and the same table) into ``--out``.
Timings are wall-clock around ``block_until_ready``, after a compiled warm-up run; the figure
is the median of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import statistics
import sys
import time
from datetime import date
from pathlib import Path

import jax
import jax.numpy as jnp
from mujoco import mjx

from pixels2legs import pmtg, robot, sim

TROT = pmtg.make_params(frequency=2.5, intensity=0.3, height=-0.1)


@dataclasses.dataclass(frozen=True)
class Solver:
    iterations: int
    ls_iterations: int

    @classmethod
    def parse(cls, text: str) -> "Solver":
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

    return jax.jit(run)


def time_physics(solver: Solver | None, batch: int, num_steps: int, repeats: int) -> dict:
    model = robot.load()
    if solver is None:
        solver = Solver(int(model.opt.iterations), int(model.opt.ls_iterations))
    model.opt.iterations, model.opt.ls_iterations = solver.iterations, solver.ls_iterations
    mx = mjx.put_model(model)
    period = int(round(1.0 / (float(TROT.frequency) * model.opt.timestep)))
    table = sim.pmtg_targets(TROT, period, model.opt.timestep)
    shifts = jax.random.randint(jax.random.key(0), (batch,), 0, period)
    one = sim.standing_data(model, mx)
    data = jax.tree.map(lambda x: jnp.broadcast_to(x, (batch, *x.shape)), one)

    start = time.perf_counter()
    program = make_physics_program(mx, num_steps).lower(data, table, shifts).compile()
    compile_s = time.perf_counter() - start
    jax.block_until_ready(program(data, table, shifts))
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = jax.block_until_ready(program(data, table, shifts))
        times.append(time.perf_counter() - start)
    finite = bool(jnp.all(jnp.isfinite(out.qpos)))
    seconds = statistics.median(times)
    return {"solver": str(solver), "batch": batch, "steps": num_steps, "compile_s": compile_s,
            "run_s": seconds, "env_steps_per_s": batch * num_steps / seconds, "finite": finite}


def physics_table(rows: list[dict]) -> str:
    lines = ["| solver (iterations/ls) | batch | env steps/s | compile (s) | run (s) | finite |",
             "| --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['solver']} | {r['batch']} | {r['env_steps_per_s'] / 1e6:.2f} M | "
                     f"{r['compile_s']:.1f} | {r['run_s']:.3f} | {r['finite']} |")
    return "\n".join(lines)


def device_name() -> str:
    device = jax.devices()[0]
    return getattr(device, "device_kind", device.platform)


def run_physics(args: argparse.Namespace) -> None:
    rows = []
    for solver in args.solver:
        for batch in args.batch:
            row = time_physics(solver, batch, args.steps, args.repeats)
            rows.append(row)
            print(f"solver {row['solver']} batch {batch}: {row['env_steps_per_s'] / 1e6:.3f} M "
                  f"env steps/s, compile {row['compile_s']:.1f} s", flush=True)
    table = physics_table(rows)
    print(table)
    write_results(args.out, "physics", rows, table)


def write_results(out: Path, part: str, rows: list[dict], table: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    meta = {"part": part, "device": device_name(), "date": date.today().isoformat(),
            "jax": jax.__version__, "python": platform.python_version(), "command": sys.argv}
    (out / f"{part}.json").write_text(json.dumps({**meta, "rows": rows}, indent=2))
    (out / f"{part}.md").write_text(f"{meta['device']}, {meta['date']}\n\n{table}\n")


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("part", choices=["physics"])
    parser.add_argument("--batch", type=int, nargs="+", default=[1024, 4096, 16384])
    parser.add_argument("--steps", type=int, default=1000, help="physics steps per timed run")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--solver", type=Solver.parse, nargs="+", default=[None],
                        help="ITERATIONS/LS_ITERATIONS, one or more (default: the MJCF's own)")
    parser.add_argument("--out", type=Path, default=Path("bench-results"))
    args = parser.parse_args(argv)
    if min(args.batch) < 1 or args.steps < 1 or args.repeats < 1:
        parser.error("--batch, --steps and --repeats must be positive")
    return args


def main(argv=None) -> None:
    args = parse_args(argv)
    print(f"pixels2legs bench {args.part} on {device_name()}", flush=True)
    if args.part == "physics":
        run_physics(args)


if __name__ == "__main__":
    main()
