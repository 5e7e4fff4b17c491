"""The big HL (32x32 depth image, more than 1e5 parameters) against the standard one on maze
traversal and goal finding, three seeds each.

    python experiments/big_cnn.py [--minutes 10] [--small]
"""

from common import Experiment, parser

from pixels2legs import policy, tasks

KINDS = ("hrl", "hrl-big")


def main() -> None:
    exp = Experiment("big_cnn", parser(__doc__).parse_args())
    results = {task: exp.compare(task, {kind: ["--task", task, "--policy", kind]
                                        for kind in KINDS}, f"{task}: standard and big HL")
               for task in ("maze", "goal")}
    results["parameters"] = {kind: policy.parameter_counts(policy.PolicyConfig(kind=kind),
                                                           tasks.make("maze").task_obs_dim)
                             for kind in KINDS}
    exp.finish(results)


if __name__ == "__main__":
    main()
