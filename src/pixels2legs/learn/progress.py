"""Training progress: a progress bar, ``progress.csv``, TensorBoard scalars, the learning-curve
PNG and ``summary.json`` of a run directory, and the library versions every result records.

On resume the CSV keeps only the rows up to the restored iteration, so that a run that was killed
and continued logs each iteration once.
"""

from __future__ import annotations

import csv
import importlib.metadata
import json
import sys
import time
from pathlib import Path

import jax
import numpy as np
from matplotlib.figure import Figure
from tqdm import tqdm

from pixels2legs.formatting import rate
from pixels2legs.learn import checkpoints, hosts
from pixels2legs.envs.world import Reason


CSV_FILE = "progress.csv"
PLOT_FILE = "progress.png"
SUMMARY_FILE = "summary.json"
REASONS = [reason.name.lower() for reason in Reason if reason != Reason.RUNNING]
COLUMNS = ["iteration", "env_steps", "mean_return", "max_return", "mean_length",
           "mean_decisions", "steps_per_s", "lived_share", "seconds", "horizon", *REASONS]


class ProgressLog:
    """A run's log; in a multi-host run only process 0 writes and shows it."""

    def __init__(self, run_dir: Path, start: int, iterations: int, envs: int, quiet=False,
                 minutes: float | None = None):
        from tensorboardX import SummaryWriter

        self.run_dir, self.envs, self.writes = run_dir, envs, hosts.primary()
        self.start = start
        self.path = run_dir / CSV_FILE
        self.rows = [r for r in read_rows(self.path) if int(r["iteration"]) <= start]
        if self.writes:
            write_rows(self.path, self.rows)
        self.env_steps = int(self.rows[-1]["env_steps"]) if self.rows else 0
        self.board = (SummaryWriter(str(run_dir / "tb"), purge_step=start + 1) if self.writes
                      else None)
        self.bar = tqdm(total=iterations, initial=start, unit="it",
                        disable=quiet or not self.writes,
                        dynamic_ncols=True, mininterval=1.0 if sys.stderr.isatty() else 30.0)
        self.started = time.perf_counter()
        self.iterations = iterations
        self.deadline = None if minutes is None else self.started + 60.0 * minutes
        self.run_seconds = 0.0
        self.run_steps = 0
        self.run_iterations = 0

    def message(self, text: str) -> None:
        self.bar.write(text)

    def record(self, iteration: int, stats, seconds: float) -> dict:
        steps = int(stats.env_steps)
        self.env_steps += steps
        self.run_seconds += seconds
        self.run_steps += steps
        self.run_iterations += 1
        row = {"iteration": iteration, "env_steps": self.env_steps,
               "mean_return": float(stats.mean_return), "max_return": float(stats.max_return),
               "mean_length": float(stats.mean_length),
               "mean_decisions": float(stats.mean_decisions),
               "steps_per_s": steps / seconds,
               "lived_share": steps / max(int(stats.computed_steps), 1), "seconds": seconds,
               "horizon": int(stats.horizon)}
        row.update({name: float(stats.reasons[int(Reason[name.upper()])]) for name in REASONS})
        self.rows.append(row)
        if self.writes:
            with self.path.open("a", newline="") as f:
                csv.DictWriter(f, COLUMNS).writerow(row)
            for name in COLUMNS[1:]:
                self.board.add_scalar(name, row[name], iteration)
        self.bar.set_postfix_str(f"return {row['mean_return']:.3f} length "
                                 f"{row['mean_length']:.0f} {rate(row['steps_per_s'])} "
                                 "steps/s", refresh=False)
        self.bar.total = self.expected_last(iteration)
        self.bar.update(1)
        return row

    def expected_last(self, iteration: int) -> int:
        """The iteration the run will end at: its target, or sooner where ``minutes`` runs
        out first at this run's pace (so that the bar's ETA is the budget's)."""
        if self.deadline is None:
            return self.iterations
        pace = self.run_seconds / max(self.run_iterations, 1)
        left = max(self.deadline - time.perf_counter(), 0.0)
        return min(self.iterations, iteration + 1 + int(left / max(pace, 1e-9)))

    def close(self, compile_s: float) -> None:
        self.bar.close()
        if not self.writes:
            return
        self.board.close()
        if not self.run_iterations and (self.run_dir / SUMMARY_FILE).is_file():
            return  # a resume at its target trained nothing: keep the run's summary
        if self.rows:
            plot(self.rows, self.run_dir / PLOT_FILE)
        device = str(jax.devices()[0].device_kind)
        earlier = cards_of(read_summary(self.run_dir)) if self.start else []
        summary = {"compile_s": compile_s, "iterations_this_run": self.run_iterations,
                   "iterations_total": len(self.rows),
                   "env_steps_total": self.env_steps,
                   "steps_per_s_this_run": self.run_steps / max(self.run_seconds, 1e-9),
                   "wall_s_this_run": time.perf_counter() - self.started,
                   "envs_per_iteration": self.envs, "device": device,
                   "devices": earlier if device in earlier else [*earlier, device],
                   "peak_device_bytes": peak_device_bytes(), "versions": library_versions()}
        checkpoints.write_json(self.run_dir / SUMMARY_FILE, summary)  # a resume reads it back


