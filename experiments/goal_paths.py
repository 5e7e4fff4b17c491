"""How far goal finding makes the robot walk, and how fast it must walk to arrive in time.

    python experiments/goal_paths.py [--pillars 0 10 20 40] [--clearance 0.25 0.45]
        [--episodes 256] [--speeds 0.6 0.7 0.75 0.8 1.0]

No robot and no policy: on the evaluation worlds (``EVALUATION_SEED``, as ``evaluate`` draws
them) it measures the shortest walk from the start to the goal's disc around the pillars, on
``map_oracle``'s geodesic grid with each pillar's square grown by ``--clearance`` m for the
trunk's centre (0.45 is the map planner's; 0.25 is the footprint's half width plus 5 cm). It
prints one JSON line per pillar count and clearance: the walk's median and 90th percentile (m),
and the share of worlds whose walk fits the 12 s episode at each of ``--speeds`` (m/s), with no
time to turn. What is left over is all the time the robot has to turn and to slow down.

``--turn-radius R ...`` adds the walk of a robot that cannot turn tighter than R m, from the
start's own heading (``turning_walks``): a lattice of 0.1 m cells and 64 headings whose moves
are 0.4 m straight or an arc of radius R turning about 0.4 m's worth, each costing the distance
it moves (at least its arc). Its coarse headings overstate walks: 8.39 m (median) in the open
arena at 0.3 m, where the exact straight walk is 7.28 m.
"""

from __future__ import annotations

import argparse
import json
import math
import types

import jax
import jax.numpy as jnp
import numpy as np

import map_oracle
from pixels2legs.envs import robot, tasks
from pixels2legs.learn.evaluation import EVALUATION_SEED


def evaluation_worlds(pillars: int, episodes: int):
    """(the goal task among ``pillars``, its ``episodes`` evaluation worlds, their start
    headings), drawn as ``evaluate`` draws them."""
    task = tasks.make("goal", num_pillars=pillars)
    keys = jax.random.split(jax.random.key(EVALUATION_SEED), episodes)
    worlds, qpos = jax.vmap(task.sample_world)(keys)
    return task, worlds, np.asarray(robot.trunk_yaw(types.SimpleNamespace(qpos=qpos)))


def shortest_walks(pillars: int, episodes: int, clearances) -> np.ndarray:
    """(clearances, episodes) metres from the start to the goal's disc, around the pillars
    with each of ``clearances``; the worlds are drawn and the walk compiled once for all."""
    task, worlds, _ = evaluation_worlds(pillars, episodes)
    config, half = task.config, task.config.arena / 2
    start = jnp.zeros((1, 2))  # the robot starts in the arena's middle

    def walk(goal, centres, clearance):
        distance = map_oracle.geodesic_map(goal, centres, half, config.pillar_size / 2,
                                           config.goal_radius, clearance)
        return map_oracle.distance_at(distance, start, half)[0]

    walks = jax.jit(jax.vmap(walk, (0, 0, None)))
    centres = worlds.geom_pos[:, task.pillars, :2]
    to_centre = [walks(worlds.goal, centres, jnp.float32(c)) for c in clearances]
    return np.asarray(to_centre) - config.goal_radius


LATTICE_CELL = 0.1  # m
LATTICE_HEADINGS = 64
LATTICE_MOVE = 0.4  # m, about what each move of the turning lattice covers
LATTICE_SWEEPS = 400  # relaxations of the lattice: more than the moves of any walk


def lattice_moves(radius: float):
    """The turning lattice's three moves (heading bins turned, cost per heading, cell shifts
    per heading): straight, and left and right arcs of ``radius`` m."""
    bin_angle = 2 * math.pi / LATTICE_HEADINGS
    bins = max(1, round(LATTICE_MOVE / (radius * bin_angle)))
    moves = []
    for turned in (-bins, 0, bins):
        arc = LATTICE_MOVE if turned == 0 else radius * abs(turned) * bin_angle
        chord = arc if turned == 0 else 2 * radius * math.sin(abs(turned) * bin_angle / 2)
        mid = bin_angle * (np.arange(LATTICE_HEADINGS) + turned / 2)
        di = np.round(chord * np.cos(mid) / LATTICE_CELL).astype(int)
        dj = np.round(chord * np.sin(mid) / LATTICE_CELL).astype(int)
        cost = np.maximum(LATTICE_CELL * np.hypot(di, dj), 0.0 if turned == 0 else arc)
        moves.append((turned, jnp.asarray(cost)[:, None, None], di, dj))
    return moves


