"""Can the maze be walked with a given LL? A hand-written HL answers it: it steers towards the
side of the depth image with more free space, and the checkpoint's LL walks.

    python experiments/oracle_hl.py RUN/checkpoints/N --gain 4 --episodes 32
    python experiments/oracle_hl.py RUN/checkpoints/N --task goal --goal-gain 1

The rule is ``pixels2legs.learn.hl_rule.Rule`` with its straight command ``(forward, straight)``
and its left turn along the latent's second axis: ``(forward, clip(straight + clip(gain * (left
- right) + goal_gain * sin(bearing))))``, held for 50 LL steps; free space on a side is the mean
depth of that half's upper rows, and the bearing is the goal's (the origin's in maze traversal)
from the robot's heading, read from the raw task input (either frame). (Runs before
2026-12-20 clipped ``straight + gain * (left - right)`` first, then added the goal term.)
A high return means the design (LL, camera, HL rate, footprint) allows avoidance and ARS has
not found it; a low one means the design stops it. Prints the mean return and how episodes end.

``--rule gap`` (goal finding) steers instead towards the heading nearest the goal's bearing along
which nothing seen lies within ``--reach`` m ahead and ``--width`` m aside of the trunk's path
(``gap_heading``), turning by ``--gain`` per radian; its straight command and left turn are
calibrated on the checkpoint's LL (``hl_rule.calibrate``):

    python experiments/oracle_hl.py RUN/checkpoints/N --task goal --rule gap --gain 2

With ``--view map`` the gap rule sees every pillar and wall all around instead of the image
(``map_points``): a bound on what memory or a wider view could give the same rule.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import math

import jax
import jax.numpy as jnp
import numpy as np

from pixels2legs.envs import camera, robot, world
from pixels2legs.learn import hl_rule, policy
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


def bearing_sin(task_obs, frame: str = "world"):
    """sin of the target's bearing from the robot's heading, from the task input: in the world
    frame (robot minus target, cos yaw, sin yaw), or in the robot frame, which holds it."""
    if frame == "robot":
        return task_obs[3]
    offset = -task_obs[:2]
    return (task_obs[2] * offset[1] - task_obs[3] * offset[0]) / (
        jnp.linalg.norm(offset) + 1e-6)


def with_hl(evaluation: Evaluation, command_of, duration: float = -1.0,
            rate: float | None = None) -> Evaluation:
    """A copy of ``evaluation`` whose HL gives ``command_of(walker)`` for ``duration`` (the HL's
    output in [-1, 1]; -1, the default, the shortest); with ``rate``, each decision moves each
    of the command's entries at most ``rate`` from the last command."""
    def think(params, norm, walker):
        command = command_of(walker)
        if rate is not None:
            command = walker.command + jnp.clip(command - walker.command, -rate, rate)
        return policy.HighOutput(command, jnp.float32(duration), walker.memory)

    return with_think(evaluation, think)


def with_think(evaluation: Evaluation, think) -> Evaluation:
    """A copy of ``evaluation`` whose HL pass is ``think(params, norm, walker)``."""
    return with_hierarchy(evaluation, think=think)


def with_camera(evaluation: Evaluation, fov_deg: float) -> Evaluation:
    """A copy of ``evaluation`` whose camera spans ``fov_deg`` degrees (the same image size,
    so the trained HL reads it unchanged)."""
    task = evaluation.trainer.hierarchy.task
    view = dataclasses.replace(task.config.camera, fov_deg=fov_deg)
    return with_hierarchy(evaluation,
                          task=type(task)(dataclasses.replace(task.config, camera=view)))


def with_hierarchy(evaluation: Evaluation, **attributes) -> Evaluation:
    """A copy of ``evaluation`` whose hierarchy has ``attributes`` set. Its trainer and
    hierarchy are copies with their own compiled episodes and iteration: trainers are shared
    by shape within a process, and a compiled program would keep what it was traced with."""
    hierarchy = copy.copy(evaluation.trainer.hierarchy)
    for name, value in attributes.items():
        setattr(hierarchy, name, value)
    trainer = copy.copy(evaluation.trainer)
    trainer.hierarchy = hierarchy
    trainer.episodes = trainer.jit(hierarchy.run, static_argnums=3)
    trainer.iteration = trainer.jit(trainer._iteration, donate_argnums=0)  # trains under it
    driven = copy.copy(evaluation)
    driven.trainer = trainer
    return driven


