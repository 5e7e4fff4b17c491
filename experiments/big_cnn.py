"""The big HL (32x32 depth image, more than 1e5 parameters) against the standard one on maze
traversal and goal finding (the paper's tasks; ``--tasks cliff`` trains instead on the task
whose HRL learns in the figures' 15 minutes), three seeds each.

    python experiments/big_cnn.py [--tasks maze goal] [--minutes 15] [--small | --cpu]
"""

from common import Experiment, parser

from pixels2legs.envs import tasks
from pixels2legs.learn import policy

KINDS = ("hrl", "hrl-big")


def main() -> None:
    p = parser(__doc__, cpu_study=True)
    p.add_argument("--tasks", nargs="+", default=["maze", "goal"],
                   choices=["maze", "goal", "cliff"])
    args = p.parse_args()
    exp = Experiment("big_cnn", args)
    results = {task: exp.compare(task, {kind: ["--task", task, "--policy", kind]
                                        for kind in KINDS}, f"{task}: standard and big HL")
               for task in args.tasks}
    exp.finish_entries(results, parameters=parameter_counts(args.tasks))


def parameter_counts(task_names: list[str]) -> dict:
    """Each kind's parameters on each task: the HL's input holds the task's own observation
    (the maze's and goal's 4 numbers; the cliff has none)."""
    return {task: {kind: policy.parameter_counts(policy.PolicyConfig(kind=kind),
                                                 tasks.make(task).task_obs_dim)
                   for kind in KINDS}
            for task in task_names}


if __name__ == "__main__":
    main()