def turning_walk(goal, pillars, yaw, half: float, pillar_half: float, goal_radius: float,
                 clearance: float, radius: float):
    """Metres from the arena's middle, facing ``yaw``, into the goal's disc for a robot that
    turns no tighter than ``radius``: the lattice's cost to go, relaxed ``LATTICE_SWEEPS`` times
    over its moves, with cells within ``clearance`` of a pillar's side (or a wall's
    ``map_oracle.WALL_CLEARANCE``) blocked where a move ends (not along it)."""
    cells = int(round(2 * half / LATTICE_CELL))
    blocked, grid = map_oracle.blocked_cells(pillars, half, pillar_half, cells, clearance,
                                             LATTICE_CELL)
    at_goal = (jnp.linalg.norm(grid - goal, axis=-1) < goal_radius)[None]
    moves = lattice_moves(radius)
    pad = 1 + max(int(np.abs(shift).max()) for _, _, di, dj in moves for shift in (di, dj))

    def relax(_, to_go):
        padded = jnp.pad(to_go, ((0, 0), (pad, pad), (pad, pad)), constant_values=map_oracle.FAR)
        best = to_go
        for turned, cost, di, dj in moves:
            after = jnp.roll(padded, -turned, axis=0)  # heading h moves on at h + turned
            shifted = jnp.stack([after[h, pad + di[h]:pad + di[h] + cells,
                                       pad + dj[h]:pad + dj[h] + cells]
                                 for h in range(LATTICE_HEADINGS)])
            best = jnp.minimum(best, shifted + cost)
        return jnp.where(blocked[None], map_oracle.FAR, jnp.where(at_goal, 0.0, best))

    start = jnp.where(at_goal, 0.0, map_oracle.FAR).repeat(LATTICE_HEADINGS, 0)
    to_go = jax.lax.fori_loop(0, LATTICE_SWEEPS, relax, start)
    heading = jnp.round(jnp.mod(yaw, 2 * math.pi) * LATTICE_HEADINGS / (2 * math.pi))
    mid = cells // 2  # the four cells round the arena's middle
    return jnp.min(to_go[heading.astype(jnp.int32) % LATTICE_HEADINGS, mid - 1:mid + 1,
                         mid - 1:mid + 1])


def turning_walks(pillars: int, episodes: int, clearance: float, radius: float) -> np.ndarray:
    """(episodes,) ``turning_walk`` on the evaluation worlds, each from its start's heading."""
    task, worlds, yaws = evaluation_worlds(pillars, episodes)
    config = task.config
    centres = worlds.geom_pos[:, task.pillars, :2]
    walk = jax.jit(lambda goal, p, yaw: turning_walk(
        goal, p, yaw, config.arena / 2, config.pillar_size / 2, config.goal_radius, clearance,
        radius))
    return np.array([float(walk(worlds.goal[i], centres[i], yaws[i]))
                     for i in range(episodes)])


def summary(walk: np.ndarray, seconds: float, speeds) -> dict:
    return {"walk_m_median": round(float(np.median(walk)), 2),
            "walk_m_p90": round(float(np.percentile(walk, 90)), 2),
            **{f"fits_at_{v:g}_m_per_s": round(float(np.mean(walk <= v * seconds)), 3)
               for v in speeds}}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pillars", type=int, nargs="+", default=[0, 10, 20, 40])
    parser.add_argument("--clearance", type=float, nargs="+",
                        default=[0.25, map_oracle.PILLAR_CLEARANCE])
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--speeds", type=float, nargs="+", default=[0.6, 0.7, 0.75, 0.8, 1.0])
    parser.add_argument("--turn-radius", type=float, nargs="*", default=[],
                        help="also the walks that turn no tighter than these radii (m)")
    args = parser.parse_args(argv)
    task = tasks.make("goal")
    seconds = task.config.max_steps * float(task.model.opt.timestep)
    for pillars in args.pillars:
        walks = shortest_walks(pillars, args.episodes, args.clearance)
        for clearance, walk in zip(args.clearance, walks):
            print(json.dumps({"pillars": pillars, "clearance": clearance,
                              "episodes": args.episodes, "seconds": seconds,
                              **summary(walk, seconds, args.speeds)}), flush=True)
            for radius in args.turn_radius:
                walk = turning_walks(pillars, args.episodes, clearance, radius)
                print(json.dumps({"pillars": pillars, "clearance": clearance,
                                  "turn_radius": radius, "episodes": args.episodes,
                                  "seconds": seconds, **summary(walk, seconds, args.speeds)}),
                      flush=True)


if __name__ == "__main__":
    main()
