"""How many directions for a ten-minute budget: runs of each population at equal training time.

On the GPU an iteration's 6000 steps run one after the other, so a few thousand envs cost little
more time per iteration than a few hundred (``docs/results.md``): at equal time a larger
population gets nearly as many iterations, each with a less noisy step. This trains one run per
number of directions (top: half of them; step size and noise as given) for ``--minutes`` each,
one after the other, so that each runs alone at the speed of ``train``. Each run is a sweep of
its seeds (one by default, which keeps the single run's speed), scored on 256 fresh worlds beside
its untrained starting policy.

    python experiments/population.py [--task cliff] [--directions 64 256 1024] [--seeds 0] \\
        [--step-size 0.02] [--noise 0.02] [--minutes 3] [--small]

Writes ``<task>.md`` and ``<task>.csv`` (per population: envs, iterations reached, seconds per
iteration, evaluation return and success, the untrained return) and ``<task>.png`` (the
population's training return against training time) into ``experiments/results/population/``.
"""

from common import Experiment, evaluations, mean_of, parser

from pixels2legs.learn import checkpoints, members, progress


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--task", default="cliff")
    p.add_argument("--directions", type=int, nargs="+", default=[64, 256, 1024])
    p.add_argument("--seeds", nargs="+", default=["0"])
    p.add_argument("--step-size", default="0.02")
    p.add_argument("--noise", default="0.02")
    args = p.parse_args()
    exp = Experiment("population", args)
    directions = [2, 4] if args.small else args.directions
    groups = {}
    for count in directions:
        options = ["--task", args.task, "--directions", str(count), "--top",
                   str(max(count // 2, 1)), "--step-size", args.step_size, "--noise", args.noise]
        groups[f"{count} directions"] = exp.seeds(f"{args.task}-{count}", options, args.seeds)
    exp.curves(args.task, groups, f"{args.task}: population at equal training time",
               x="seconds")
    rows = [population_row(count, run_dirs) for count, run_dirs in zip(directions,
                                                                       groups.values())]
    exp.table(args.task, rows)
    exp.finish({args.task: rows})


def population_row(directions: int, run_dirs) -> dict:
    """One population's speed and scores (means over its seeds)."""
    logs = [progress.read_rows(d / progress.CSV_FILE) for d in run_dirs]
    seconds = [float(r["seconds"]) for log in logs for r in log]
    scored = evaluations(run_dirs)
    untrained = progress.read_rows(run_dirs[0].parent.parent / members.UNTRAINED_FILE)
    episodes = checkpoints.load_config_dict(run_dirs[0])["ars"]["episodes"]
    return {"directions": directions, "envs": 2 * directions * episodes,
            "iterations": len(logs[0]),
            "seconds_per_iteration": round(sum(seconds) / len(seconds), 2),
            "eval_return": round(mean_of(scored, "mean_return"), 3),
            "success_rate": round(mean_of(scored, "success_rate"), 3),
            "untrained_return": round(mean_of(untrained, "mean_return"), 3)}


if __name__ == "__main__":
    main()
