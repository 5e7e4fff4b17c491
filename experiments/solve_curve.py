"""The learning curve of one solving run: the population's mean return against training minutes
(goal finding: its share of episodes that reach the goal), the evaluations of its checkpoints on
fresh worlds as dots, and the task's threshold.

    python experiments/solve_curve.py RUN_DIR EVALUATION.json ... --out curve.png
        [--also OTHER_SEED_RUN_DIR ...]
    python experiments/solve_curve.py RUN_DIR --chain --out curve.png

Each EVALUATION.json is what ``python -m pixels2legs.evaluate`` writes (or a shipped policy's
``.json``, whose record holds one); its ``iteration`` places it on the curve. Evaluations of one
checkpoint on several sets of worlds (``evaluate --seed``) pool into one point, their mean over
all episodes, with a bar from the lowest to the highest.

``--chain`` draws a run begun ``--init-from`` another run's checkpoint with every stage before
it, first to last, on one axis of training minutes: each stage up to the iteration the next
began from, with the ``evaluation-*.json`` in its run directory. A stage's ``init_from`` is read
from the working directory or, failing that, from the repository's root.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from common import REPO, THRESHOLDS, init_source, plt

from pixels2legs.learn import checkpoints, figures, progress


# the training column (progress.csv) drawn against each threshold's key, and its name
TRAINING_CURVES = {"mean_return": ("mean_return", "mean return"),
                   "success_rate": ("goal", "share of episodes at the goal")}


def minutes_by_iteration(run_dir: Path) -> dict[int, float]:
    """Training minutes (the iterations' own seconds, summed) at the end of each iteration; 0
    at iteration 0, the policy the run started from."""
    return minutes_of(progress.read_rows(run_dir / progress.CSV_FILE))


def minutes_of(rows: list[dict]) -> dict[int, float]:
    """``minutes_by_iteration`` of ``progress.csv``'s rows (those of iterations 1 to N)."""
    minutes, total = {0: 0.0}, 0.0
    for row in rows:
        total += float(row["seconds"]) / 60.0
        minutes[int(row["iteration"])] = total
    return minutes


def evaluation_point(path: Path, key: str) -> tuple[int, float, int]:
    """(iteration, the threshold's key, episodes) of an evaluation or a shipped policy's file."""
    data = json.loads(path.read_text())
    result = data["record"]["evaluation"] if "record" in data else data
    return int(data["iteration"]), float(result[key]), int(result["episodes"])


def seed_prefix(path: Path) -> str:
    """'seed N: ' where the evaluation names its seed (a sweep member's scoring), else ''."""
    seed = json.loads(path.read_text()).get("seed")
    return "" if seed is None else f"seed {int(seed)}: "


def pooled_points(evaluations: list[Path], key: str) -> list[dict]:
    """One point per checkpoint (and sweep member): ``key``'s mean over all its evaluations'
    episodes, their lowest and highest value, how many episodes and evaluations."""
    groups: dict[tuple[str, int], list[tuple[float, int]]] = {}
    for path in evaluations:
        iteration, value, episodes = evaluation_point(path, key)
        groups.setdefault((seed_prefix(path), iteration), []).append((value, episodes))
    points = []
    for (prefix, iteration), scores in groups.items():
        episodes = sum(e for _, e in scores)
        values = [v for v, _ in scores]
        points.append({"prefix": prefix, "iteration": iteration, "episodes": episodes,
                       "value": sum(v * e for v, e in scores) / episodes,
                       "low": min(values), "high": max(values), "evaluations": len(scores)})
    return points


def point_label(point: dict) -> str:
    """'0.62 (iteration 219)', or with several evaluations '0.62 of 768 (0.62 to 0.62), ...'."""
    value = f"{point['prefix']}{point['value']:.2f}"
    if point["evaluations"] > 1:
        value += f" of {point['episodes']} ({point['low']:.2f} to {point['high']:.2f})"
    return f"{value} (iteration {point['iteration']})"


def chain_stages(run_dir: Path, last: int | None = None) -> list[tuple[Path, int]]:
    """(run directory, last iteration used) of each stage of ``run_dir``, first to last: the
    runs it began ``--init-from``, each up to the checkpoint the next began from."""
    if last is None:
        last = int(progress.read_rows(run_dir / progress.CSV_FILE)[-1]["iteration"])
    began = init_source(run_dir)
    if began is None:
        return [(run_dir, last)]
    source, source_dir, iteration = began
    if not source_dir.is_dir():
        source_dir = REPO / source_dir
    if iteration is None:
        raise SystemExit(f"solve_curve: {run_dir} began --init-from {source}, a run without "
                         "an iteration; --chain needs RUN/checkpoints/N there")
    return chain_stages(source_dir, iteration) + [(run_dir, last)]


def run_name(run_dir: Path) -> str:
    """A run's name for a legend: a kept copy's folder (``NAME/run``) names it, else its own."""
    return run_dir.parent.name if run_dir.name == "run" else run_dir.name


def draw(run_dir: Path, evaluations: list[Path], task: str, out: Path,
         also: tuple[Path, ...] = ()) -> None:
    key, goal = THRESHOLDS[task]
    column, name = TRAINING_CURVES[key]
    minutes = minutes_by_iteration(run_dir)
    seconds, returns = figures.curve(run_dir, x="seconds", y=column)
    _, axis = plt.subplots(figsize=(8, 5), constrained_layout=True)
    axis.plot(seconds / 60.0, returns, label=f"population's {name} (training)")
    for other in also:
        seconds, returns = figures.curve(other, x="seconds", y=column)
        axis.plot(seconds / 60.0, returns, lw=0.8, alpha=0.6,
                  label=f"another run: {run_name(other)}")
    draw_points(axis, pooled_points(evaluations, key), minutes, set())
    finish(axis, task, key, goal, out)


def draw_points(axis, points: list[dict], minutes: dict[int, float], labelled: set,
                offset: float = 0.0) -> None:
    """The pooled evaluations as red stars (256 worlds or more, labelled) or dots, at their
    iterations' training minutes plus ``offset``."""
    for point in points:
        x, large = offset + minutes[point["iteration"]], point["episodes"] >= 256
        label = ("a checkpoint on 256 or more fresh worlds (bar: lowest to highest seed)"
                 if large else f"a checkpoint on {point['episodes']} fresh worlds")
        axis.errorbar(x, point["value"], [[point["value"] - point["low"]],
                                          [point["high"] - point["value"]]],
                      fmt="*" if large else "o", ms=14 if large else 6, color="tab:red",
                      capsize=3, label=None if label in labelled else label)
        labelled.add(label)
        if large:
            axis.annotate(point_label(point), (x, point["value"]), textcoords="offset points",
                          xytext=(8, 4), fontsize=8)


def draw_chain(run_dir: Path, task: str, out: Path) -> None:
    """Every stage of ``run_dir`` (``chain_stages``) end to end, a dotted line where each
    begins."""
    key, goal = THRESHOLDS[task]
    column, name = TRAINING_CURVES[key]
    _, axis = plt.subplots(figsize=(10, 5), constrained_layout=True)
    offset, labelled = 0.0, set()
    for k, (stage, last) in enumerate(chain_stages(run_dir)):
        rows = [r for r in progress.read_rows(stage / progress.CSV_FILE)
                if int(r["iteration"]) <= last]
        minutes = minutes_of(rows)
        axis.plot([offset + minutes[int(r["iteration"])] for r in rows],
                  [float(r[column]) for r in rows], color="tab:blue",
                  label=None if k else f"population's {name} (training)")
        axis.axvline(offset, color="tab:gray", ls=":", lw=0.8)
        axis.annotate(run_name(stage), (offset, 1.0), xycoords=("data", "axes fraction"),
                      xytext=(3, -12), textcoords="offset points", fontsize=8, rotation=90,
                      va="top")
        evaluations = [e for e in sorted(stage.glob("evaluation-*.json"))
                       if evaluation_point(e, key)[0] <= last]
        draw_points(axis, pooled_points(evaluations, key), minutes, labelled, offset)
        offset += minutes[last]
    finish(axis, task, key, goal, out)


def finish(axis, task: str, key: str, goal: float, out: Path) -> None:
    """The threshold, axes, legend, and the file."""
    axis.axhline(goal, color="tab:gray", ls="--", label=f"threshold: {key} {goal}")
    axis.set(xlabel="training minutes", ylabel=key, title=f"{task}: learning curve")
    axis.grid(alpha=0.3)
    axis.margins(x=0.25)  # room on the right for the last checkpoints' labels
    axis.set_xlim(-0.03 * axis.get_xlim()[1], None)
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, fontsize=8)
    axis.figure.savefig(out, dpi=90)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path, help="a run directory (its progress.csv and config.json)")
    p.add_argument("evaluations", type=Path, nargs="*")
    p.add_argument("--task", default=None, help="default: the run's config.json")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--also", type=Path, nargs="*", default=(),
                   help="run directories of other seeds, drawn as thin lines")
    p.add_argument("--chain", action="store_true",
                   help="the run with every stage it began --init-from, each stage's own "
                        "evaluations (instead of EVALUATION.json)")
    args = p.parse_args(argv)
    task = args.task or checkpoints.load_config_dict(args.run)["task"]
    if args.chain:
        draw_chain(args.run, task, args.out)
    else:
        draw(args.run, args.evaluations, task, args.out, tuple(args.also))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
