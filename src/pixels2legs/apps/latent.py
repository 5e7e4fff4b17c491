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
import functools
import json
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import matplotlib
import numpy as np
from matplotlib.figure import Figure
from flax import struct

from pixels2legs.envs import pmtg, robot, sim
from pixels2legs.learn import compile_cache
from pixels2legs.envs._quiet_mjx import mjx
from pixels2legs.learn.evaluation import Evaluation
from pixels2legs.precision import precise


@struct.dataclass
class LatentWalks:
    commands: jax.Array  # (K, latent_dim)
    xy: jax.Array  # (K, T + 1, 2) trunk position from the start, starting frame (x forward)
    yaw: jax.Array  # (K, T + 1) heading change (rad)
    height: jax.Array  # (K, T + 1) trunk height (m); a fall shows as a drop


def command_grid(size: int, latent_dim: int) -> np.ndarray:
    """(size * size, latent_dim) commands: a uniform grid over dimensions 0 and 1 in [-1, 1]."""
    if latent_dim < 2:
        raise ValueError(f"the latent grid needs at least 2 latent dimensions; this policy "
                         f"has {latent_dim}")
    if size < 2:
        raise ValueError(f"--grid {size} must be at least 2")
    axis = np.linspace(-1.0, 1.0, size)
    first, second = np.meshgrid(axis, axis, indexing="ij")
    commands = np.zeros((size * size, latent_dim), np.float32)
    commands[:, 0], commands[:, 1] = first.ravel(), second.ravel()
    return commands


def walk(evaluation: Evaluation, commands: np.ndarray, seconds: float) -> LatentWalks:
    """Every command held for ``seconds`` by the trained LL, from standing, on flat ground."""
    hierarchy = evaluation.trainer.hierarchy
    model = robot.load()
    mx = mjx.put_model(model)
    steps = max(1, round(seconds / hierarchy.dt))
    position, yaw = _walks(hierarchy, steps, jnp.asarray(commands), evaluation.params,
                           evaluation.normalizer, mx, sim.standing_data(model, mx))
    position, yaw = np.asarray(position), np.asarray(yaw)
    return LatentWalks(commands=np.asarray(commands),
                       xy=in_start_frame(position[..., :2] - position[:, :1, :2], yaw[:, 0]),
                       yaw=yaw - yaw[:, :1], height=position[..., 2])


@functools.partial(jax.jit, static_argnums=(0, 1))
@precise
def _walks(hierarchy, steps: int, commands, params, normalizer, mx, start):
    """(trunk positions (K, steps + 1, 3), headings (K, steps + 1)) of every command."""
    def one(command):
        def step(carry, _):
            data, tg = carry
            ctrl, tg = hierarchy.low_level(params, normalizer, data, tg, command)
            data = sim.physics_step(mx, data.replace(ctrl=ctrl))
            return (data, tg), (robot.trunk_position(data), robot.trunk_yaw(data))

        _, (position, yaw) = jax.lax.scan(step, (start, pmtg.init()), length=steps)
        return (jnp.concatenate([robot.trunk_position(start)[None], position]),
                jnp.concatenate([robot.trunk_yaw(start)[None], yaw]))

    return jax.vmap(one)(commands)


def in_start_frame(xy: np.ndarray, yaw0: np.ndarray) -> np.ndarray:
    """World offsets (K, T, 2) rotated into each walk's starting heading (x forward, y left)."""
    c, s = np.cos(-yaw0)[:, None], np.sin(-yaw0)[:, None]
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], -1)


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
