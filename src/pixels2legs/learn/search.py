"""Gaussian-process search over what one sweep program cannot vmap: the number of ARS directions
and the fraction of them kept (both change array shapes, so each value is its own program).

GP-UCB from the ``bayesian-optimization`` library proposes (log2 directions, top fraction); each
trial is a whole sweep (``pixels2legs.learn.members.run_sweep``) in ``OUT/trial-NN/`` at those
values, scored by the mean evaluation return of its best (step size, noise) setting over seeds.
Trials are recorded in ``trial.json`` as they start and end, so a killed search resumes the trial it
was in and feeds the finished ones back to the GP.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import jax
from bayes_opt import BayesianOptimization, acquisition

from pixels2legs.learn import checkpoints, figures, members
from pixels2legs.learn.trainer import TrainConfig

TRIAL_FILE = "trial.json"
UCB_KAPPA = 2.576  # the library's default exploration weight


@dataclasses.dataclass(frozen=True)
class SearchSpace:
    directions: tuple[int, int] = (64, 1024)  # N, low and high
    top_fraction: tuple[float, float] = (0.1, 1.0)  # b / N, low and high

    def __post_init__(self):
        low, high = self.directions
        if not 1 <= low <= high:
            raise ValueError(f"empty search range: --directions-range {low} {high} needs "
                             "1 <= LOW <= HIGH")
        low, high = self.top_fraction
        if not 0 < low <= high <= 1:
            raise ValueError(f"empty search range: --top-range {low} {high} needs "
                             "0 < LOW <= HIGH <= 1")

    @property
    def bounds(self) -> dict[str, tuple[float, float]]:
        return {"log2_directions": tuple(math.log2(d) for d in self.directions),
                "top_fraction": self.top_fraction}

    def config(self, base: TrainConfig, point: dict) -> TrainConfig:
        """``base`` with the point's directions (a multiple of the device count) and top."""
        devices = jax.device_count()
        low, high = self.directions
        directions = round(2.0 ** float(point["log2_directions"]) / devices) * devices
        directions = min(max(directions, math.ceil(low / devices) * devices), high)
        top = min(max(round(float(point["top_fraction"]) * directions), 1), directions)
        return dataclasses.replace(base, ars=dataclasses.replace(base.ars, directions=directions,
                                                                 top=top))


def optimizer(space: SearchSpace, seed: int) -> BayesianOptimization:
    return BayesianOptimization(
        f=None, pbounds=space.bounds, random_state=seed, verbose=0, allow_duplicate_points=True,
        acquisition_function=acquisition.UpperConfidenceBound(kappa=UCB_KAPPA))


def read_trial(trial_dir: Path) -> dict | None:
    path = trial_dir / TRIAL_FILE
    return json.loads(path.read_text()) if path.exists() else None


def run_trial(base: TrainConfig, grid: members.Grid, space: SearchSpace, point: dict,
              trial_dir: Path, eval_episodes: int, minutes: float | None, quiet: bool) -> dict:
    """One trial's sweep (resumed where a previous process left it); its record."""
    config = space.config(base, point)
    resume = (trial_dir / members.SWEEP_FILE).exists()
    record = {"point": point, "directions": config.ars.directions, "top": config.ars.top,
              "score": None}
    checkpoints.write_json(trial_dir / TRIAL_FILE, record)
    checkpoints.write_json(trial_dir / members.SWEEP_FILE,
                       members.sweep_record(config, grid, eval_episodes))
    result = members.run_sweep(config, grid, trial_dir, eval_episodes, minutes, resume, quiet)
    if math.isnan(result.best_score):  # out of time
        return record
    record.update(score=result.best_score, best=result.best.to_dict())
    checkpoints.write_json(trial_dir / TRIAL_FILE, record)
    return record


def run_search(base: TrainConfig, grid: members.Grid, space: SearchSpace, trials: int, out: Path,
               eval_episodes: int, minutes: float | None = None, quiet: bool = False
               ) -> list[dict]:
    """``trials`` GP-proposed sweeps; writes search.csv, search.png and the overall best.json.
    Returns the finished trials' records (fewer than ``trials`` if ``minutes`` ran out)."""
    gp, done = optimizer(space, base.seed), []
    deadline = None if minutes is None else time.perf_counter() + 60.0 * minutes
    for t in range(trials):
        trial_dir = out / f"trial-{t:02d}"
        record = read_trial(trial_dir)
        if record is None or record["score"] is None:
            point = gp.suggest() if record is None else record["point"]
            point = {k: float(v) for k, v in point.items()}
            left = None if deadline is None else max(deadline - time.perf_counter(), 1.0) / 60.0
            record = run_trial(base, grid, space, point, trial_dir, eval_episodes, left, quiet)
            if record["score"] is None:
                break
        gp.register(params=record["point"], target=record["score"])
        done.append({"trial": t, **record})
        print(f"trial {t}: {record['directions']} directions, top {record['top']}: "
              f"score {record['score']:.3f}")
    if done:
        write_search(out, done)
    return done


def write_search(out: Path, trials: list[dict]) -> None:
    fields = ["trial", "directions", "top", "score", "step_size", "noise"]
    lines = [",".join(fields)]
    for t in trials:
        ars = t["best"]["ars"]
        lines.append(",".join(str(v) for v in (t["trial"], t["directions"], t["top"],
                                                t["score"], ars["step_size"], ars["noise"])))
    (out / "search.csv").write_text("\n".join(lines) + "\n")
    figures.draw_search(out / "search.png", trials)
    best = max(trials, key=lambda t: t["score"])
    checkpoints.write_json(out / members.BEST_FILE, best["best"])
