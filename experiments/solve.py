"""Solved, and how fast: the default CLI's config on each task, evaluated on 256 fresh worlds
after every few iterations, until its threshold is met or ten minutes of training have passed.

Thresholds: cliff mean return at least 8.0 (of 12), maze traversal mean return at least 5.0,
goal finding success rate at least 60%. The wall-clock time counts compilation and training,
not the evaluations between chunks (reported apart).

    python experiments/solve.py [--tasks cliff maze goal] [--minutes 10] [--chunk 5] [--small]
"""

import csv
import dataclasses
import shutil
import time

from common import SMALL_POPULATION, Experiment, parser

from pixels2legs import evaluate, train

THRESHOLDS = {"cliff": ("mean_return", 8.0), "maze": ("mean_return", 5.0),
              "goal": ("success_rate", 0.6)}


def solve(exp: Experiment, task: str, chunk: int, minutes: float) -> dict:
    run_dir = exp.work / task
    shutil.rmtree(run_dir, ignore_errors=True)
    options = ["--task", task, "--run-dir", str(run_dir), "--iterations", "0"]
    run = train.prepare(train.parse_args(options + (SMALL_POPULATION if exp.args.small else [])))
    exp.commands.append("python -m pixels2legs.train " + " ".join(options[:2]))
    key, goal = THRESHOLDS[task]
    began, trained_s, rows = time.perf_counter(), 0.0, []
    episodes = 4 if exp.args.small else 256
    while trained_s < 60.0 * minutes:
        run.config = dataclasses.replace(run.config, iterations=int(run.state.iteration) + chunk)
        tick = time.perf_counter()
        run.state = train.train(run, quiet=True)
        trained_s += time.perf_counter() - tick
        evaluation = evaluate.Evaluation(run_dir)
        result = evaluate.summarize(task, evaluation.run(episodes, evaluate.EVALUATION_SEED))
        rows.append({"iteration": int(run.state.iteration), "train_s": round(trained_s, 1),
                     "wall_s": round(time.perf_counter() - began, 1), **result})
        print(f"{task} iteration {rows[-1]['iteration']}: {key} {result[key]:.3f} after "
              f"{trained_s:.0f} s of training")
        if result[key] >= goal or exp.args.small:
            break
    write_rows(exp.results / f"{task}.csv", rows)
    solved = rows[-1][key] >= goal
    return {"threshold": f"{key} >= {goal}", "solved": solved,
            "seconds_to_threshold": rows[-1]["train_s"] if solved else None,
            "iterations": rows[-1]["iteration"], "last": rows[-1],
            "best": max(r[key] for r in rows)}


def write_rows(path, rows) -> None:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--tasks", nargs="+", default=list(THRESHOLDS))
    p.add_argument("--chunk", type=int, default=5, help="iterations between evaluations")
    args = p.parse_args()
    exp = Experiment("solve", args)
    exp.finish({task: solve(exp, task, args.chunk, args.minutes) for task in args.tasks})


if __name__ == "__main__":
    main()
