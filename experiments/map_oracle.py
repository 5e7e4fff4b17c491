"""Is goal finding among the pillars possible with a given LL, for an HL that knows the map?

    python experiments/map_oracle.py CHECKPOINT --pillars 40 20 10 --episodes 32 [--plan [geodesic]]

An HL that is told where every pillar is steers the checkpoint's LL by a potential field: the
unit vector to the goal plus a push away from each pillar within ``--reach`` m (``--push`` over
the squared distance) and from the walls; the LL gets ``straight + clip(gain * heading error)
* left_turn`` (the rule of ``hl_rule.calibrate`` for that LL) every 50 LL steps. With
``--plan`` it tries each of the LL's upright moves of the calibration grid 0.6 s ahead instead
and takes the one that ends clear of the footprint check and lowest in a cost: a local
potential, facing the goal (``lookahead``), or the shortest distance to the goal around the
pillars on a 0.2 m grid, also read 0.5 m further along the heading (``geodesic``: no dead
ends). No camera, no learning: where this HL fails, an HL that reads the depth image will
hardly succeed, and the limit is the LL's turning against the pillars' density, not avoidance
from pixels. ``--rate R`` moves a planner's command at most R per decision towards the chosen
move's, instead of jumping to it. Prints one JSON line per pillar count
(``pixels2legs.learn.evaluation.summarize``).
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
from pixels2legs.learn import hl_rule, rollout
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
    return moves_of(hl_rule.calibration_walks(evaluation.trainer.hierarchy, evaluation.params,
                                              evaluation.normalizer))


def moves_of(held) -> Moves:
    """The upright walks of ``held`` (``walks.LatentWalks``) over their second half: by then the
    start from standing is over."""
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


def move_ends(xy, yaw, moves: Moves, horizon: float):
    """Where each move of ``moves`` ends after ``horizon`` s from ``xy``, and facing where."""
    turn, ahead, left = (jnp.asarray(a) for a in (moves.turn, moves.ahead, moves.left))
    mid_yaw = yaw + turn * horizon / 2
    end = xy + horizon * jnp.stack([jnp.cos(mid_yaw) * ahead - jnp.sin(mid_yaw) * left,
                                    jnp.sin(mid_yaw) * ahead + jnp.cos(mid_yaw) * left], 1)
    return end, yaw + turn * horizon


def with_planner(evaluation: Evaluation, moves: Moves, field: Field, horizon: float = 0.6,
                 duration: float = -1.0, rate: float | None = None):
    """``evaluation`` whose HL tries every move for ``horizon`` s ahead and takes the one that
    ends lowest in the potential, heading towards the goal, out of the pillars' reach."""
    task = evaluation.trainer.hierarchy.task
    half = task.config.arena / 2

    def cost_of(end, end_yaw, w):
        to_goal = w.goal - end
        facing = (jnp.cos(end_yaw) * to_goal[:, 0] + jnp.sin(end_yaw) * to_goal[:, 1]) / (
            jnp.linalg.norm(to_goal, axis=1) + 1e-6)
        pillars = w.geom_pos[task.pillars, :2]
        return (jax.vmap(potential, (0, None, None, None, None))(end, w.goal, pillars, half,
                                                                 field)
                - field.gain * horizon * facing)

    return with_move_choice(evaluation, moves, cost_of, horizon, duration, rate)


def with_move_choice(evaluation: Evaluation, moves: Moves, cost_of, horizon: float,
                     duration: float = -1.0, rate: float | None = None):
    """``evaluation`` whose HL takes the move whose end ``cost_of(end, end_yaw, world)`` rates
    lowest among those whose end is clear of the footprint check, and holds it for
    ``duration`` (the HL's output in [-1, 1]; the shortest, 0.1 s, by default); with ``rate``,
    the command moves towards that move's at most ``rate`` a decision (``oracle_hl.with_hl``)."""
    task = evaluation.trainer.hierarchy.task
    commands = jnp.asarray(moves.commands)

    def command_of(walker):
        data, w = walker.env.data, walker.env.world
        end, end_yaw = move_ends(robot.trunk_xy(data), robot.trunk_yaw(data), moves, horizon)
        hit = jax.vmap(task.touches, (0, 0, None))(end, end_yaw, w)
        return commands[jnp.argmin(cost_of(end, end_yaw, w) + 100.0 * hit)]

    return oracle_hl.with_hl(evaluation, command_of, duration, rate)


PLANS = ("lookahead", "geodesic")
CELL = 0.2  # m, side of a cell of the geodesic map
FAR = 1e3  # m, the geodesic distance of a blocked or unreached cell


def blocked_cells(pillars, half: float, pillar_half: float, cells: int,
                  clearance: float = PILLAR_CLEARANCE, cell: float = CELL):
    """(cells, cells) bool: cells of side ``cell`` whose centre is within ``clearance`` of a
    pillar's square (beyond its side), or WALL_CLEARANCE of a wall; and the cells' centres."""
    centres = (jnp.arange(cells) + 0.5) * cell - half
    grid = jnp.stack(jnp.meshgrid(centres, centres, indexing="ij"), -1)  # (cells, cells, 2)
    chebyshev = jnp.max(jnp.abs(grid[:, :, None] - pillars), -1)  # (cells, cells, pillars)
    near_pillar = jnp.any(chebyshev < pillar_half + clearance, -1)
    near_wall = jnp.max(jnp.abs(grid), -1) > half - WALL_CLEARANCE
    return near_pillar | near_wall, grid


