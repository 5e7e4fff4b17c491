"""Solved, and how fast: the default CLI's config on each task, evaluated on 256 fresh worlds
after every few iterations, until its threshold is met or ten minutes of training have passed.

Thresholds: cliff mean return at least 8.0 (of 12), maze traversal mean return at least 5.0,
goal finding success rate at least 60%. The wall-clock time counts compilation and training,
not the evaluations between chunks (reported apart).

    python experiments/solve.py [--tasks cliff maze goal] [--minutes 10] [--chunk 5] [--small]
    python experiments/solve.py --tasks goal --stop-after 8   # then: --tasks goal --resume

``--stop-after`` ends this invocation before a chunk that would pass that many wall-clock minutes
(for machines that hold a job for less than a whole run); ``--resume`` continues each task's run
and table where it stopped, from ``experiments/work/solve/<task>/`` (the second compilation then
counts as training time). ``meta.json`` keeps each task's latest result with the card, date and
command line that made it, so tasks run in separate calls (or on separate cards) add up.
"""

import dataclasses
import shutil
import time

from common import SMALL_POPULATION, THRESHOLDS, Experiment, parser

from pixels2legs.apps import train
from pixels2legs.learn import checkpoints, progress, runs
from pixels2legs.learn.evaluation import Evaluation, EVALUATION_SEED, summarize


TABLE = "solve.csv"  # the run directory's copy of the task's table, which --resume reads


def solve(exp: Experiment, task: str, chunk: int, minutes: float) -> dict:
    run, rows = start(exp, task)
    key, goal = THRESHOLDS[task]
    trained_s = rows[-1]["train_s"] if rows else 0.0
    began = time.perf_counter() - (rows[-1]["wall_s"] if rows else 0.0)
    episodes, next_chunk_s = (4 if exp.args.small else 256), 0.0
    while trained_s < 60.0 * minutes and not (rows and rows[-1][key] >= goal):
        if next_chunk_s / 60.0 > exp.call_minutes_left():
            break
        tick = time.perf_counter()
        run.config = dataclasses.replace(run.config, iterations=int(run.state.iteration) + chunk)
        run.state = runs.train(run, quiet=True)
        trained_s += time.perf_counter() - tick
        tock = time.perf_counter()
        evaluation = Evaluation(run.run_dir).on()
        result = summarize(task, evaluation.run(episodes, EVALUATION_SEED))
        rows.append({"iteration": int(run.state.iteration), "train_s": round(trained_s, 1),
                     "wall_s": round(time.perf_counter() - began, 1), **result})
        for path in (exp.results / f"{task}.csv", run.run_dir / TABLE):
            progress.write_rows(path, rows, list(rows[0]))
        # the next chunk: its iterations at the last one's pace (no compilation) and an evaluation
        last = progress.read_rows(run.run_dir / progress.CSV_FILE)[-1]
        next_chunk_s = chunk * float(last["seconds"]) + time.perf_counter() - tock
        print(f"{task} iteration {rows[-1]['iteration']}: {key} {result[key]:.3f} after "
              f"{trained_s:.0f} s of training", flush=True)
        if exp.args.small:
            break
    return verdict(rows, key, goal, finished=trained_s >= 60.0 * minutes or exp.args.small)


def start(exp: Experiment, task: str) -> tuple[runs.Run, list[dict]]:
    """The task's run and its table so far: continued with ``--resume``, else started afresh."""
    run_dir = exp.work / task
    if exp.args.resume and (run_dir / TABLE).exists() and checkpoints.manager(run_dir).all_steps():
        run = train.prepare(train.parse_args(["--resume", str(run_dir)]))
        return run, read_rows(run_dir / TABLE)
    shutil.rmtree(run_dir, ignore_errors=True)
    options = ["--task", task, "--run-dir", str(run_dir), "--iterations", "0"]
    run = train.prepare(train.parse_args(options + (SMALL_POPULATION if exp.args.small else [])))
    exp.record("train", options[:2])
    return run, []


def verdict(rows: list[dict], key: str, goal: float, finished: bool) -> dict:
    solved = bool(rows) and rows[-1][key] >= goal
    return {"threshold": f"{key} >= {goal}", "solved": solved,
            "unfinished": not (solved or finished),
            "seconds_to_threshold": rows[-1]["train_s"] if solved else None,
            "iterations": rows[-1]["iteration"] if rows else 0,
            "last": rows[-1] if rows else None,
            "best": max((r[key] for r in rows), default=None)}


def read_rows(path) -> list[dict]:
    return [{k: number(v) for k, v in row.items()} for row in progress.read_rows(path)]


def number(text: str):
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--tasks", nargs="+", default=list(THRESHOLDS))
    p.add_argument("--chunk", type=int, default=5, help="iterations between evaluations")
    p.add_argument("--resume", action="store_true", help="continue each task where it stopped")
    args = p.parse_args()
    exp = Experiment("solve", args)
    results = {}
    for task in args.tasks:
        with exp.entry(task):
            results[task] = solve(exp, task, args.chunk, args.minutes)
    exp.finish_entries(results)


if __name__ == "__main__":
    main()
