"""``python -m pixels2legs.train``: train a policy on a task with ARS, one program per iteration.

    python -m pixels2legs.train --task cliff --policy hrl --hl-period variable --iterations 200
    python -m pixels2legs.train --resume runs/cliff-hrl-seed0-20261213-120000
    python -m pixels2legs.train --task maze --ll-from runs/goal-hrl-.../checkpoints/200
    python -m pixels2legs.train --config sweeps/cliff/best.json --iterations 400
    python -m pixels2legs.train --coordinator host0:8476 --num-processes 2 --process-id 0 ...

A run directory (``--run-dir``, default ``runs/<task>-<policy>-seed<N>-<time>``) receives the
resolved config (``config.json``), one CSV row and TensorBoard scalars per iteration, orbax
checkpoints every ``--checkpoint-every`` iterations and at the end, a learning-curve PNG and
``summary.json`` (compile time, speed, peak device memory, library versions). ``--resume
RUN_DIR`` continues from the last checkpoint with the run's own config (``--iterations`` may
raise the target) and ends with the same parameters as an uninterrupted run. Every GPU JAX sees
takes a share of the population; ``--coordinator``, ``--num-processes`` and ``--process-id``
(one process per host) join several hosts into one run (``pixels2legs.hosts``,
``docs/multi-gpu.md``).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import sys
from pathlib import Path

import jax

from pixels2legs import ars, checkpoints, compile_cache, curriculum, hosts, policy, presets
from pixels2legs import progress, rollout, tasks
from pixels2legs.trainer import TrainConfig, Trainer, iterate, trainer_for


@dataclasses.dataclass
class Run:
    config: TrainConfig
    trainer: Trainer
    state: ars.ARSState
    run_dir: Path


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.train", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_config_options(parser)
    parser.add_argument("--minutes", type=float, default=None,
                        help="stop (with a checkpoint) after the iteration that passes this "
                             "wall-clock budget; --resume continues")
    parser.add_argument("--run-dir", type=Path, default=None)
    parser.add_argument("--resume", type=Path, default=None, metavar="RUN_DIR")
    hosts.add_options(parser)
    return parse_with_config(parser, argv)


def add_config_options(parser: argparse.ArgumentParser, leave_out=()) -> None:
    """The options that make up a ``TrainConfig`` (but those in ``leave_out``), and --config."""
    d, a, h = TrainConfig(), ars.ARSConfig(), curriculum.Curriculum()
    options = [
        ("--task", dict(default=d.task, help=f"one of {', '.join(tasks.names())}")),
        ("--policy", dict(default=d.policy.kind, help=", ".join(policy.KINDS))),
        ("--hl-period", dict(default="variable", help="variable or a fixed period of 1, 50, "
                             "150 or 300 LL steps (the cnn policy: 1)")),
        ("--hl-grid", dict(type=int, default=d.schedule.grid,
                           help="LL steps between HL passes of the variable period")),
        ("--latent-dim", dict(type=int, default=d.policy.latent_dim, help="1, 2, 4, 8")),
        ("--ll-command-init", dict(type=float, default=d.policy.ll_command_init, metavar="STD",
                                   help="start the LL's weights on the command at this std "
                                        "(default 0: zero, as the paper)")),
        ("--seed", dict(type=int, default=d.seed)),
        ("--iterations", dict(type=int, default=None,
                              help=f"ARS iterations (default {d.iterations})")),
        ("--max-steps", dict(type=int, default=d.max_steps, help="LL steps per episode")),
        ("--horizon-start", dict(type=int, default=h.start, metavar="STEPS",
                                 help="start training on episodes cut at STEPS LL steps, "
                                      "lengthened as the population survives them (default: "
                                      "whole episodes; pixels2legs.curriculum)")),
        ("--horizon-survival", dict(type=float, default=h.survival,
                                    help="share of episodes living to the horizon that "
                                         "lengthens it")),
        ("--horizon-growth", dict(type=float, default=h.growth,
                                  help="factor by which the horizon lengthens")),
        ("--unroll", dict(type=int, default=d.schedule.unroll,
                          help="LL steps per turn of the rollout's scan (speed only)")),
        ("--directions", dict(type=int, default=a.directions, help="ARS N")),
        ("--top", dict(type=int, default=a.top, help="ARS b, directions kept")),
        ("--step-size", dict(type=float, default=a.step_size, help="ARS alpha")),
        ("--noise", dict(type=float, default=a.noise, help="ARS nu")),
        ("--episodes", dict(type=int, default=a.episodes, help="per perturbation")),
        ("--optimizer", dict(default=a.optimizer, choices=ars.OPTIMIZERS,
                             help="ars: the V2-t step (the paper's); adam: Adam on its gradient "
                                  "estimate, --step-size being Adam's (try 0.002)")),
        ("--checkpoint-every", dict(type=int, default=d.checkpoint_every)),
        ("--ll-from", dict(default=None, metavar="CHECKPOINT",
                           help="load this run's (or checkpoint's) LL and freeze it")),
        ("--finetune-ll", dict(action="store_true", help="train the loaded LL too")),
        ("--config", dict(default=None, metavar="FILE_OR_PRESET",
                          help="a config.json (a run's, or a sweep's best.json) or a preset "
                               f"({', '.join(presets.names())}) giving the defaults; the "
                               "flags given override it"))]
    for flag, kwargs in options:
        if flag[2:].replace("-", "_") not in leave_out:
            parser.add_argument(flag, **kwargs)


def parse_with_config(parser: argparse.ArgumentParser, argv=None) -> argparse.Namespace:
    """Parse ``argv``; with ``--config FILE``, that config gives the defaults flags override."""
    args = parser.parse_args(argv)
    if args.config is not None:
        try:
            path = presets.config_path(args.config)
        except ValueError as error:
            parser.error(str(error))
        try:
            config = TrainConfig.from_dict(json.loads(path.read_text()))
        except (OSError, ValueError, TypeError, KeyError) as error:
            sys.exit(f"{parser.prog.split()[-1]}: error: --config {args.config} is not a "
                     f"pixels2legs train config ({type(error).__name__}: {error})")
        parser.set_defaults(**flags_of(config))
        args = parser.parse_args(argv)
    return args


def flags_of(config: TrainConfig) -> dict:
    """``config`` as the values of the command line's options."""
    a = config.ars
    return {"task": config.task, "policy": config.policy.kind,
            "hl_period": str(config.schedule.hl_period), "hl_grid": config.schedule.grid,
            "unroll": config.schedule.unroll, "horizon_start": config.curriculum.start,
            "horizon_survival": config.curriculum.survival,
            "horizon_growth": config.curriculum.growth,
            "latent_dim": config.policy.latent_dim,
            "ll_command_init": config.policy.ll_command_init, "seed": config.seed,
            "iterations": config.iterations, "max_steps": config.max_steps,
            "directions": a.directions, "top": a.top, "step_size": a.step_size,
            "noise": a.noise, "episodes": a.episodes, "optimizer": a.optimizer,
            "checkpoint_every": config.checkpoint_every, "ll_from": config.ll_from,
            "finetune_ll": config.finetune_ll}