def geodesic_map(goal, pillars, half: float, pillar_half: float, goal_radius: float,
                 clearance: float = PILLAR_CLEARANCE):
    """(cells, cells) shortest distance to the goal around the blocked cells (``clearance``
    beyond each pillar's side), by relaxing each cell over its 8 neighbours until every free
    cell of the arena is reached."""
    cells = int(round(2 * half / CELL))
    blocked, grid = blocked_cells(pillars, half, pillar_half, cells, clearance)
    to_goal = jnp.linalg.norm(grid - goal, axis=-1)
    start = jnp.where(to_goal < goal_radius, to_goal, FAR)
    shifts = [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)]

    def relax(_, distance):
        padded = jnp.pad(distance, 1, constant_values=FAR)
        through = [padded[1 + i:1 + i + cells, 1 + j:1 + j + cells] + CELL * np.hypot(i, j)
                   for i, j in shifts]
        best = jnp.minimum(distance, jnp.min(jnp.stack(through), 0))
        return jnp.where(blocked, FAR, best)

    return jax.lax.fori_loop(0, 3 * cells, relax, start)


def distance_at(distance, xy, half: float):
    """The geodesic map at each point ``xy`` (N, 2), interpolated between the four nearest cell
    centres (a cell's own value would tie the moves that end in it)."""
    cells = distance.shape[0]
    position = jnp.clip((xy + half) / CELL - 0.5, 0.0, cells - 1.0)
    low = jnp.clip(jnp.floor(position).astype(jnp.int32), 0, cells - 2)
    fraction = position - low
    i, j, fi, fj = low[:, 0], low[:, 1], fraction[:, 0], fraction[:, 1]
    return ((1 - fi) * (1 - fj) * distance[i, j] + fi * (1 - fj) * distance[i + 1, j]
            + (1 - fi) * fj * distance[i, j + 1] + fi * fj * distance[i + 1, j + 1])


def with_geodesic(evaluation: Evaluation, moves: Moves, horizon: float = 0.6,
                  probe: float = 0.5, duration: float = -1.0, rate: float | None = None):
    """``evaluation`` whose HL takes the move ending lowest on the geodesic map to the goal,
    weighing in the map a ``probe`` m further along the heading (to face down the path)."""
    task = evaluation.trainer.hierarchy.task
    config = task.config
    half = config.arena / 2

    def cost_of(end, end_yaw, w):
        distance = geodesic_map(w.goal, w.geom_pos[task.pillars, :2], half,
                                config.pillar_size / 2, config.goal_radius)
        ahead = end + probe * jnp.stack([jnp.cos(end_yaw), jnp.sin(end_yaw)], 1)
        return distance_at(distance, end, half) + 0.5 * distance_at(distance, ahead, half)

    return with_move_choice(evaluation, moves, cost_of, horizon, duration, rate)


def hl_output(hold: float, dt: float) -> float:
    """The HL's duration output in [-1, 1] that holds a command ``hold`` s (0.1 to 0.6) of LL
    steps of ``dt`` s."""
    span = rollout.MAX_DURATION - rollout.MIN_DURATION
    steps = hold / dt
    return float(np.clip(2 * (steps - rollout.MIN_DURATION) / span - 1, -1.0, 1.0))


SHORTEST_HOLD = 0.1  # s: the HL's shortest duration, what a planner holds unless told


def steering(base: Evaluation, field: Field, plan: str | None, hold: float = SHORTEST_HOLD,
             rate: float | None = None):
    """(the function that gives an evaluation its map-aware HL, what it was calibrated to);
    a planner holds each chosen move ``hold`` s and, with ``rate``, moves its command at most
    that much a decision."""
    if plan:
        if hold != SHORTEST_HOLD and not base.trainer.hierarchy.schedule.variable:
            raise SystemExit(f"--hold {hold}: {base.run_dir} has a fixed HL period, which "
                             "holds every command alike; give a variable-period checkpoint")
        moves, duration = steady_moves(base), hl_output(hold, base.trainer.hierarchy.dt)

        def drive(e):
            if plan == "geodesic":
                return with_geodesic(e, moves, duration=duration, rate=rate)
            return with_planner(e, moves, field, duration=duration, rate=rate)

        return drive, {"moves": int(len(moves.commands)), "hold": hold, "rate": rate}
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
    parser.add_argument("--plan", nargs="?", const="lookahead", choices=PLANS,
                        help="choose among the LL's grid of moves 0.6 s ahead, by the local "
                             "potential (lookahead, the default) or the geodesic map")
    parser.add_argument("--hold", type=float, default=SHORTEST_HOLD,
                        help="seconds a planner holds each move (0.1 to 0.6; default 0.1)")
    parser.add_argument("--rate", type=float, default=None,
                        help="a planner's command moves at most this much per decision "
                             "(default: jumps to the chosen move)")
    args = parser.parse_args(argv)
    if args.rate is not None and (args.rate <= 0 or not args.plan):
        raise SystemExit(f"--rate {args.rate}: give a positive rate, with --plan")
    field = Field(reach=args.reach, push=args.push, gain=args.gain)
    base = Evaluation(args.checkpoint).on("goal")
    steer, described = steering(base, field, args.plan, args.hold, args.rate)
    for pillars in args.pillars:
        driven = steer(base.on("goal", pillars=pillars))
        print(json.dumps({"checkpoint": args.checkpoint, "pillars": pillars, "plan": args.plan,
                          **dataclasses.asdict(field), **described,
                          **summarize("goal", driven.run(args.episodes, EVALUATION_SEED))}),
              flush=True)


if __name__ == "__main__":
    main()
