"""The learning curve of one solving run: the population's mean return against training minutes
(goal finding: its share of episodes that reach the goal), the evaluations of its checkpoints on
fresh worlds as dots, and the task's threshold.

    python experiments/solve_curve.py RUN_DIR EVALUATION.json ... --out curve.png
        [--also OTHER_SEED_RUN_DIR ...]

Each EVALUATION.json is what ``python -m pixels2legs.evaluate`` writes (or a shipped policy's
``.json``, whose record holds one); its ``iteration`` places it on the curve.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from common import THRESHOLDS, plt

from pixels2legs.learn import checkpoints, figures


# the training column (progress.csv) drawn against each threshold's key, and its name
TRAINING_CURVES = {"mean_return": ("mean_return", "mean return"),
                   "success_rate": ("goal", "share of episodes at the goal")}


def minutes_by_iteration(run_dir: Path) -> dict[int, float]:
    """Training minutes (the iterations' own seconds, summed) at the end of each iteration; 0
    at iteration 0, the policy the run started from."""
    seconds, iterations = figures.curve(run_dir, x="seconds", y="iteration")
    return {0: 0.0, **{int(i): float(s) / 60.0 for i, s in zip(iterations, seconds)}}


def evaluation_point(path: Path, key: str) -> tuple[int, float, int]:
    """(iteration, the threshold's key, episodes) of an evaluation or a shipped policy's file."""
    data = json.loads(path.read_text())
    result = data["record"]["evaluation"] if "record" in data else data
    return int(data["iteration"]), float(result[key]), int(result["episodes"])


def seed_prefix(path: Path) -> str:
    """'seed N: ' where the evaluation names its seed (a sweep member's scoring), else ''."""
    seed = json.loads(path.read_text()).get("seed")
    return "" if seed is None else f"seed {int(seed)}: "


def run_name(run_dir: Path) -> str:
    """A run's name for a legend: a kept copy's folder (``NAME/run``) names it, else its own."""
    return run_dir.parent.name if run_dir.name == "run" else run_dir.name


def draw(run_dir: Path, evaluations: list[Path], task: str, out: Path,
         also: tuple[Path, ...] = ()) -> None:
    key, goal = THRESHOLDS[task]
    column, name = TRAINING_CURVES[key]
    minutes = minutes_by_iteration(run_dir)
    seconds, returns = figures.curve(run_dir, x="seconds", y=column)
    fig, axis = plt.subplots(figsize=(8, 5), constrained_layout=True)
    axis.plot(seconds / 60.0, returns, label=f"population's {name} (training)")
    for other in also:
        seconds, returns = figures.curve(other, x="seconds", y=column)
        axis.plot(seconds / 60.0, returns, lw=0.8, alpha=0.6,
                  label=f"another run: {run_name(other)}")
    labelled = set()
    for path in evaluations:
        iteration, value, episodes = evaluation_point(path, key)
        marker, size = ("*", 14) if episodes >= 256 else ("o", 6)
        label = f"a checkpoint on {episodes} fresh worlds"
        axis.plot(minutes[iteration], value, marker, ms=size, color="tab:red",
                  label=None if label in labelled else label)
        labelled.add(label)
        if episodes >= 256:
            axis.annotate(f"{seed_prefix(path)}{value:.2f} (iteration {iteration})",
                          (minutes[iteration], value), textcoords="offset points", xytext=(8, 4),
                          fontsize=8)
    axis.axhline(goal, color="tab:gray", ls="--", label=f"threshold: {key} {goal}")
    axis.set(xlabel="training minutes", ylabel=key, title=f"{task}: learning curve")
    axis.grid(alpha=0.3)
    axis.margins(x=0.25)  # room on the right for the last checkpoints' labels
    axis.set_xlim(-0.03 * axis.get_xlim()[1], None)
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, fontsize=8)
    fig.savefig(out, dpi=90)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path, help="a run directory (its progress.csv and config.json)")
    p.add_argument("evaluations", type=Path, nargs="*")
    p.add_argument("--task", default=None, help="default: the run's config.json")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--also", type=Path, nargs="*", default=(),
                   help="run directories of other seeds, drawn as thin lines")
    args = p.parse_args(argv)
    task = args.task or checkpoints.load_config_dict(args.run)["task"]
    draw(args.run, args.evaluations, task, args.out, tuple(args.also))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