RESUME_KEEPS = {"resume", "iterations", "minutes", *hosts.OPTIONS}  # what --resume may take


def check_args(args: argparse.Namespace) -> None:
    """Refuse what the configs cannot see: bad numbers and options that do not go together."""
    if args.minutes is not None and not args.minutes > 0:
        raise ValueError(f"--minutes {args.minutes} must be a positive number of minutes")
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} must be zero or positive")
    if args.resume is not None:
        extra = changed_options(args, parse_args([]), RESUME_KEEPS)
        if extra:
            raise ValueError(f"--resume continues a run with its own config; drop {extra} "
                             "(only --iterations and --minutes may change)")
    check_config_args(args)


def changed_options(args: argparse.Namespace, defaults: argparse.Namespace, keeps: set) -> str:
    """The options given a value other than their default, but those in ``keeps``, as flags
    ("--noise, --task"); empty if none."""
    given = vars(defaults)
    extra = sorted(k for k, v in vars(args).items() if k not in keeps and v != given.get(k))
    return ", ".join("--" + k.replace("_", "-") for k in extra)


def check_config_args(args: argparse.Namespace) -> None:
    """Refuse config options that do not go together (shared with the sweep's command line)."""
    if args.hl_grid != TrainConfig().schedule.grid and args.hl_period != "variable":
        raise ValueError(f"--hl-grid sets the variable period's grid; HL period "
                         f"{args.hl_period} is fixed")
    if args.ll_from is not None and args.policy == "cnn":
        raise ValueError("--ll-from gives an LL to a hierarchical policy; the cnn policy has none")


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    period = rollout.parse_period(args.hl_period)
    return TrainConfig(
        task=args.task, policy=policy.PolicyConfig(kind=args.policy, latent_dim=args.latent_dim,
                                                   ll_command_init=args.ll_command_init),
        schedule=rollout.Schedule(hl_period=period, grid=args.hl_grid, unroll=args.unroll),
        ars=ars.ARSConfig(directions=args.directions, top=args.top, step_size=args.step_size,
                          noise=args.noise, episodes=args.episodes, optimizer=args.optimizer),
        max_steps=args.max_steps, seed=args.seed,
        curriculum=curriculum.Curriculum(start=args.horizon_start,
                                         survival=args.horizon_survival,
                                         growth=args.horizon_growth),
        iterations=TrainConfig.iterations if args.iterations is None else args.iterations,
        checkpoint_every=args.checkpoint_every,
        ll_from=None if args.ll_from is None else str(args.ll_from),
        finetune_ll=args.finetune_ll)


def default_run_dir(config: TrainConfig) -> Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{config.task}-{config.policy.kind}-seed{config.seed}-{stamp}"