# the physics and the compiler: another release of these can change a run's numbers
LIBRARIES = ("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "flax")


def library_versions() -> dict[str, str]:
    """The installed version of each of ``LIBRARIES`` (for a result's record)."""
    def version(name: str) -> str:
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return "not installed"
    return {name: version(name) for name in LIBRARIES}


def peak_device_bytes() -> int | None:
    stats = jax.local_devices()[0].memory_stats()
    return None if not stats else stats.get("peak_bytes_in_use")


def read_summary(run_dir: Path) -> dict:
    """The run's ``summary.json`` (its latest call's card, speed and versions, and every call's
    card); {} before its first call ends."""
    path = Path(run_dir) / SUMMARY_FILE
    return json.loads(path.read_text()) if path.is_file() else {}


def cards_of(summary: dict) -> list[str]:
    """The cards that trained a run, in the order its calls first used them, as its
    ``summary.json`` names them (one written before ``devices`` was kept names its latest call's
    alone)."""
    return summary.get("devices") or ([summary["device"]] if "device" in summary else [])


def read_rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as f:  # a row cut short by a kill is dropped
        return [row for row in csv.DictReader(f) if None not in row.values()]


def write_rows(path: Path, rows: list[dict], columns=COLUMNS) -> None:
    """The whole CSV, atomically (a temporary file, then a rename)."""
    temporary = path.with_suffix(".tmp")
    with temporary.open("w", newline="") as f:
        writer = csv.DictWriter(f, columns)
        writer.writeheader()
        writer.writerows(rows)
    temporary.replace(path)


def plot(rows: list[dict], path: Path) -> None:
    """Mean and best population return and episode length against env steps."""
    steps = np.array([float(r["env_steps"]) for r in rows]) / 1e6
    fig = Figure(figsize=(7, 6), constrained_layout=True)
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(steps, [float(r["mean_return"]) for r in rows], label="population mean")
    top.plot(steps, [float(r["max_return"]) for r in rows], label="best perturbation")
    top.set_ylabel("episode return")
    top.legend()
    bottom.plot(steps, [float(r["mean_length"]) for r in rows], color="tab:green",
                label="mean episode length")
    horizons = [float(r.get("horizon") or "nan") for r in rows]
    if len(set(horizons)) > 1:  # a horizon curriculum ran
        bottom.plot(steps, horizons, "--", color="tab:gray", label="horizon (curriculum)")
        bottom.legend()
    bottom.set_ylabel("LL steps")
    bottom.set_xlabel("env steps (millions)")
    for axis in (top, bottom):
        axis.grid(alpha=0.3)
    fig.savefig(path, dpi=90)
