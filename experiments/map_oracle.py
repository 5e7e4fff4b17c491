"""Is goal finding among the pillars possible with a given LL, for an HL that knows the map?

    python experiments/map_oracle.py CHECKPOINT --pillars 40 20 10 --episodes 32 [--plan]

An HL that is told where every pillar is steers the checkpoint's LL by a potential field: the
unit vector to the goal plus a push away from each pillar within ``--reach`` m (``--push`` over
the squared distance) and from the walls; the LL gets ``straight + clip(gain * heading error)
* left_turn`` (the rule of ``hl_rule.calibrate`` for that LL) every 50 LL steps. With
``--plan`` it tries each of the LL's upright moves of the calibration grid 0.6 s ahead instead
and takes the one that ends lowest in a potential, facing the goal, clear of the footprint
check. No camera, no learning: where this HL fails, an HL that reads the depth image will
hardly succeed, and the limit is the LL's turning against the pillars' density, not avoidance
from pixels. Prints one JSON line per pillar count (``pixels2legs.learn.evaluation.summarize``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import jax
import jax.numpy as jnp
import numpy as np

import oracle_hl
from pixels2legs.envs import maze, robot
from pixels2legs.learn import hl_rule
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


@dataclasses.dataclass(frozen=True)
class Field:
    reach: float = 1.5  # m within which a pillar or wall pushes
    push: float = 0.6  # strength of the push (m), over the squared distance
    gain: float = 2.0  # field: turn command per radian of heading error; plan: weight on facing


def wall_push(xy, half: float, field: Field):
    """Push from the four walls of an arena ``half`` m from the centre, each within reach."""
    gaps = jnp.stack([half - xy, half + xy])  # (2 sides, 2 axes): distance to each wall
    strength = jnp.where(gaps < field.reach, field.push / jnp.maximum(gaps, 0.05) ** 2, 0.0)
    return -strength[0] + strength[1]


def desired_direction(xy, goal, pillars, half: float, field: Field):
    """The goal's unit vector plus the pushes of the near pillars and walls."""
    to_goal = (goal - xy) / (jnp.linalg.norm(goal - xy) + 1e-6)
    away = xy - pillars
    distance = jnp.linalg.norm(away, axis=1, keepdims=True) + 1e-6
    near = distance < field.reach
    push = jnp.sum(jnp.where(near, field.push * away / distance ** 3, 0.0), axis=0)
    return to_goal + push + wall_push(xy, half, field)


def with_map(evaluation: Evaluation, rule: hl_rule.Rule, field: Field):
    """``evaluation`` whose HL steers by the field (shortest duration)."""
    task = evaluation.trainer.hierarchy.task
    half = task.config.arena / 2

    def command_of(walker):
        data, w = walker.env.data, walker.env.world
        xy, yaw = robot.trunk_xy(data), robot.trunk_yaw(data)
        wanted = desired_direction(xy, w.goal, w.geom_pos[task.pillars, :2], half, field)
        error = jnp.arctan2(wanted[1], wanted[0]) - yaw
        return rule.steer(field.gain * jnp.arctan2(jnp.sin(error), jnp.cos(error)))

    return oracle_hl.with_hl(evaluation, command_of)


@dataclasses.dataclass(frozen=True)
class Moves:
    """The LL's steady walk under each held command of the calibration grid (its second half)."""
    commands: np.ndarray  # (K, latent_dim), upright ones only
    turn: np.ndarray  # (K,) rad/s
    ahead: np.ndarray  # (K,) m/s along the heading
    left: np.ndarray  # (K,) m/s to the left


def steady_moves(evaluation: Evaluation) -> Moves:
    held = hl_rule.calibration_walks(evaluation.trainer.hierarchy, evaluation.params,
                                     evaluation.normalizer)
    upright = hl_rule.outcomes(held)[2]
    mid, seconds = held.yaw.shape[1] // 2, hl_rule.CALIBRATION_SECONDS / 2
    yaw = held.yaw[:, mid]
    step = held.xy[:, -1] - held.xy[:, mid]
    ahead = np.cos(yaw) * step[:, 0] + np.sin(yaw) * step[:, 1]
    left = -np.sin(yaw) * step[:, 0] + np.cos(yaw) * step[:, 1]
    turn = np.angle(np.exp(1j * (held.yaw[:, -1] - yaw)))
    return Moves(np.asarray(held.commands)[upright], turn[upright] / seconds,
                 ahead[upright] / seconds, left[upright] / seconds)


