"""``python -m pixels2legs.sweep``: many training runs as one program, and a GP search around it.

    python -m pixels2legs.sweep --task cliff --seeds 0 1 2 --step-size 0.01 0.02 0.04 \\
        --noise 0.01:0.04:3 --iterations 50 --out sweeps/cliff
    python -m pixels2legs.sweep --task goal --search 8 --directions-range 64 1024 --out sweeps/g
    python -m pixels2legs.sweep --resume sweeps/cliff

A sweep trains every combination of ``--seeds``, ``--step-size``, ``--noise`` and
``--variant`` (its *members*) together: the members' ARS states are stacked and one
jitted, vmapped ARS iteration advances them all, so M members cost one compilation and give the
accelerator M times the work of one run. Each member is an ordinary run directory under
``OUT/members/`` (its own config.json, progress.csv, TensorBoard scalars and checkpoints), so
``evaluate``, ``render`` and ``train --resume`` work on it like on any run; members that share a
seed start from the same policy and see the same worlds. A member trained on alone that way
leaves the sweep: the sweep's ``--resume`` then refuses, since it would take every member back
to their common iteration.

A variant is a label and train flags that leave the compiled program alone, such as
``--variant "frozen=--ll-from cliff" --variant "tuned=--ll-from cliff --finetune-ll"`` or
``--variant "scratch="``; each gets its members and its own untrained baseline.
``--latent-active 1 2 4 8`` (with ``--latent-dim 8``) is short for one variant per number of
active command dimensions (``latent1`` ...): policies of several latent dimensions in one
program.

After the last iteration every member's unperturbed policy, and every seed's starting policy
(the untrained baseline), is evaluated on the same ``--eval-episodes`` fresh worlds. The sweep
writes ``results.csv`` (one row per member), ``untrained.csv`` (one row per seed),
``results.md`` (one row per setting, mean and spread over seeds, and the untrained row),
``sweep.png`` (learning curves and the score over step size and noise) and ``best.json``, the
config of the setting with the best mean score, which ``python -m pixels2legs.train --config
best.json`` accepts.

``--search N`` tunes what changes array shapes, the numbers of directions and of top directions,
with Gaussian-process bandit search (GP-UCB from the ``bayesian-optimization`` library, as the
paper tuned with GP bandits): each of N trials is a whole sweep at the proposed directions and
top fraction, scored by its best setting; ``search.csv`` and ``search.png`` show the trials and
``best.json`` the best config over all of them.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import shlex
import sys
from pathlib import Path

from pixels2legs.learn import ars, checkpoints, compile_cache, options, search
from pixels2legs.learn.members import (BEST_FILE, SWEEP_FILE, Grid, check_resumable, parse_values,
                                 results_table, run_sweep, sweep_record)
from pixels2legs.learn.trainer import TrainConfig, trainer_for


@dataclasses.dataclass(frozen=True)
class Plan:
    """What a sweep command does: one sweep, or with ``space`` a search of ``trials`` sweeps."""

    base: TrainConfig
    grid: Grid
    out: Path
    eval_episodes: int
    space: search.SearchSpace | None = None
    trials: int = 0

    def to_dict(self) -> dict:
        return {**sweep_record(self.base, self.grid, self.eval_episodes), "trials": self.trials,
                "space": None if self.space is None else dataclasses.asdict(self.space)}

    @classmethod
    def from_dict(cls, data: dict, out: Path) -> Plan:
        grid = Grid(**{k: tuple(v) for k, v in data["grid"].items()})
        space = data.get("space")
        space = None if space is None else search.SearchSpace(
            **{k: tuple(v) for k, v in space.items()})
        return cls(TrainConfig.from_dict(data["base"]), grid, out, data["eval_episodes"],
                   space, data.get("trials", 0))


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.sweep", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    options.add_config_options(parser, leave_out={"seed", "step_size", "noise", "latent_active"})
    parser.add_argument("--seeds", type=int, nargs="+", default=list(Grid.seeds))
    parser.add_argument("--step-size", dest="step_sizes", nargs="+", default=None,
                        metavar="ALPHA", help="ARS step sizes, or LOW:HIGH:N for N geometric "
                                              "steps (default: the config's)")
    parser.add_argument("--noise", dest="noises", nargs="+", default=None, metavar="NU",
                        help="ARS noises, or LOW:HIGH:N (default: the config's)")
    parser.add_argument("--variant", dest="variants", action="append", default=[],
                        metavar="LABEL=FLAGS",
                        help="a variant of the config: train flags that leave the compiled "
                             "program alone (e.g. \"frozen=--ll-from cliff\"); repeat it")
    parser.add_argument("--latent-active", dest="latent_actives", type=int, nargs="+",
                        default=None, metavar="N",
                        help="short for one --variant latentN=\"--latent-active N\" each: "
                             "policies of several latent dimensions in one program")
    parser.add_argument("--eval-episodes", type=int, default=64,
                        help="fresh worlds each member is scored on")
    parser.add_argument("--search", type=int, default=0, metavar="TRIALS",
                        help="GP search over directions and top fraction: this many sweeps")
    parser.add_argument("--directions-range", type=int, nargs=2, default=None,
                        metavar=("LOW", "HIGH"), help="with --search (default 64 1024)")
    parser.add_argument("--top-range", type=float, nargs=2, default=None,
                        metavar=("LOW", "HIGH"), help="top fraction b/N, with --search "
                                                      "(default 0.1 1.0)")
    parser.add_argument("--minutes", type=float, default=None,
                        help="stop (with checkpoints) after this wall-clock budget; --resume")
    parser.add_argument("--out", type=Path, default=None,
                        help="sweep directory (default sweeps/<task>-<time>)")
    parser.add_argument("--resume", type=Path, default=None, metavar="SWEEP_DIR")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    try:
        return options.parse_with_config(parser, argv)
    except options.ConfigFileError as error:
        sys.exit(f"pixels2legs.sweep: error: {error}")


RESUME_KEEPS = {"resume", "iterations", "minutes", "quiet"}


def plan_from_args(args: argparse.Namespace) -> Plan:
    """The checked plan of a new sweep or search; ValueError on bad input."""
    if args.eval_episodes < 1 or args.search < 0:
        raise ValueError("--eval-episodes must be at least 1 and --search at least 0")
    if args.search == 0 and (args.directions_range or args.top_range):
        raise ValueError("--directions-range and --top-range set the --search space; add "
                         "--search TRIALS")
    base, grid = grid_from_args(args)
    space = None
    if args.search:
        d = search.SearchSpace()
        space = search.SearchSpace(tuple(args.directions_range or d.directions),
                                   tuple(args.top_range or d.top_fraction))
    else:
        trainer_for(base)  # refuses a population that does not split over the devices
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = args.out or Path("sweeps") / f"{base.task}-{stamp}"
    if (out / SWEEP_FILE).exists():
        raise ValueError(f"{out} already holds a sweep; continue it with --resume {out}")
    return Plan(base, grid, out, args.eval_episodes, space, args.search)


def grid_from_args(args: argparse.Namespace) -> tuple[TrainConfig, Grid]:
    """A new sweep's base config and grid, checked; ValueError on bad input."""
    options.check_config_args(args)
    a = ars.ARSConfig()
    grid = Grid(seeds=tuple(args.seeds),
                step_sizes=parse_values(args.step_sizes, float) if args.step_sizes
                else (getattr(args, "step_size", a.step_size),),
                noises=parse_values(args.noises, float) if args.noises
                else (getattr(args, "noise", a.noise),),
                variants=variants_from_args(args))
    base = options.config_from_args(argparse.Namespace(**{
        **vars(args), "seed": grid.seeds[0], "step_size": grid.step_sizes[0],
        "noise": grid.noises[0]}))
    grid.members(base)  # refuses a variant that is no train flags or changes the program
    return base, grid


