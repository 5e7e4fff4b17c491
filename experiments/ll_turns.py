"""Which way an LL turns, from standing and once walking, from each TG start phase: the latent
figure's 7x7 command grid held ``--seconds`` on flat ground, and the heading change of each
command over the window from ``--after`` seconds to the end. Prints one JSON line per phase.

    python experiments/ll_turns.py CHECKPOINT [--seconds 3] [--after 1] [--phases 0 3.1416]

An episode's TG starts at phase 0. ``--after 0`` is the latent figure's own count
(``latent_space.py``, 1 s from standing).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from pixels2legs.learn import walks
from pixels2legs.learn.evaluation import Evaluation

TURN = 0.3  # rad over the window: a command that turns


def turns(evaluation: Evaluation, seconds: float, after: float, phase: float,
          grid: int = 7) -> np.ndarray:
    """The heading change (rad, unwrapped, + left) of each grid command from ``after`` to
    ``seconds`` seconds, the TG starting at ``phase``."""
    commands = walks.command_grid(grid, evaluation.trainer.policy.command_dim)
    walked = walks.hold_commands(evaluation.trainer.hierarchy, evaluation.params,
                                 evaluation.normalizer, commands, seconds, phase)
    yaw = np.unwrap(np.asarray(walked.yaw), axis=1)
    start = round(after / evaluation.trainer.hierarchy.dt)
    return yaw[:, -1] - yaw[:, start]


def summary(turned: np.ndarray, phase: float) -> dict:
    """How many commands turn over ``TURN`` each way, the most each way, and the mean."""
    return {"phase": phase, "commands": len(turned),
            "left": int(np.sum(turned > TURN)), "right": int(np.sum(turned < -TURN)),
            "most_left_rad": float(turned.max()), "most_right_rad": float(-turned.min()),
            "mean_rad": float(turned.mean())}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", help="a run, one of its checkpoints, or a shipped policy")
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--after", type=float, default=1.0)
    p.add_argument("--phases", type=float, nargs="+", default=[0.0, math.pi])
    p.add_argument("--grid", type=int, default=7)
    args = p.parse_args(argv)
    if not 0.0 <= args.after < args.seconds:
        p.error(f"--after {args.after} must be from 0 to below --seconds {args.seconds}")
    evaluation = Evaluation(args.checkpoint)
    for phase in args.phases:
        turned = turns(evaluation, args.seconds, args.after, phase, args.grid)
        print(json.dumps({"window_s": [args.after, args.seconds], **summary(turned, phase)}))


if __name__ == "__main__":
    main()