def sharpest_turns(evaluation: Evaluation) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The commands of ``evaluation``'s LL that turn furthest right and furthest left, upright,
    over the calibration grid's holds from standing (``hl_rule.calibrate``'s)."""
    hierarchy = evaluation.trainer.hierarchy
    held = hl_rule.calibration_walks(hierarchy, evaluation.params, evaluation.normalizer)
    turn, _, upright, _ = hl_rule.outcomes(held)
    turn = np.where(upright, turn, np.nan)
    return (tuple(float(v) for v in held.commands[np.nanargmin(turn)]),
            tuple(float(v) for v in held.commands[np.nanargmax(turn)]))


def with_turn_first(evaluation: Evaluation, off: float) -> tuple[Evaluation, tuple, tuple]:
    """(``evaluation`` whose learned HL is overruled while the goal lies more than ``off`` rad
    from the heading: then it holds its LL's sharpest turn towards the goal for the shortest
    duration; the right turn, the left turn). Goal finding in the robot frame."""
    if evaluation.config.task_frame != "robot":
        raise SystemExit("--turn-first reads the goal's bearing in the robot frame; give a "
                         "checkpoint trained with --task-frame robot")
    right, left = sharpest_turns(evaluation)
    learned = evaluation.trainer.hierarchy.think

    def think(params, norm, walker):
        obs = walker.env.task_obs
        return turn_first(learned(params, norm, walker), jnp.arctan2(obs[3], obs[2]), off,
                          right, left)

    return with_think(evaluation, think), right, left


def turn_first(out: policy.HighOutput, bearing, off: float, right, left) -> policy.HighOutput:
    """``out``, or while the goal's ``bearing`` (rad, + left) is more than ``off`` from the
    heading, the ``right`` or ``left`` turn towards it for the shortest duration."""
    return overruled(out, jnp.abs(bearing) > off,
                     jnp.where(bearing > 0, jnp.asarray(left), jnp.asarray(right)))


def overruled(out: policy.HighOutput, overrule, command) -> policy.HighOutput:
    """``out``, or where ``overrule``, ``command`` for the shortest duration."""
    return out.replace(command=jnp.where(overrule, command, out.command),
                       duration=jnp.where(overrule, jnp.float32(-1.0), out.duration))


def with_flank_reflex(evaluation: Evaluation, reach: float) -> tuple[Evaluation, tuple, tuple]:
    """(``evaluation`` whose learned HL is overruled while a pillar's centre lies within
    ``reach`` m beside the trunk (outside the camera's view, up to 90 degrees off the heading):
    then the LL holds its sharpest turn away from it; the right turn, the left turn).
    A probe of what knowing about the pillar being passed would give; the HL is not told."""
    task = evaluation.trainer.hierarchy.task
    view_half = math.radians(task.config.camera.fov_deg / 2)
    right, left = sharpest_turns(evaluation)
    learned = evaluation.trainer.hierarchy.think

    def think(params, norm, walker):
        data = walker.env.data
        side = flank_side(robot.trunk_xy(data), robot.trunk_yaw(data),
                          walker.env.world.geom_pos[task.pillars, :2], view_half, reach)
        return flank_reflex(learned(params, norm, walker), side, right, left)

    return with_think(evaluation, think), right, left


def flank_side(xy, yaw, pillars, view_half: float, reach: float):
    """+1 where the nearest pillar beside a trunk at ``xy`` facing ``yaw`` lies on its left, -1
    on its right, 0 where none does: beside is within ``reach`` m and more than ``view_half``
    rad but at most 90 degrees off the heading (``goal_bearing.hits``' beside)."""
    ahead, left = in_trunk_frame(pillars - xy, yaw)
    off = jnp.abs(jnp.arctan2(left, ahead))
    distance = jnp.hypot(ahead, left)
    beside = (off > view_half) & (off <= math.pi / 2) & (distance <= reach)
    nearest = jnp.argmin(jnp.where(beside, distance, jnp.inf))
    return jnp.where(jnp.any(beside), jnp.sign(left[nearest]), 0.0)


def flank_reflex(out: policy.HighOutput, side, right, left) -> policy.HighOutput:
    """``out``, or where a pillar lies beside (``side`` +1 left, -1 right), the turn away from
    it for the shortest duration."""
    return overruled(out, side != 0, jnp.where(side > 0, jnp.asarray(right), jnp.asarray(left)))


def with_oracle(evaluation: Evaluation, rule: hl_rule.Rule):
    """``evaluation`` whose HL is ``rule`` (shortest duration)."""
    task, frame = evaluation.trainer.hierarchy.task, evaluation.config.task_frame
    return with_hl(evaluation, lambda walker: rule.command(
        task.depth(walker.env), bearing_sin(walker.env.task_obs, frame)))


VIEWS = ("camera", "map")
GAP_HEADINGS = 73  # candidate headings over the full turn, 5 degrees apart


def seen_points(image, config: camera.CameraConfig, rows: int, lens_ahead: float):
    """(ahead, left) in m from the trunk's centre of the nearest thing in each column of the
    normalized depth image's upper ``rows`` rows, and whether the column saw anything; the lens
    sits ``lens_ahead`` m in front of the trunk's centre and looks level (the maze's camera)."""
    lefts = jnp.asarray(camera.column_tangents(config))
    depth = jnp.min(image[:rows], axis=0) * config.max_range
    return depth + lens_ahead, depth * lefts, depth < config.max_range * (1 - 1e-4)


def gap_heading(image, bearing, config: camera.CameraConfig, reach: float, width: float,
                rows: int, lens_ahead: float):
    """The heading (rad, + left of the trunk's) nearest ``bearing`` along which nothing seen lies
    within ``reach`` m ahead and ``width`` m aside; unseen directions count as free."""
    return free_heading(*seen_points(image, config, rows, lens_ahead), bearing, reach, width)


def free_heading(ahead, left, seen, bearing, reach: float, width: float):
    """The heading nearest ``bearing`` along which none of the ``seen`` points (``ahead``,
    ``left`` of the trunk's centre, m) lies within ``reach`` m ahead and ``width`` m aside."""
    headings = jnp.linspace(-math.pi, math.pi, GAP_HEADINGS)
    ux, uy = jnp.cos(headings)[:, None], jnp.sin(headings)[:, None]
    along, aside = ahead * ux + left * uy, jnp.abs(ahead * uy - left * ux)
    blocked = jnp.any(seen & (along > 0) & (along < reach) & (aside < width), axis=1)
    off = jnp.abs(jnp.angle(jnp.exp(1j * (headings - bearing))))
    return headings[jnp.argmin(off + 2 * math.pi * blocked)]


MAP_SPACING = 0.1  # m between the outline points of a pillar or wall that ``map_points`` gives


def outline(centre, half_x: float, half_y: float):
    """Points MAP_SPACING apart (at most) along a box's outline, (K, 2)."""
    nx, ny = (max(2, math.ceil(2 * h / MAP_SPACING) + 1) for h in (half_x, half_y))
    xs, ys = jnp.linspace(-half_x, half_x, nx), jnp.linspace(-half_y, half_y, ny)
    sides = [jnp.stack([xs, jnp.full(nx, y)], 1) for y in (-half_y, half_y)]
    sides += [jnp.stack([jnp.full(ny, x), ys], 1) for x in (-half_x, half_x)]
    return jnp.concatenate(sides) + centre


def map_points(xy, yaw, pillars, pillar_half: float, arena_half: float):
    """(ahead, left, seen) of every pillar's and wall's outline from a trunk at ``xy`` facing
    ``yaw``: what ``free_heading`` reads when the HL knows the whole map, all around."""
    boxes = jnp.concatenate([jax.vmap(outline, (0, None, None))(pillars, pillar_half,
                                                                   pillar_half).reshape(-1, 2),
                             outline(jnp.zeros(2), arena_half, arena_half)])
    return (*in_trunk_frame(boxes - xy, yaw), jnp.ones(len(boxes), bool))


def in_trunk_frame(offsets, yaw):
    """(ahead, left) in m of world-axis ``offsets`` (N, 2) from a trunk facing ``yaw``."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    return offsets[:, 0] * c + offsets[:, 1] * s, offsets[:, 1] * c - offsets[:, 0] * s


def with_gap(evaluation: Evaluation, rule: hl_rule.Rule, reach: float, width: float,
             rows: int | None = None, view: str = "camera"):
    """``evaluation`` whose HL turns towards the free heading (goal finding, robot frame), by
    ``rule.gain`` per radian: free in the depth image (``view`` "camera") or on the whole map,
    every pillar and wall all around ("map")."""
    if evaluation.config.task_frame != "robot":
        raise SystemExit("--rule gap reads the goal's bearing in the robot frame; give a "
                         "checkpoint trained with --task-frame robot")
    task = evaluation.trainer.hierarchy.task
    config = task.config.camera
    rows = rows or config.resolution // 2
    lens_ahead = float(task.model.site_pos[world.head_site(task.model)][0])

    def points(walker):
        if view == "map":
            data = walker.env.data
            return map_points(robot.trunk_xy(data), robot.trunk_yaw(data),
                              walker.env.world.geom_pos[task.pillars, :2],
                              task.config.pillar_size / 2, task.config.arena / 2)
        return seen_points(task.depth(walker.env), config, rows, lens_ahead)

    def command_of(walker):
        obs = walker.env.task_obs
        bearing = jnp.arctan2(obs[3], obs[2])
        return rule.steer(rule.gain * free_heading(*points(walker), bearing, reach, width))

    return with_hl(evaluation, command_of)


def calibrated_gap(evaluation: Evaluation, gain: float, reach: float, width: float,
                   view: str = "camera"):
    """(``evaluation`` steered by the gap rule, that rule): its straight command and left turn
    calibrated once on ``evaluation``'s own LL, turning by ``gain`` per radian."""
    rule = dataclasses.replace(hl_rule.calibrate(evaluation.trainer.hierarchy, evaluation.params,
                                                 evaluation.normalizer), gain=gain)
    return with_gap(evaluation, rule, reach, width, view=view), rule


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a maze or goal checkpoint with a 2-D latent")
    parser.add_argument("--gain", type=float, default=4.0)
    parser.add_argument("--straight", type=float, default=0.4,
                        help="the turn command that walks straight")
    parser.add_argument("--forward", type=float, default=0.0)
    parser.add_argument("--goal-gain", type=float, default=0.0,
                        help="turn towards the goal (maze: the origin; negative turns away)")
    parser.add_argument("--task", default=None, help="run on this task (default: its own)")
    parser.add_argument("--episodes", type=int, default=32)
    parser.add_argument("--rule", choices=("free-space", "gap"), default="free-space")
    parser.add_argument("--reach", type=float, default=1.5, help="--rule gap: m looked ahead")
    parser.add_argument("--width", type=float, default=0.4,
                        help="--rule gap: m kept free each side of the path")
    parser.add_argument("--pillars", type=int, default=None, help="among N pillars")
    parser.add_argument("--view", choices=VIEWS, default="camera",
                        help="--rule gap: what counts as seen: the depth image (the default) or "
                             "every pillar and wall all around (map)")
    args = parser.parse_args(argv)
    if args.view != "camera" and args.rule != "gap":
        raise SystemExit(f"--view {args.view}: only the gap rule reads the map; add --rule gap")
    evaluation = Evaluation(args.checkpoint).on(args.task, pillars=args.pillars)
    if args.rule == "gap":
        evaluation, rule = calibrated_gap(evaluation, args.gain, args.reach, args.width,
                                          args.view)
        described = {"reach": args.reach, "width": args.width, "view": args.view,
                     "straight": rule.straight,
                     "left_turn": rule.left_turn}
    else:
        rule = hl_rule.Rule(straight=(args.forward, args.straight), left_turn=(0.0, 1.0),
                            gain=args.gain, goal_gain=args.goal_gain)
        evaluation = with_oracle(evaluation, rule)
        described = {"goal_gain": args.goal_gain, "straight": args.straight,
                     "forward": args.forward}
    episodes = evaluation.run(args.episodes, EVALUATION_SEED)
    print(json.dumps({"checkpoint": args.checkpoint, "task": evaluation.config.task,
                      "rule": args.rule, "gain": args.gain, **described,
                      **summarize(evaluation.config.task, episodes)}))


if __name__ == "__main__":
    main()
