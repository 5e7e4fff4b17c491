"""Top views of a task's worlds: the boxes (walkway, pillars, walls), the goal, the robot with
its camera's field of view, and evaluated episodes' paths with the HL's decisions."""

from __future__ import annotations

import math
from pathlib import Path

import jax
import mujoco
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from pixels2legs.envs import robot, tasks, world
from pixels2legs.envs.world import Reason
from pixels2legs.learn.evaluation import Evaluation

DRAWN_EPISODES = 4


def rectangle(centre, yaw, half_x, half_y) -> np.ndarray:
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [half_x, half_y]
    c, s = math.cos(yaw), math.sin(yaw)
    return corners @ np.array([[c, s], [-s, c]]) + centre


def draw_world(axis, task: tasks.Task, w: world.World) -> None:
    """The world's boxes (walkway, pillars, walls) and the task's goal, if it has one."""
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
    marker = task.goal_marker(w)
    if marker is not None:
        goal, radius = np.asarray(marker[0]), float(marker[1])
        axis.add_patch(Circle(goal, radius, color="tab:green", alpha=0.5))
        axis.plot(*goal, "*", color="tab:green", markersize=14, label="goal")


def draw_robot(axis, task: tasks.Task, state) -> None:
    xy = np.asarray(robot.trunk_xy(state.data))
    yaw = float(robot.trunk_yaw(state.data))
    half = task.footprint
    axis.add_patch(Polygon(rectangle(xy, yaw, *half), closed=True, facecolor="tab:blue"))
    half_fov = math.radians(task.camera.fov_deg) / 2
    for side in (-1, 1):
        ray = task.camera.max_range * np.array([math.cos(yaw + side * half_fov),
                                                math.sin(yaw + side * half_fov)])
        axis.plot([xy[0], xy[0] + ray[0]], [xy[1], xy[1] + ray[1]], color="tab:blue", lw=0.8)


def frame(axis, task: tasks.Task, path=None) -> None:
    """Limits (the task's, holding ``path``) and labels of a top view, on the task's ground."""
    xlim, ylim = task.view_limits(path)
    axis.set(xlim=xlim, ylim=ylim, aspect="equal", xlabel="x (m)", ylabel="y (m)",
             facecolor=task.top_view_background)


def draw_paths(evaluation: Evaluation, episodes, path: Path) -> None:
    """Top views of the first episodes' paths, a dot at every HL decision."""
    task = evaluation.trainer.task
    count = min(DRAWN_EPISODES, np.asarray(episodes.returns).shape[1])
    fig = Figure(figsize=(4.5 * count, 4.5), constrained_layout=True)
    axes = fig.subplots(1, count, squeeze=False)
    for i, axis in enumerate(axes[0]):
        draw_world(axis, task, jax.tree.map(lambda x, i=i: np.asarray(x)[0, i], episodes.world))
        trace = np.asarray(episodes.path)[0, i]
        trace = trace[~np.isnan(trace[:, 0])]
        axis.plot(trace[:, 0], trace[:, 1], color="tab:orange", lw=1.5)
        axis.plot(trace[:1, 0], trace[:1, 1], "s", color="tab:blue", ms=7, label="start")
        decided = trace[trace[:, 2] > 0]
        axis.plot(decided[:, 0], decided[:, 1], "o", color="white", mec="black", ms=4)
        reason = Reason(int(np.asarray(episodes.reason)[0, i])).name.lower()
        axis.set_title(f"episode {i}: return {float(np.asarray(episodes.returns)[0, i]):.2f}, "
                       f"{reason}")
        frame(axis, task, trace[:, :2])
    fig.suptitle(f"{evaluation.config.task} / {evaluation.config.policy.kind}, iteration "
                 f"{evaluation.iteration}: dots are HL decisions")
    fig.savefig(path, dpi=80)
