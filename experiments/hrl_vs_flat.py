"""HRL against the flat CNN on the cliff, the maze and goal finding: evaluation return and
training return against training episodes, at equal populations and iterations, three seeds.

    python experiments/hrl_vs_flat.py [--tasks cliff maze goal] [--minutes 15] [--small | --cpu]
"""

from common import HIERARCHICAL, Experiment, parser


def main() -> None:
    p = parser(__doc__, cpu_study=True)
    p.add_argument("--tasks", nargs="+", default=["cliff", "maze", "goal"])
    args = p.parse_args()
    exp = Experiment("hrl_vs_flat", args)
    settings = {task: {HIERARCHICAL: ["--task", task],
                       "flat CNN (cnn)": ["--task", task, "--policy", "cnn"]}
                for task in args.tasks}
    exp.finish_entries({task: exp.compare(task, settings[task],
                                          f"{task}: hierarchical against flat, 3 seeds each")
                        for task in args.tasks})


if __name__ == "__main__":
    main()
