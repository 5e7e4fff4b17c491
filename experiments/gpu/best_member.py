"""Print a sweep's members, best first by the mean training return of their last five
iterations: run directory, last iteration, that return.

    python experiments/gpu/best_member.py SWEEP_DIR
"""

import sys
from pathlib import Path

from pixels2legs.learn import progress


def members(sweep_dir: Path) -> list[tuple[float, Path, str]]:
    rows = []
    for member in sorted((sweep_dir / "members").glob("*")):
        log = progress.read_rows(member / progress.CSV_FILE)
        if log:
            tail = log[-5:]
            mean = sum(float(r["mean_return"]) for r in tail) / len(tail)
            rows.append((mean, member, log[-1]["iteration"]))
    return sorted(rows, key=lambda row: -row[0])


if __name__ == "__main__":
    for mean, member, iteration in members(Path(sys.argv[1])):
        print(f"{member}\t{iteration}\t{mean:.3f}")
