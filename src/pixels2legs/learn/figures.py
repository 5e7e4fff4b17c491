"""Figures over several runs: learning curves with their spread over seeds, a sweep's score
over step size and noise, a search's trials. Each run is a run directory (its progress.csv and
config.json), so the same curves serve sweeps, experiments and notebooks."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pixels2legs.learn import checkpoints, progress
from pixels2legs.learn.trainer import TrainConfig


X_AXES = {"iteration": "ARS iteration", "episodes": "training episodes",
          "env_steps": "env steps (millions)", "seconds": "training time (s, compilation apart)"}


def curve(run_dir: Path, x: str = "episodes", y: str = "mean_return"):
    """(x, y) arrays of one run's progress.csv; ``x`` is a key of ``X_AXES``."""
    rows = progress.read_rows(Path(run_dir) / progress.CSV_FILE)
    iteration = np.array([int(r["iteration"]) for r in rows])
    values = np.array([float(r[y]) for r in rows])
    if x == "iteration":
        return iteration, values
    if x == "env_steps":
        return np.array([float(r["env_steps"]) for r in rows]) / 1e6, values
    if x == "seconds":
        return np.cumsum([float(r["seconds"]) for r in rows]), values
    config = TrainConfig.from_dict(checkpoints.load_config_dict(Path(run_dir)))
    return iteration * config.ars.population * config.ars.episodes, values


def seed_band(axis, run_dirs: list[Path], label: str, x: str = "episodes",
              y: str = "mean_return", color=None) -> None:
    """The mean over ``run_dirs`` (seeds of one setting) as a line, their min to max as a band;
    runs of different lengths are cut to the shortest."""
    curves = [curve(d, x, y) for d in run_dirs]
    length = min(len(c[0]) for c in curves)
    if length == 0:
        return
    xs = np.mean([c[0][:length] for c in curves], axis=0)
    ys = np.array([c[1][:length] for c in curves])
    line, = axis.plot(xs, ys.mean(axis=0), label=f"{label} ({len(run_dirs)} seeds)", color=color)
    axis.fill_between(xs, ys.min(axis=0), ys.max(axis=0), color=line.get_color(), alpha=0.2)
    axis.set_xlabel(X_AXES[x])
    axis.set_ylabel(y.replace("_", " "))
    axis.grid(alpha=0.3)


def draw_sweep(path: Path, rows: list[dict], run_dirs: list[Path], title: str) -> None:
    """Learning curves per setting over seeds, and the evaluation return grid: step size
    (and, where the sweep has variants, the variant) against noise."""
    dirs = dict(zip([r["member"] for r in rows], run_dirs))
    lines = list(dict.fromkeys((r["step_size"], r.get("variant", "")) for r in rows))
    noises = sorted({r["noise"] for r in rows})
    fig = Figure(figsize=(12, 4.8), constrained_layout=True)
    left, right = fig.subplots(1, 2)
    score = np.full((len(lines), len(noises)), np.nan)
    for (i, (step_size, variant)), (j, noise) in itertools.product(enumerate(lines),
                                                                   enumerate(noises)):
        group = [r for r in rows if (r["step_size"], r.get("variant", ""), r["noise"])
                 == (step_size, variant, noise)]
        named = f", {variant}" if variant else ""
        seed_band(left, [dirs[r["member"]] for r in group],
                  f"step {step_size:g}, noise {noise:g}{named}", x="iteration")
        score[i, j] = np.mean([r["mean_return"] for r in group])
    left.set_title("training return of the perturbed population")
    left.legend(fontsize=7)
    image = right.imshow(score, origin="lower", cmap="viridis", aspect="auto")
    middle = (np.nanmin(score) + np.nanmax(score)) / 2
    for (i, j), value in np.ndenumerate(score):  # dark text on viridis' bright end
        right.text(j, i, f"{value:.2f}", ha="center", va="center",
                   color="black" if value > middle else "white")
    right.set_xticks(range(len(noises)), [f"{n:g}" for n in noises])
    right.set_yticks(range(len(lines)), [f"{s:g}" + (f", {v}" if v else "") for s, v in lines])
    right.set_xlabel("noise (nu)")
    right.set_ylabel("step size (alpha)")
    right.set_title("evaluation return, mean over seeds")
    fig.colorbar(image, ax=right)
    fig.suptitle(title)
    fig.savefig(path, dpi=90)


def draw_search(path: Path, trials: list[dict]) -> None:
    """Each trial's best score in order, and where the trials fell in directions x top."""
    fig = Figure(figsize=(11, 4.2), constrained_layout=True)
    left, right = fig.subplots(1, 2)
    scores = [t["score"] for t in trials]
    left.plot(range(len(trials)), scores, "o-", label="trial")
    left.plot(range(len(trials)), np.maximum.accumulate(scores), "--", label="best so far")
    left.set_xlabel("trial")
    left.set_ylabel("best setting's evaluation return")
    left.legend()
    left.grid(alpha=0.3)
    points = right.scatter([t["directions"] for t in trials],
                           [t["top"] / t["directions"] for t in trials], c=scores, s=60,
                           cmap="viridis")
    right.set_xscale("log", base=2)
    right.set_xlabel("directions (N)")
    right.set_ylabel("top fraction (b / N)")
    fig.colorbar(points, ax=right, label="score")
    fig.suptitle("Gaussian-process search over directions and top directions")
    fig.savefig(path, dpi=90)