def prepare(args: argparse.Namespace) -> Run:
    """Everything checked and loaded before anything compiles; ValueError on bad input."""
    check_args(args)
    if args.resume is not None:
        return prepare_resume(args.resume, args.iterations)
    config = config_from_args(args)
    run_dir = args.run_dir or default_run_dir(config)
    if (run_dir / checkpoints.CONFIG_FILE).exists():
        raise checkpoints.CheckpointError(f"{run_dir} already holds a run; continue it with "
                                          f"--resume {run_dir} or choose another --run-dir")
    hosts.barrier("run directory checked")  # by every process, before process 0 writes to it
    trainer = trainer_for(config)
    state = fresh_state(config, trainer)
    checkpoints.save_config_dict(run_dir, config.to_dict())
    return Run(config, trainer, state, run_dir)


def prepare_resume(run_dir: Path, iterations: int | None) -> Run:
    try:
        config = TrainConfig.from_dict(checkpoints.load_config_dict(run_dir))
    except (TypeError, KeyError) as error:
        raise checkpoints.CheckpointError(f"{run_dir}/config.json is not a pixels2legs train "
                                          f"config ({error})") from None
    if iterations is not None:
        config = dataclasses.replace(config, iterations=iterations)
        checkpoints.save_config_dict(run_dir, config.to_dict())
    trainer = trainer_for(config)
    if not checkpoints.manager(run_dir).all_steps():  # killed before its first checkpoint
        return Run(config, trainer, fresh_state(config, trainer), run_dir)
    tree = checkpoints.restore(run_dir)
    checkpoints.check_params(tree["params"], trainer.template, f"--resume {run_dir}")
    checkpoints.discard_after(run_dir, int(tree["iteration"]))
    state = checkpoints.state_from_tree(tree, trainer.ravel, config.max_steps)
    return Run(config, trainer, state, run_dir)


def fresh_state(config: TrainConfig, trainer: Trainer) -> ars.ARSState:
    """The state a run starts from: a new policy, or one with the ``--ll-from`` LL."""
    if config.ll_from is None:
        return trainer.initial_state(config.seed)
    return transfer_state(config, trainer)


def transfer_state(config: TrainConfig, trainer: Trainer) -> ars.ARSState:
    """A fresh state whose LL (and its input statistics) come from ``config.ll_from``."""
    source_dir, iteration = checkpoints.run_dir_of(config.ll_from)
    source = TrainConfig.from_dict(checkpoints.load_config_dict(source_dir))
    if not source.policy.hierarchical:
        raise checkpoints.CheckpointError(f"--ll-from {config.ll_from}: a {source.policy.kind} "
                                          "policy has no LL to transfer")
    if source.policy.latent_dim != config.policy.latent_dim:
        raise checkpoints.CheckpointError(
            f"--ll-from {config.ll_from} has latent dimension {source.policy.latent_dim}; "
            f"this run uses {config.policy.latent_dim} (set --latent-dim to match)")
    tree = checkpoints.restore(source_dir, iteration)
    checkpoints.check_params(tree["params"]["low"], trainer.template["low"],
                             f"--ll-from {config.ll_from}")
    stats = ars.RunningStats(**tree["obs"])
    return trainer.initial_state(config.seed, ll_params=tree["params"]["low"],
                                 freeze_ll=not config.finetune_ll, ll_stats=stats)


def train(run: Run, quiet: bool = False, minutes: float | None = None) -> ars.ARSState:
    """Iterate to ``config.iterations`` (or for ``minutes``), logging and checkpointing."""
    config, trainer, state = run.config, run.trainer, run.state
    mgr = checkpoints.manager(run.run_dir)
    start = int(state.iteration)
    if not mgr.all_steps():
        checkpoints.save(mgr, state, trainer.unravel)
    compiled = trainer.compiled(state)
    compile_s = trainer.compile_seconds
    log = progress.ProgressLog(run.run_dir, start, config.iterations, trainer.envs, quiet,
                               minutes)
    log.message(f"{config.task} / {config.policy.kind} / HL {config.schedule.hl_period}: "
                f"{trainer.envs} envs per iteration on {jax.device_count()} "
                f"{jax.devices()[0].platform} device(s); compiled in {compile_s:.1f} s")
    for state, stats, seconds, out_of_time in iterate(compiled, state, config.iterations,
                                                      minutes):
        iteration = int(state.iteration)
        log.record(iteration, stats, seconds)
        if (iteration % config.checkpoint_every == 0 or iteration == config.iterations
                or out_of_time):
            checkpoints.save(mgr, state, trainer.unravel)
        if out_of_time:
            log.message(f"stopping after {minutes} minutes at iteration {iteration}")
    mgr.wait_until_finished()
    log.close(compile_s)
    return state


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
    state = train(run, minutes=args.minutes)
    print(json.dumps({"run_dir": str(run.run_dir), "iteration": int(state.iteration)}))


if __name__ == "__main__":
    main()
