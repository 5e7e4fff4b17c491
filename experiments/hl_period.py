"""HL period 1, 50, 150, 300 and variable on goal finding: learning curves (three seeds each)
and the benchmark's speed table for the same periods (``python -m pixels2legs.bench paper``).
``--periods`` picks some of them: their figure is ``goal-<periods>`` unless they are the
default set (``goal``). With ``--cpu`` there is no speed table (the GPU's is the one that
matters), and the default set leaves out period 1, which costs as much as the flat CNN (one to two
hours on a 2-core machine): ``--cpu --periods 1 variable`` runs it beside the variable period.

    python experiments/hl_period.py [--periods 1 50 150 300 variable] [--minutes 15]
                                    [--small | --cpu]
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
    args = p.parse_args()
    exp = Experiment("hl_period", args)
    periods, file = chosen(args.periods, exp.profile)
    results = exp.compare(file, {f"HL period {period}": ["--task", "goal", "--hl-period", period]
                                 for period in periods}, "goal finding: how often the HL decides",
                          sweeps="goal")
    if exp.profile != "cpu":
        speed_table(exp)
    exp.finish_entries({file: results})


def chosen(asked: list[str] | None, profile: str) -> tuple[list[str], str]:
    """The periods to train, in ``PERIODS`` order, and their figure's name: ``goal`` for the
    profile's default set, else ``goal-<periods>`` (so a subset leaves the full figure alone)."""
    default = CPU_PERIODS if profile == "cpu" else PERIODS
    periods = [period for period in PERIODS if period in (asked or default)]
    return periods, "goal" if periods == list(default) else "goal-" + "-".join(periods)


def speed_table(exp: Experiment) -> None:
    """The benchmark's iteration time for each period, copied into the results."""
    speed = exp.work / "speed"
    calls = ["--calls", "20"] if exp.args.small else ["--calls", "1000"]
    bench.main(["paper", "--train-iterations", "0", *calls, "--out", str(speed)])
    for name in ("paper.md", "paper.json"):
        shutil.copy(speed / name, exp.results / name)


if __name__ == "__main__":
    main()
