"""``python -m pixels2legs.train``: train a policy on a task with ARS, one program per iteration.

    python -m pixels2legs.train --task cliff --policy hrl --hl-period variable --iterations 200
    python -m pixels2legs.train --resume runs/cliff-hrl-seed0-20261213-120000
    python -m pixels2legs.train --task maze --ll-from runs/goal-hrl-.../checkpoints/200
    python -m pixels2legs.train --task maze --ll-from cliff   # the shipped cliff policy's LL
    python -m pixels2legs.train --config sweeps/cliff/best.json --iterations 400
    python -m pixels2legs.train --coordinator host0:8476 --num-processes 2 --process-id 0 ...

A run directory (``--run-dir``, default ``runs/<task>-<policy>-seed<N>-<time>``) receives the
resolved config (``config.json``), one CSV row and TensorBoard scalars per iteration, orbax
checkpoints every ``--checkpoint-every`` iterations and at the end, a learning-curve PNG and
``summary.json`` (compile time, speed, peak device memory, library versions). ``--resume
RUN_DIR`` continues from the last checkpoint with the run's own config (``--iterations`` may
raise the target) and ends with the same parameters as an uninterrupted run. Every GPU JAX sees
takes a share of the population; ``--coordinator``, ``--num-processes`` and ``--process-id``
(one process per host) join several hosts into one run (``pixels2legs.learn.hosts``,
``docs/multi-gpu.md``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import jax

from pixels2legs.learn import compile_cache, hosts, options, runs
from pixels2legs.learn.options import config_from_args
from pixels2legs.learn.runs import Run
from pixels2legs.learn.trainer import TrainConfig


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.train", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    options.add_config_options(parser)
    parser.add_argument("--minutes", type=float, default=None,
                        help="stop (with a checkpoint) after the iteration that passes this "
                             "wall-clock budget; --resume continues")
    parser.add_argument("--run-dir", type=Path, default=None)
    parser.add_argument("--resume", type=Path, default=None, metavar="RUN_DIR")
    hosts.add_options(parser)
    try:
        return options.parse_with_config(parser, argv)
    except options.ConfigFileError as error:
        sys.exit(f"pixels2legs.train: error: {error}")


RESUME_KEEPS = {"resume", "iterations", "minutes", *hosts.OPTIONS}  # what --resume may take


def check_args(args: argparse.Namespace) -> None:
    """Refuse what the configs cannot see: bad numbers and options that do not go together."""
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} must be zero or positive")
    if args.resume is not None:
        extra = options.changed_options(args, parse_args([]), RESUME_KEEPS)
        if extra:
            raise ValueError(f"--resume continues a run with its own config; drop {extra} "
                             "(only --iterations and --minutes may change)")
    options.check_config_args(args)


def prepare(args: argparse.Namespace) -> Run:
    """Everything checked and loaded before anything compiles; ValueError on bad input."""
    check_args(args)
    if args.resume is not None:
        return runs.resume(args.resume, args.iterations)
    return runs.start(config_from_args(args), args.run_dir)


CPU_STEPS_PER_S = 7e3  # LL steps per second of training on a 2-core CPU (32 envs, measured)
CPU_QUICK_LOOK = "--directions 16 --top 8 --episodes 1 --max-steps 1000 --minutes 5"


def cpu_notice(config: TrainConfig, envs: int) -> str:
    """One line for a run on a machine without an accelerator: the cost, and a config that
    learns visibly within minutes there."""
    seconds = envs * config.max_steps / CPU_STEPS_PER_S
    cost = (f"{seconds / 60:.0f} min" if seconds >= 90 else f"{seconds:.0f} s" if seconds >= 1
            else "under a second")
    return (f"pixels2legs.train: no GPU found; this config runs {envs} episodes of up to "
            f"{config.max_steps} steps per iteration, up to {cost} an iteration on a 2-core "
            f"CPU. To watch it learn within minutes, try: {CPU_QUICK_LOOK}")


def main(argv=None) -> None:
    args = parse_args(argv)
    try:
        hosts.check(args)
        hosts.initialize(args)
        compile_cache.enable()
        run = prepare(args)
    except ValueError as error:
        sys.exit(f"pixels2legs.train: error: {error}")
    if jax.default_backend() == "cpu":
        print(cpu_notice(run.config, run.trainer.envs), file=sys.stderr, flush=True)
    state = runs.train(run, minutes=args.minutes)
    print(json.dumps({"run_dir": str(run.run_dir), "iteration": int(state.iteration)}))


if __name__ == "__main__":
    main()
