"""How fast a run climbs per training minute: least-squares slopes of its ``progress.csv``.

    python experiments/climb.py RUN_DIR [RUN_DIR ...] [--skip N] [--first N]

For each run, the slope of the training episodes' goal share (points, that is percent; also
per iteration) and of the mean training return against cumulative training minutes (the
``seconds`` column), each with one standard error. Branches trained on different cards or
populations compare by these per-minute slopes; the iterations of one run compare by its own
curve. ``--skip N`` leaves out the first N iterations and ``--first N`` keeps the N after them
(to compare equal stretches: ``--skip 38 --first 38`` is iterations 39 to 76).
"""

from __future__ import annotations

import argparse

import numpy as np

from pixels2legs.learn import figures


def slope(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """The least-squares slope of y on x and its standard error (NaN below 3 points)."""
    if len(x) < 3:
        return float("nan"), float("nan")
    design = np.stack([np.ones_like(x), x], axis=1)
    coef, residual, *_ = np.linalg.lstsq(design, y, rcond=None)
    variance = float(residual[0]) / (len(x) - 2) if residual.size else 0.0
    spread = np.sum((x - x.mean()) ** 2)
    return float(coef[1]), float(np.sqrt(variance / spread))


def climb(run_dir: str, first: int | None = None, skip: int = 0) -> dict:
    """Per-minute slopes of the goal share (points) and the mean return of ``run_dir``'s
    ``first`` iterations (all by default) after its first ``skip``."""
    seconds, goal = figures.curve(run_dir, "seconds", "goal")
    _, returns = figures.curve(run_dir, "seconds", "mean_return")
    if not 0 <= skip < len(seconds):
        raise ValueError(f"{run_dir} has {len(seconds)} iterations: --skip {skip} leaves none; "
                         f"skip fewer")
    began = seconds[skip - 1] if skip else 0.0
    kept = slice(skip, None if first is None else skip + first)
    minutes, goal, returns = seconds[kept] / 60.0, 100.0 * goal[kept], returns[kept]
    span = minutes[-1] - began / 60.0
    return {"iterations": len(minutes), "minutes": float(span),
            "seconds_per_iteration": float(span * 60 / len(minutes)),
            "goal_points_per_minute": slope(minutes, goal),
            "goal_points_per_iteration": slope(np.arange(len(goal), dtype=float), goal),
            "return_per_minute": slope(minutes, returns)}


def line(name: str, c: dict) -> str:
    g, r, i = c["goal_points_per_minute"], c["return_per_minute"], c["goal_points_per_iteration"]
    return (f"{name}: {c['iterations']} iterations in {c['minutes']:.1f} min "
            f"({c['seconds_per_iteration']:.1f} s each); goal share {g[0]:+.2f} ± {g[1]:.2f} "
            f"points/min ({i[0]:+.3f} ± {i[1]:.3f} an iteration); "
            f"return {r[0]:+.3f} ± {r[1]:.3f} /min")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--first", type=int, default=None,
                        help="only the N iterations after the skipped ones")
    parser.add_argument("--skip", type=int, default=0, help="leave out the first N iterations")
    args = parser.parse_args(argv)
    for run in args.runs:
        try:
            print(line(run, climb(run, args.first, args.skip)))
        except ValueError as error:
            parser.exit(2, f"climb.py: error: {error}\n")


if __name__ == "__main__":
    main()
