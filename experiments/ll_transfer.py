"""LL transfer: the LL of a goal-finding run, frozen, under a fresh HL on maze traversal and on
the cliff, against learning both levels from scratch; and the negative case, a cliff LL moved to
the maze. Beyond the paper (its stated future work): the transferred LL fine-tuned with the new
HL (``--finetune-ll``) against keeping it frozen. Three seeds of the new HL each.

The source LLs are the runs of ``experiments/solve.py`` (goal and cliff); run it first.

    python experiments/ll_transfer.py [--minutes 10] [--small]
"""

from common import Experiment, parser


def main() -> None:
    exp = Experiment("ll_transfer", parser(__doc__).parse_args())
    goal_ll, cliff_ll = (str(exp.trained_run(task)) for task in ("goal", "cliff"))
    transfers = {"goal LL, frozen": ["--ll-from", goal_ll],
                 "goal LL, fine-tuned": ["--ll-from", goal_ll, "--finetune-ll"]}
    cases = {"maze": {"from scratch": [], **transfers,
                      "cliff LL, frozen (negative case)": ["--ll-from", cliff_ll]},
             "cliff": {"from scratch": [], **transfers}}
    exp.finish({task: exp.compare(task, {label: ["--task", task, *options]
                                         for label, options in settings.items()},
                                  f"{task}: a transferred LL against learning from scratch")
                for task, settings in cases.items()})


if __name__ == "__main__":
    main()
