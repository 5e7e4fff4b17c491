"""``python -m pixels2legs.show --task cliff|maze|goal --seed N``: a look at one sampled world.

Writes a PNG: the top view of the world (walkway or pillars and walls, the robot's footprint and
camera field of view, the goal), beside the depth images the HL would get at 16x16 and 32x32.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

import jax
import matplotlib
import mujoco
import numpy as np

from pixels2legs import camera, robot, tasks, world

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

RESOLUTIONS = (16, 32)


def rectangle(centre, yaw, half_x, half_y) -> np.ndarray:
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [half_x, half_y]
    c, s = math.cos(yaw), math.sin(yaw)
    return corners @ np.array([[c, s], [-s, c]]) + centre


def draw_world(axis, task: tasks.Task, w: world.World) -> None:
    """The world's boxes (walkway, pillars, walls) and, for the goal task, the goal."""
    model = task.model
    pos, quat = np.asarray(w.geom_pos), np.asarray(w.geom_quat)
    for g in range(model.ngeom):
        name = model.geom(g).name
        if model.geom_bodyid[g] != 0 or model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
            continue
        yaw = 2 * math.atan2(quat[g, 3], quat[g, 0])
        colour = "#d9cdb8" if name.startswith("cliff") else "#5a5a5a"
        axis.add_patch(Polygon(rectangle(pos[g, :2], yaw, *model.geom_size[g, :2]),
                               closed=True, facecolor=colour, edgecolor="none"))
    if task.name == "goal":
        goal = np.asarray(w.goal)
        axis.add_patch(Circle(goal, task.config.goal_radius, color="tab:green", alpha=0.5))
        axis.plot(*goal, "*", color="tab:green", markersize=14, label="goal")


def draw_robot(axis, task: tasks.Task, state) -> None:
    xy = np.asarray(robot.trunk_xy(state.data))
    yaw = float(robot.trunk_yaw(state.data))
    half = getattr(task.config, "footprint", (0.34, 0.2))
    axis.add_patch(Polygon(rectangle(xy, yaw, *half), closed=True, facecolor="tab:blue"))
    half_fov = math.radians(task.camera.fov_deg) / 2
    for side in (-1, 1):
        ray = task.camera.max_range * np.array([math.cos(yaw + side * half_fov),
                                                math.sin(yaw + side * half_fov)])
        axis.plot([xy[0], xy[0] + ray[0]], [xy[1], xy[1] + ray[1]], color="tab:blue", lw=0.8)


def frame(axis, task: tasks.Task, path=None) -> None:
    """Limits and labels of a top view: the arena, or the cliff up to where ``path`` got."""
    if task.name == "cliff":
        reach = task.config.x_range[1]
        if path is not None and len(path):
            reach = max(4.0, float(np.max(path[:, 0])) + 2.0)
        axis.set(xlim=(task.config.x_range[0], min(reach, task.config.x_range[1])),
                 ylim=(-4.5, 4.5))
    else:
        extent = task.config.arena / 2 + 0.3
        axis.set(xlim=(-extent, extent), ylim=(-extent, extent))
    axis.set(aspect="equal", xlabel="x (m)", ylabel="y (m)")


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
    fig = plt.figure(figsize=(14, 6), constrained_layout=True)
    grid = fig.add_gridspec(1, 4, width_ratios=[2.2, 0.05, 1, 1])
    top = fig.add_subplot(grid[0])
    top.set_facecolor("#20242a" if task.name == "cliff" else "#eeeeee")
    draw_world(top, task, state.world)
    draw_robot(top, task, state)
    frame(top, task)
    top.set(title=f"{task.name}, seed {seed}")
    for k, image in enumerate(depth_images(task, state)):
        axis = fig.add_subplot(grid[2 + k])
        shown = axis.imshow(image, cmap="viridis_r", vmin=0.0, vmax=1.0)
        axis.set(title=f"HL depth {image.shape[0]}x{image.shape[1]}", xticks=[], yticks=[])
    fig.colorbar(shown, ax=axis, fraction=0.046, label=f"depth / {task.camera.max_range} m")
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None) -> Path:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.show", description=__doc__)
    parser.add_argument("--task", required=True, choices=tasks.names())
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("."), help="folder for the PNG")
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
