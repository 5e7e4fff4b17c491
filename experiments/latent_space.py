"""Latent space analysis: a uniform 7x7 grid over the 2-D latent space fed to the trained goal
LL for 1 s each from standing (``python -m pixels2legs.latent``): XY trajectories colour-coded by
command and the grid of arrows, in ``<task>.png`` and ``<task>.json``. The LL is the task's
shipped policy where there is one, else its run of ``experiments/solve.py`` (``--task`` picks
the task, default goal), or with ``--cpu`` the best seed of
``experiments/hrl_vs_flat.py --cpu``, or ``--checkpoint`` (a run or one of its checkpoints:
an unsolved policy, say, named in the figure's file as ``<task>-<name>``); ``meta.json`` keeps
each task's summary, with how many commands turn over 0.3 rad either way.

    python experiments/latent_space.py [--task goal] [--small | --cpu | --checkpoint PATH --name N]
"""

import json
from pathlib import Path

from common import Experiment, from_repo, parser

from pixels2legs.apps import latent


def main(argv=None) -> None:
    p = parser(__doc__, cpu_study=True)
    p.add_argument("--task", choices=["cliff", "maze", "goal"], default="goal")
    p.add_argument("--checkpoint", help="a run or checkpoint instead of the trained policy")
    p.add_argument("--name", help="with --checkpoint: the figure is <task>-<name>.png")
    args = p.parse_args(argv)
    if bool(args.checkpoint) != bool(args.name):
        p.error("--checkpoint and --name go together: the figure is named <task>-<name>.png")
    exp = Experiment("latent_space", args)
    checkpoint = Path(args.checkpoint).resolve() if args.checkpoint else exp.trained_run(args.task)
    label = f"{args.task}-{args.name}" if args.name else args.task
    grid = "3" if args.small else "7"
    out = exp.results / f"{label}.png"
    argv = [str(checkpoint), "--grid", grid, "--seconds", "1.0", "--out", str(out)]
    exp.record("latent", argv)
    latent.main(argv)
    rows = json.loads(out.with_suffix(".json").read_text())
    exp.finish_entries({label: {"ll": from_repo(checkpoint), **summary(rows)}})


def summary(rows: list[dict]) -> dict:
    """The ranges of a grid's displacements and turns, how many commands turn over 0.3 rad
    each way (+ left), and how many fall."""
    forward = [r["forward_m"] for r in rows]
    turns = [r["turn_rad"] for r in rows]
    return {"latent_commands": len(rows), "forward_m": [min(forward), max(forward)],
            "turn_rad": [min(turns), max(turns)],
            "turns_over_0.3_rad": {"left": sum(t > 0.3 for t in turns),
                                   "right": sum(t < -0.3 for t in turns)},
            "fell": sum(r["min_height_m"] < 0.25 for r in rows)}


if __name__ == "__main__":
    main()