PILLAR_CLEARANCE = 0.45  # m from a pillar's centre where the footprint may touch it
WALL_CLEARANCE = 0.35  # m from a wall where it may (the footprint's half length)


def potential(xy, goal, pillars, half: float, field: Field):
    """Distance to the goal plus a barrier near each pillar and wall within reach."""
    gaps = jnp.concatenate([jnp.linalg.norm(pillars - xy, axis=1) - PILLAR_CLEARANCE,
                            half - jnp.abs(xy) - WALL_CLEARANCE])
    barrier = jnp.where(gaps < field.reach, field.push / jnp.maximum(gaps, 0.02), 0.0)
    return jnp.linalg.norm(goal - xy) + jnp.sum(barrier)


def with_planner(evaluation: Evaluation, moves: Moves, field: Field, horizon: float = 0.6):
    """``evaluation`` whose HL tries every move for ``horizon`` s ahead and takes the one that
    ends lowest in the potential, heading towards the goal, out of the pillars' reach."""
    task = evaluation.trainer.hierarchy.task
    half = task.config.arena / 2
    commands, turn = jnp.asarray(moves.commands), jnp.asarray(moves.turn)
    ahead, left = jnp.asarray(moves.ahead), jnp.asarray(moves.left)

    def command_of(walker):
        data, w = walker.env.data, walker.env.world
        xy, yaw = robot.trunk_xy(data), robot.trunk_yaw(data)
        pillars = w.geom_pos[task.pillars, :2]
        mid_yaw = yaw + turn * horizon / 2
        end = xy + horizon * jnp.stack([jnp.cos(mid_yaw) * ahead - jnp.sin(mid_yaw) * left,
                                        jnp.sin(mid_yaw) * ahead + jnp.cos(mid_yaw) * left], 1)
        end_yaw = yaw + turn * horizon
        to_goal = w.goal - end
        facing = (jnp.cos(end_yaw) * to_goal[:, 0] + jnp.sin(end_yaw) * to_goal[:, 1]) / (
            jnp.linalg.norm(to_goal, axis=1) + 1e-6)
        hit = jax.vmap(task.touches, (0, 0, None))(end, end_yaw, w)
        cost = (jax.vmap(potential, (0, None, None, None, None))(end, w.goal, pillars, half,
                                                                 field)
                - field.gain * horizon * facing + 100.0 * hit)
        return commands[jnp.argmin(cost)]

    return oracle_hl.with_hl(evaluation, command_of)


def steering(base: Evaluation, field: Field, plan: bool):
    """(the function that gives an evaluation its map-aware HL, what it was calibrated to)."""
    if plan:
        moves = steady_moves(base)
        return (lambda e: with_planner(e, moves, field)), {"moves": int(len(moves.commands))}
    rule = hl_rule.calibrate(base.trainer.hierarchy, base.params, base.normalizer)
    return (lambda e: with_map(e, rule, field)), {"straight": rule.straight,
                                                   "left_turn": rule.left_turn}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", nargs="?", default="maze",
                        help="a maze or goal checkpoint, or a shipped policy (default: maze)")
    parser.add_argument("--pillars", type=int, nargs="+",
                        default=[maze.MazeConfig().num_pillars])
    parser.add_argument("--episodes", type=int, default=32)
    parser.add_argument("--reach", type=float, default=Field.reach)
    parser.add_argument("--push", type=float, default=Field.push)
    parser.add_argument("--gain", type=float, default=Field.gain)
    parser.add_argument("--plan", action="store_true",
                        help="choose among the LL's grid of moves by a short lookahead")
    args = parser.parse_args(argv)
    field = Field(reach=args.reach, push=args.push, gain=args.gain)
    base = Evaluation(args.checkpoint).on("goal")
    steer, described = steering(base, field, args.plan)
    for pillars in args.pillars:
        driven = steer(base.on("goal", pillars=pillars))
        print(json.dumps({"checkpoint": args.checkpoint, "pillars": pillars, "plan": args.plan,
                          **dataclasses.asdict(field), **described,
                          **summarize("goal", driven.run(args.episodes, EVALUATION_SEED))}),
              flush=True)


if __name__ == "__main__":
    main()
