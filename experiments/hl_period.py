"""HL period 1, 50, 150, 300 and variable on goal finding: learning curves (three seeds each)
and the benchmark's speed table for the same periods (``python -m pixels2legs.bench paper``).
``--periods`` picks some of them. With ``--cpu`` there is no speed table (the GPU's is the one
that matters), and period 1 costs as much as the flat CNN (about 2 h on a 2-core machine).

    python experiments/hl_period.py [--periods 1 50 150 300 variable] [--minutes 10]
                                    [--small | --cpu]
"""

import shutil

from common import Experiment, parser

from pixels2legs import bench

PERIODS = ("1", "50", "150", "300", "variable")


def main() -> None:
    p = parser(__doc__, cpu_study=True)
    p.add_argument("--periods", nargs="+", default=list(PERIODS), choices=PERIODS,
                   help="the HL periods to train (default: all)")
    args = p.parse_args()
    exp = Experiment("hl_period", args)
    results = exp.compare("goal", {f"HL period {period}": ["--task", "goal", "--hl-period", period]
                                   for period in args.periods},
                          "goal finding: how often the HL decides")
    if exp.profile != "cpu":
        speed_table(exp)
    exp.finish(results)


def speed_table(exp: Experiment) -> None:
    """The benchmark's iteration time for each period, copied into the results."""
    speed = exp.work / "speed"
    calls = ["--calls", "20"] if exp.args.small else ["--calls", "1000"]
    bench.main(["paper", "--train-iterations", "0", *calls, "--out", str(speed)])
    for name in ("paper.md", "paper.json"):
        shutil.copy(speed / name, exp.results / name)


if __name__ == "__main__":
    main()
