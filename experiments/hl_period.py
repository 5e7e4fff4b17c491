"""HL period 1, 50, 150, 300 and variable on goal finding: learning curves (three seeds each)
and the benchmark's speed table for the same periods (``python -m pixels2legs.bench paper``).

    python experiments/hl_period.py [--minutes 10] [--small]
"""

import shutil

from common import Experiment, parser

from pixels2legs import bench


def main() -> None:
    args = parser(__doc__).parse_args()
    exp = Experiment("hl_period", args)
    results = exp.compare("goal", {f"HL period {p}": ["--task", "goal", "--hl-period", p]
                                   for p in ("1", "50", "150", "300", "variable")},
                          "goal finding: how often the HL decides")
    speed = exp.work / "speed"
    calls = ["--calls", "20"] if args.small else ["--calls", "1000"]
    bench.main(["paper", "--train-iterations", "0", *calls, "--out", str(speed)])
    for name in ("paper.md", "paper.json"):
        shutil.copy(speed / name, exp.results / name)
    exp.finish(results)


if __name__ == "__main__":
    main()
