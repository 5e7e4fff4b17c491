"""The big HL (32x32 depth image, more than 1e5 parameters) against the standard one on maze
traversal and goal finding, three seeds each. With ``--cpu``: maze traversal only (the CPU
study's 2 s episodes are too short to reach a goal).

    python experiments/big_cnn.py [--minutes 10] [--small | --cpu]
"""

from common import Experiment, parser

from pixels2legs import policy, tasks

KINDS = ("hrl", "hrl-big")


def main() -> None:
    exp = Experiment("big_cnn", parser(__doc__, cpu_study=True).parse_args())
    task_names = ("maze",) if exp.profile == "cpu" else ("maze", "goal")
    results = {task: exp.compare(task, {kind: ["--task", task, "--policy", kind]
                                        for kind in KINDS}, f"{task}: standard and big HL")
               for task in task_names}
    results["parameters"] = {kind: policy.parameter_counts(policy.PolicyConfig(kind=kind),
                                                           tasks.make("maze").task_obs_dim)
                             for kind in KINDS}
    exp.finish(results)


if __name__ == "__main__":
    main()
