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
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
import numpy as np

import map_oracle
from pixels2legs.envs import tasks
from pixels2legs.learn.evaluation import EVALUATION_SEED


def shortest_walks(pillars: int, episodes: int, clearances) -> np.ndarray:
    """(clearances, episodes) metres from the start to the goal's disc, around the pillars
    with each of ``clearances``; the worlds are drawn and the walk compiled once for all."""
    task = tasks.make("goal", num_pillars=pillars)
    config, half = task.config, task.config.arena / 2
    keys = jax.random.split(jax.random.key(EVALUATION_SEED), episodes)
    worlds = jax.vmap(lambda key: task.sample_world(key)[0])(keys)
    start = jnp.zeros((1, 2))  # the robot starts in the arena's middle

    def walk(goal, centres, clearance):
        distance = map_oracle.geodesic_map(goal, centres, half, config.pillar_size / 2,
                                           config.goal_radius, clearance)
        return map_oracle.distance_at(distance, start, half)[0]

    walks = jax.jit(jax.vmap(walk, (0, 0, None)))
    centres = worlds.geom_pos[:, task.pillars, :2]
    to_centre = [walks(worlds.goal, centres, jnp.float32(c)) for c in clearances]
    return np.asarray(to_centre) - config.goal_radius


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
    args = parser.parse_args(argv)
    task = tasks.make("goal")
    seconds = task.config.max_steps * float(task.model.opt.timestep)
    for pillars in args.pillars:
        walks = shortest_walks(pillars, args.episodes, args.clearance)
        for clearance, walk in zip(args.clearance, walks):
            print(json.dumps({"pillars": pillars, "clearance": clearance,
                              "episodes": args.episodes, "seconds": seconds,
                              **summary(walk, seconds, args.speeds)}), flush=True)


if __name__ == "__main__":
    main()