def member_configs(argv: list[str]) -> list[TrainConfig]:
    """The members' configs that the new sweep command ``argv`` would train, in its members'
    order; ValueError on bad input."""
    base, grid = grid_from_args(parse_args(argv))
    return grid.members(base)


def variants_from_args(args: argparse.Namespace) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """``--variant LABEL=FLAGS`` and ``--latent-active N ...`` as (label, flags) pairs."""
    if args.variants and args.latent_actives:
        raise ValueError("--latent-active is short for variants; give it as --variant "
                         "latentN=\"--latent-active N\" beside the other --variant")
    variants = []
    for text in args.variants:
        label, sign, flags = text.partition("=")
        if not sign or not label.strip():
            raise ValueError(f"--variant {text!r} is not LABEL=FLAGS (e.g. \"frozen=--ll-from "
                             "cliff\"; \"scratch=\" for none)")
        variants.append((label.strip(), tuple(shlex.split(flags))))
    variants += [(f"latent{n}", ("--latent-active", str(n))) for n in args.latent_actives or ()]
    return tuple(variants)


def plan_to_resume(args: argparse.Namespace) -> Plan:
    extra = options.changed_options(args, parse_args([]), RESUME_KEEPS)
    if extra:
        raise ValueError(f"--resume continues a sweep with its own plan; drop {extra}")
    if not (args.resume / SWEEP_FILE).is_file():
        raise ValueError(f"{args.resume} is not a sweep directory (no {SWEEP_FILE})")
    plan = Plan.from_dict(json.loads((args.resume / SWEEP_FILE).read_text()), args.resume)
    if args.iterations is not None:
        plan = dataclasses.replace(plan, base=dataclasses.replace(
            plan.base, iterations=args.iterations))
    if plan.space is None:
        check_resumable(plan.base, plan.grid, plan.out)
    return plan


def execute(plan: Plan, resume: bool, minutes: float | None, quiet: bool) -> TrainConfig | None:
    """Run the plan; the best config found (None if ``minutes`` ran out first)."""
    checkpoints.write_json(plan.out / SWEEP_FILE, plan.to_dict())
    if plan.space is not None:
        trials = search.run_search(plan.base, plan.grid, plan.space, plan.trials, plan.out,
                                   plan.eval_episodes, minutes, quiet)
        if len(trials) < plan.trials:
            return None
        best = max(trials, key=lambda t: t["score"])
        return TrainConfig.from_dict(best["best"])
    result = run_sweep(plan.base, plan.grid, plan.out, plan.eval_episodes, minutes, resume,
                       quiet)
    if not result.rows:
        return None
    print(results_table(result.rows, result.untrained))
    return result.best


def main(argv=None) -> None:
    args = parse_args(argv)
    compile_cache.enable()
    try:
        plan = plan_to_resume(args) if args.resume else plan_from_args(args)
    except ValueError as error:
        sys.exit(f"pixels2legs.sweep: error: {error}")
    best = execute(plan, args.resume is not None, args.minutes, args.quiet)
    if best is None:
        print(f"out of time; continue with: python -m pixels2legs.sweep --resume {plan.out}")
        return
    active = best.policy.latent_active
    print(f"best: step size {best.ars.step_size:g}, noise {best.ars.noise:g}, "
          + ("" if active is None else f"{active} of {best.policy.latent_dim} latent dims, ")
          + f"{best.ars.directions} directions, top {best.ars.top}; train it with: "
          f"python -m pixels2legs.train --config {plan.out / BEST_FILE}")


if __name__ == "__main__":
    main()
