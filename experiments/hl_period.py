"""HL period 1, 50, 150, 300 and variable on goal finding (the paper's task; ``--task`` picks
another): learning curves (three seeds each) and the benchmark's speed table for the same periods
(``python -m pixels2legs.bench paper``).
Periods 50, 150 and 300 train as the variable schedule with its duration held (``--hl-hold``),
so that they and the variable period are variants of one sweep program; period 1, whose HL runs
at every step, is a sweep of its own. The CPU study trains each period as its own sweep.
``--periods`` picks some of them: their figure is ``<task>-<periods>`` unless they are the
default set (``<task>``, e.g. ``goal``). With ``--cpu`` there is no speed table (the GPU's is
the one that matters), and the default set leaves out period 1, which costs as much as the flat
CNN (one to two hours on a 2-core machine): ``--cpu --periods 1 variable`` runs it beside the
variable period.

    python experiments/hl_period.py [--periods 1 50 150 300 variable] [--task goal]
                                    [--minutes 15] [--small | --cpu]
    python experiments/hl_period.py --cpu --periods 1 variable
"""

import shutil

from common import Experiment, parser

from pixels2legs.bench import parts as bench

PERIODS = ("1", "50", "150", "300", "variable")
CPU_PERIODS = PERIODS[1:]  # period 1 costs a CPU what the flat CNN does


def main() -> None:
    p = parser(__doc__, cpu_study=True)
    p.add_argument("--periods", nargs="+", choices=PERIODS,
                   help="the HL periods to train (default: all; with --cpu all but 1)")
    p.add_argument("--task", default="goal", choices=["goal", "cliff", "maze"],
                   help="the task they train on (default: goal finding, the paper's)")
    args = p.parse_args()
    exp = Experiment("hl_period", args)
    periods, file = chosen(args.periods, exp.profile, args.task)
    title = f"{args.task}: how often the HL decides"
    if exp.profile == "cpu":
        results = exp.compare(file, {label(p): ["--task", args.task, "--hl-period", p]
                                     for p in periods}, title, sweeps=args.task)
    else:
        results = one_program(exp, periods, file, title, args.task)
        speed_table(exp)
    exp.finish_entries({file: results})


def label(period: str) -> str:
    return f"HL period {period}"


def one_program(exp: Experiment, periods: list[str], file: str, title: str,
                task: str = "goal") -> dict:
    """Periods 50, 150, 300 (held: ``--hl-hold``) and variable on ``task`` as variants of one
    sweep program, period 1 (its own program: the HL at every step) as a sweep beside it."""
    alone = {label(p): ["--task", task, "--hl-period", p] for p in periods if p == "1"}
    held = {label(p): [] if p == "variable" else ["--hl-hold", p]
            for p in periods if p != "1"}
    if not held:
        return exp.compare(file, alone, title, sweeps=task)
    return exp.compare_members(file, ["--task", task], held, title, alone=alone, sweeps=task)


def chosen(asked: list[str] | None, profile: str, task: str = "goal") -> tuple[list[str], str]:
    """The periods to train, in ``PERIODS`` order, and their figure's name: ``task`` for the
    profile's default set, else ``<task>-<periods>`` (so a subset leaves the full figure alone)."""
    default = CPU_PERIODS if profile == "cpu" else PERIODS
    periods = [period for period in PERIODS if period in (asked or default)]
    return periods, task if periods == list(default) else f"{task}-" + "-".join(periods)


def speed_table(exp: Experiment) -> None:
    """The benchmark's control-step time for each period (inference, no training), copied
    into the results."""
    speed = exp.work / "speed"
    calls = ["--calls", "20"] if exp.args.small else ["--calls", "1000"]
    bench.main(["paper", "--train-iterations", "0", *calls, "--out", str(speed)])
    for name in ("paper.md", "paper.json"):
        shutil.copy(speed / name, exp.results / name)


if __name__ == "__main__":
    main()
