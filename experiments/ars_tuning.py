"""The ARS step for a ten-minute budget: step size, noise and directions on one task.

One sweep (one program) of every step size and noise, at the experiments' population or at
``--directions`` (top: half of them); the members of a seed start from the same policy and see
the same worlds. Each member, and each seed's starting policy, is then scored on 256 fresh
worlds. Writes ``<label>.md`` (one row per setting, and the untrained row), ``<label>.csv`` and
``<label>.png`` (every member's learning curve) and ``<label>-sweep.png`` (the sweep's figure);
the label is the task, with the number of directions where given.

    python experiments/ars_tuning.py [--task goal] [--step-size 0.02 0.06] \\
        [--noise 0.02 0.05 0.12] [--seeds 0] [--directions 64] [--minutes 10] [--small]
"""

import shutil

from common import Experiment, parser

from pixels2legs.learn import members, progress


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--task", default="goal")
    p.add_argument("--step-size", nargs="+", default=["0.02", "0.06"])
    p.add_argument("--noise", nargs="+", default=["0.02", "0.05", "0.12"])
    p.add_argument("--seeds", nargs="+", default=["0"])
    p.add_argument("--directions", type=int, default=None)
    args = p.parse_args()
    exp = Experiment("ars_tuning", args)
    options = ["--task", args.task, "--step-size", *args.step_size, "--noise", *args.noise]
    label = args.task
    if args.directions is not None and not args.small:
        options += ["--directions", str(args.directions), "--top", str(args.directions // 2)]
        label = f"{args.task}-{args.directions}"
    runs = exp.seeds(label, options, seeds=args.seeds)
    sweep_dir = runs[0].parent.parent
    shutil.copy(sweep_dir / "results.md", exp.results / f"{label}.md")
    shutil.copy(sweep_dir / "sweep.png", exp.results / f"{label}-sweep.png")
    exp.curves(label, {run.name: [run] for run in runs},
               f"{label}: ARS step size and noise")
    exp.finish_entries({label: {
        "members": progress.read_rows(sweep_dir / members.RESULTS_FILE),
        "untrained": progress.read_rows(sweep_dir / members.UNTRAINED_FILE)}})


if __name__ == "__main__":
    main()
