"""How fast a run climbs per training minute: least-squares slopes of its ``progress.csv``.

    python experiments/climb.py RUN_DIR [RUN_DIR ...] [--first N]

For each run, the slope of the training episodes' goal share (points, that is percent) and of
the mean training return against cumulative training minutes (the ``seconds`` column), each
with one standard error. Branches trained on different cards or populations compare by these
per-minute slopes; the iterations of one run compare by its own curve. ``--first N`` keeps the
first N iterations only (to compare equal stretches).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np


def rows_of(run_dir: str, first: int | None = None) -> list[dict]:
    with open(Path(run_dir) / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    return rows[:first] if first else rows


def slope(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """The least-squares slope of y on x and its standard error (NaN below 3 points)."""
    if len(x) < 3:
        return float("nan"), float("nan")
    design = np.stack([np.ones_like(x), x], axis=1)
    coef, residual, *_ = np.linalg.lstsq(design, y, rcond=None)
    variance = float(residual[0]) / (len(x) - 2) if residual.size else 0.0
    spread = np.sum((x - x.mean()) ** 2)
    return float(coef[1]), float(np.sqrt(variance / spread))


def climb(rows: list[dict]) -> dict:
    """Per-minute slopes of the goal share (points) and the mean return of ``rows``."""
    minutes = np.cumsum([float(r["seconds"]) for r in rows]) / 60.0
    goal = 100.0 * np.array([float(r.get("goal") or 0.0) for r in rows])
    returns = np.array([float(r["mean_return"]) for r in rows])
    return {"iterations": len(rows), "minutes": float(minutes[-1]),
            "seconds_per_iteration": float(minutes[-1] * 60 / len(rows)),
            "goal_points_per_minute": slope(minutes, goal),
            "return_per_minute": slope(minutes, returns)}


def line(name: str, c: dict) -> str:
    g, r = c["goal_points_per_minute"], c["return_per_minute"]
    return (f"{name}: {c['iterations']} iterations in {c['minutes']:.1f} min "
            f"({c['seconds_per_iteration']:.1f} s each); goal share {g[0]:+.2f} ± {g[1]:.2f} "
            f"points/min; return {r[0]:+.3f} ± {r[1]:.3f} /min")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--first", type=int, default=None, help="only the first N iterations")
    args = parser.parse_args(argv)
    for run in args.runs:
        print(line(run, climb(rows_of(run, args.first))))


if __name__ == "__main__":
    main()
