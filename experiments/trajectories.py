"""Trajectories of each task's trained policy with a dot at every HL decision, and on the cliff a
test of the paper's observation that the HL decides more often in sharp turns: the correlation
between the path's curvature over each decision's span and the duration the HL chose for it.

The policies are the package's shipped ones where there are (all three tasks now), else the
runs of ``experiments/solve.py``. With ``--cpu`` they are the best hierarchical seeds of
``experiments/hrl_vs_flat.py --cpu`` on each task.

    python experiments/trajectories.py [--tasks cliff maze goal] [--episodes 256] \
        [--max-steps N] [--small | --cpu]

``--max-steps`` runs longer (or shorter) episodes than the policy was trained on.
"""

import numpy as np
from common import Experiment, from_repo, parser

from pixels2legs.plots import worlds
from pixels2legs.learn.evaluation import Evaluation, EVALUATION_SEED, summarize


def decision_spans(path: np.ndarray, grid: int):
    """(curvature in rad/m, chosen duration in LL steps) of every decision followed by another:
    ``path`` is one episode's (blocks, 3) trace of x, y and the decision flag."""
    path = path[~np.isnan(path[:, 0])]
    decided = np.flatnonzero(path[:, 2] > 0)
    spans = []
    for start, end in zip(decided[:-1], decided[1:]):
        xy = path[start:end + 1, :2]
        steps = np.diff(xy, axis=0)
        length = np.sum(np.linalg.norm(steps, axis=1))
        if len(steps) < 2 or length < 1e-3:
            continue
        heading = np.unwrap(np.arctan2(steps[:, 1], steps[:, 0]))
        spans.append((np.sum(np.abs(np.diff(heading))) / length, (end - start) * grid))
    return spans


def rank(x: np.ndarray) -> np.ndarray:
    return np.argsort(np.argsort(x)).astype(float)


def main() -> None:
    p = parser(__doc__, cpu_study=True)
    p.add_argument("--tasks", nargs="+", choices=["cliff", "maze", "goal"],
                   default=["cliff", "maze", "goal"])
    p.add_argument("--episodes", type=int, default=256)
    p.add_argument("--max-steps", type=int, default=None,
                   help="LL steps per episode (default: each run's own)")
    args = p.parse_args()
    if args.max_steps is not None and args.max_steps < 1:
        p.error("--max-steps must be at least 1")
    exp = Experiment("trajectories", args)
    episodes = 4 if args.small else args.episodes
    results = {}
    for task in args.tasks:
        policy = exp.trained_run(task)
        evaluation = Evaluation(policy).on(max_steps=args.max_steps)
        run = evaluation.run(episodes, EVALUATION_SEED)
        worlds.draw_paths(evaluation, run, exp.results / f"{task}.png")
        results[task] = {"policy": from_repo(policy),
                         "max_steps": evaluation.config.max_steps,
                         **summarize(task, run)}
        if task == "cliff" and evaluation.config.schedule.variable:
            results[task]["turns"] = turn_statistics(run, evaluation.config.schedule.grid)
    exp.finish_entries(results)


def turn_statistics(run, grid: int) -> dict:
    spans = [s for path in np.asarray(run.path)[0] for s in decision_spans(path, grid)]
    if len(spans) < 3:
        return {"decisions": len(spans)}
    curvature, duration = np.array(spans).T
    if np.ptp(curvature) == 0 or np.ptp(duration) == 0:  # no correlation defined
        return {"decisions": len(spans)}
    sharp = curvature > np.median(curvature)
    return {"decisions": len(spans),
            "pearson": float(np.corrcoef(curvature, duration)[0, 1]),
            "spearman": float(np.corrcoef(rank(curvature), rank(duration))[0, 1]),
            "mean_duration_sharp_half": float(duration[sharp].mean()),
            "mean_duration_gentle_half": float(duration[~sharp].mean()),
            # how much the chosen duration varies at all (the HL may choose 50 to 300 steps)
            "duration_percentiles_5_50_95": [float(q) for q in
                                             np.percentile(duration, [5, 50, 95])]}


if __name__ == "__main__":
    main()
