"""``python -m pixels2legs.show --task cliff|maze|goal --seed N``: a look at one sampled world.

Writes a PNG: the top view of the world (walkway or pillars and walls, the robot's footprint and
camera field of view, the goal), beside the depth images the HL would get at 16x16 and 32x32.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import jax
import numpy as np
from matplotlib.figure import Figure

from pixels2legs.envs import camera, tasks, world
from pixels2legs.plots import worlds

RESOLUTIONS = (16, 32)


def depth_images(task: tasks.Task, state) -> list[np.ndarray]:
    model = world.env_model(task.mx, state.world)
    images = []
    for resolution in RESOLUTIONS:
        config = dataclasses.replace(task.camera, resolution=resolution)
        image = jax.jit(camera.depth_image, static_argnums=(2, 3))(model, state.data, task.head,
                                                                   config)
        images.append(np.asarray(image))
    return images


def plot(task: tasks.Task, state, seed: int, path: Path) -> None:
    fig = Figure(figsize=(14, 6), constrained_layout=True)
    grid = fig.add_gridspec(1, 4, width_ratios=[2.2, 0.05, 1, 1])
    top = fig.add_subplot(grid[0])
    worlds.draw_world(top, task, state.world)
    worlds.draw_robot(top, task, state)
    worlds.frame(top, task)
    top.set(title=f"{task.name}, seed {seed}")
    for k, image in enumerate(depth_images(task, state)):
        axis = fig.add_subplot(grid[2 + k])
        shown = axis.imshow(image, cmap="viridis_r", vmin=0.0, vmax=1.0)
        axis.set(title=f"HL depth {image.shape[0]}x{image.shape[1]}", xticks=[], yticks=[])
    fig.colorbar(shown, ax=axis, fraction=0.046, label=f"depth / {task.camera.max_range} m")
    fig.savefig(path, dpi=90)


def main(argv=None) -> Path:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.show", description=__doc__)
    parser.add_argument("--task", required=True, choices=tasks.names())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("show-output"),
                        help="folder for the PNG (default: show-output/, which git ignores)")
    args = parser.parse_args(argv)
    task = tasks.make(args.task)
    print(f"drawing a {args.task} world (seed {args.seed}); the first run compiles for a while",
          flush=True)
    state = jax.jit(task.reset)(jax.random.key(args.seed))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"world_{args.task}_seed{args.seed}.png"
    plot(task, state, args.seed, path)
    print(f"wrote {path}")
    return path


if __name__ == "__main__":
    main()
