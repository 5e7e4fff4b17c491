"""``python -m pixels2legs.latent CHECKPOINT``: what a trained LL does with each latent command.

A uniform grid of commands over the first two latent dimensions (the others zero), in the HL's
output range [-1, 1], is fed to the trained LL for ``--seconds`` (1 s by default) each, from the
standing pose on flat ground: the LL, PMTG and physics exactly as in training, only the command
is held fixed. The figure shows the trunk's XY trajectories colour-coded by command, and the grid
of arrows (each command's displacement, in the robot's starting frame) as the paper draws it.
``--out`` also gets a JSON of every command's displacement and turn.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from pixels2legs.learn import compile_cache
from pixels2legs.learn.evaluation import Evaluation
from pixels2legs.learn.walks import LatentWalks, command_grid, hold_commands


def walk(evaluation: Evaluation, commands: np.ndarray, seconds: float) -> LatentWalks:
    """Every command held for ``seconds`` by ``evaluation``'s LL, from standing, on flat ground."""
    return hold_commands(evaluation.trainer.hierarchy, evaluation.params,
                         evaluation.normalizer, commands, seconds)


def command_colours(commands: np.ndarray) -> np.ndarray:
    """A colour per command: hue from its angle in the (z0, z1) plane, strength from its norm."""
    angle = (np.arctan2(commands[:, 1], commands[:, 0]) / (2 * np.pi)) % 1.0
    strength = np.clip(np.linalg.norm(commands[:, :2], axis=1) / np.sqrt(2.0), 0.15, 1.0)
    hsv = np.stack([angle, strength, np.full_like(angle, 0.85)], axis=1)
    return matplotlib.colors.hsv_to_rgb(hsv)


def draw(walks: LatentWalks, path: Path, title: str) -> None:
    """XY trajectories colour-coded by command, and the command grid's displacement arrows."""
    colours = command_colours(walks.commands)
    fig = Figure(figsize=(12, 5.6), constrained_layout=True)
    left, right = fig.subplots(1, 2)
    for xy, colour in zip(walks.xy, colours):
        left.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.4)
        left.plot(xy[-1, 0], xy[-1, 1], "o", color=colour, ms=3)
    left.plot(0, 0, "k^", ms=9, label="start (facing +x)")
    left.set_aspect("equal", adjustable="datalim")
    left.set_xlabel("forward (m)")
    left.set_ylabel("left (m)")
    left.set_title("trunk paths, colour = command")
    left.legend(loc="best")
    left.grid(alpha=0.3)
    end = walks.xy[:, -1]
    size = int(round(np.sqrt(len(end))))
    spacing = 2.0 / max(size - 1, 1)
    scale = 0.9 * spacing / max(float(np.max(np.linalg.norm(end, axis=1))), 1e-6)
    right.quiver(walks.commands[:, 0], walks.commands[:, 1], end[:, 0] * scale,
                 end[:, 1] * scale, color=colours, angles="xy", scale_units="xy", scale=1.0,
                 width=0.006)
    right.set_xlim(-1.25, 1.25)
    right.set_ylim(-1.25, 1.25)
    right.set_aspect("equal")
    right.set_xlabel("latent z0")
    right.set_ylabel("latent z1")
    right.set_title(f"displacement per command, as on the left (longest "
                    f"{np.max(np.linalg.norm(end, axis=1)):.2f} m)")
    right.grid(alpha=0.3)
    fig.suptitle(title)
    fig.savefig(path, dpi=90)


def summary(walks: LatentWalks) -> list[dict]:
    return [{"command": [float(v) for v in c], "forward_m": float(xy[-1, 0]),
             "left_m": float(xy[-1, 1]), "turn_rad": float(yaw[-1]),
             "min_height_m": float(np.min(h))}
            for c, xy, yaw, h in zip(walks.commands, walks.xy, walks.yaw, walks.height)]


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.latent", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="run directory, RUN_DIR/checkpoints/<iteration>, or "
                                           "a shipped policy's name (pixels2legs.learn.pretrained)")
    parser.add_argument("--grid", type=int, default=7, help="commands per latent axis")
    parser.add_argument("--seconds", type=float, default=1.0, help="how long each is held")
    parser.add_argument("--out", type=Path, default=None,
                        help="PNG path (default: <run>/latent-<iteration>.png)")
    return parser.parse_args(argv)


def main(argv=None) -> None:
    args = parse_args(argv)
    compile_cache.enable()
    try:
        if not args.seconds > 0:
            raise ValueError(f"--seconds {args.seconds} must be positive")
        evaluation = Evaluation(args.checkpoint)
        if not evaluation.config.policy.hierarchical:
            raise ValueError(f"{args.checkpoint} is a {evaluation.config.policy.kind} policy, "
                             "which has no latent command")
        commands = command_grid(args.grid, evaluation.config.policy.latent_dim)
    except ValueError as error:
        sys.exit(f"pixels2legs.latent: error: {error}")
    walks = walk(evaluation, commands, args.seconds)
    run_dir = evaluation.run_dir
    out = args.out or run_dir / f"latent-{evaluation.iteration}.png"
    draw(walks, out, f"{evaluation.config.task} LL, iteration {evaluation.iteration}: "
                     f"{len(commands)} commands held {args.seconds:g} s each")
    out.with_suffix(".json").write_text(json.dumps(summary(walks), indent=2) + "\n")
    print(f"wrote {out} and {out.with_suffix('.json')}")


if __name__ == "__main__":
    main()
