"""LL transfer: the LL of a goal-finding run, frozen, under a fresh HL on maze traversal and on
the cliff, against learning both levels from scratch; and the negative case, a cliff LL moved to
the maze. Beyond the paper (its stated future work): the transferred LL fine-tuned with the new
HL (``--finetune-ll``) against keeping it frozen. Three seeds of the new HL each.

The source LLs are the package's shipped goal and cliff policies (with ``--small``, the runs of
``experiments/solve.py --small``; run it first). With
``--cpu`` the sources are the goal and cliff LLs of the CPU study (``experiments/hrl_vs_flat.py
--cpu``), each frozen and fine-tuned: the goal LL on the maze and the cliff, the cliff LL on the
maze.

    python experiments/ll_transfer.py [--minutes 15] [--small | --cpu]

On the GPU (and with ``--small``) each task's settings are variants of one sweep program
(``sweep --variant``): a loaded LL, frozen or fine-tuned, changes the starting state, not the
program. ``--cpu`` keeps the CPU study's one sweep per setting.
"""

from common import Experiment, parser


def transfers(source: str, ll_run: str) -> dict[str, list[str]]:
    """The settings that move ``ll_run``'s LL: frozen and fine-tuned with the new HL."""
    return {f"{source} LL, frozen": ["--ll-from", ll_run],
            f"{source} LL, fine-tuned": ["--ll-from", ll_run, "--finetune-ll"]}


def paper_cases(exp: Experiment) -> dict[str, dict[str, list[str]]]:
    goal_ll, cliff_ll = (str(exp.trained_run(task)) for task in ("goal", "cliff"))
    return {"maze": {"from scratch": [], **transfers("goal", goal_ll),
                     "cliff LL, frozen (negative case)": ["--ll-from", cliff_ll]},
            "cliff": {"from scratch": [], **transfers("goal", goal_ll)}}


def cpu_cases(exp: Experiment) -> dict[str, dict[str, list[str]]]:
    goal_ll, cliff_ll = (str(exp.trained_run(task)) for task in ("goal", "cliff"))
    return {"maze": {"from scratch": [], **transfers("cliff", cliff_ll),
                     **transfers("goal", goal_ll)},
            "cliff": {"from scratch": [], **transfers("goal", goal_ll)}}


def main() -> None:
    exp = Experiment("ll_transfer", parser(__doc__, cpu_study=True).parse_args())
    title = "{}: a transferred LL against learning from scratch"
    if exp.profile == "cpu":
        exp.finish({task: exp.compare(task, {label: ["--task", task, *options]
                                             for label, options in settings.items()},
                                      title.format(task))
                    for task, settings in cpu_cases(exp).items()})
        return
    exp.finish({task: exp.compare_members(task, ["--task", task], settings, title.format(task))
                for task, settings in paper_cases(exp).items()})


if __name__ == "__main__":
    main()
