"""How much the pillar maze asks of the steering: straight paths in fresh worlds, no robot.

For each of ``--worlds`` fresh maze worlds (the tasks' own sampler and collision test, the
robot's footprint slid along straight lines from the start, every ``STEP`` m): how far the start
heading is free of pillars and walls; whether any of ``HEADINGS`` headings is free for
``--reach`` m (maze traversal's threshold, a mean return of 5.0, is 5 m from the start); and
whether the straight line to the goal is free (goal finding). No physics and no training.

    python experiments/free_paths.py [--worlds 256] [--reach 5.0] [--small]

Writes ``free_paths.csv``, ``free_paths.md`` and ``meta.json`` into
``experiments/results/free_paths/``.
"""

import types

import jax
import jax.numpy as jnp
import numpy as np
from common import Experiment, parser

from pixels2legs.apps import evaluate
from pixels2legs.envs import robot, tasks

STEP = 0.05  # m between the footprint's positions along a line
HEADINGS = 72  # directions tried from the start, 5 degrees apart


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--worlds", type=int, default=256)
    p.add_argument("--reach", type=float, default=5.0, help="m from the start")
    args = p.parse_args()
    exp = Experiment("free_paths", args)
    worlds = 4 if args.small else args.worlds
    free = measure(worlds)
    ahead = free["start_heading_m"]
    rows = [{"worlds": worlds,
             "start_heading_free_median_m": round(float(np.median(ahead)), 2),
             "start_heading_free_mean_m": round(float(np.mean(ahead)), 2),
             f"start_heading_free_{args.reach:g}m": round(float(np.mean(ahead >= args.reach)), 3),
             f"some_heading_free_{args.reach:g}m":
                 round(float(np.mean(free["best_heading_m"] >= args.reach)), 3),
             "goal_line_free": round(float(np.mean(free["goal_line_free"])), 3)}]
    exp.table("free_paths", rows)
    exp.finish({"rows": rows, "step_m": STEP, "headings": HEADINGS})


def measure(worlds: int) -> dict[str, np.ndarray]:
    """Per world: the free length of the start heading and of the best heading, and whether the
    line to the goal is free."""
    goal = tasks.make("goal")  # the maze with a corner goal: the same pillars
    far = goal.config.arena * 0.75
    distances = jnp.arange(0.0, far, STEP)

    def free_length(w, yaw):
        points = distances[:, None] * jnp.stack([jnp.cos(yaw), jnp.sin(yaw)])
        hit = jax.vmap(goal.touches, (0, None, None))(points, yaw, w)
        return jnp.where(jnp.any(hit), distances[jnp.argmax(hit)], far)

    def one(key):
        w, qpos = goal.sample_world(key)
        start_yaw = robot.trunk_yaw(types.SimpleNamespace(qpos=qpos))
        yaws = jnp.arange(HEADINGS) * (2 * jnp.pi / HEADINGS)
        to_goal = jnp.arctan2(w.goal[1], w.goal[0])
        goal_needs = jnp.linalg.norm(w.goal) - goal.config.goal_radius
        return {"start_heading_m": free_length(w, start_yaw),
                "best_heading_m": jnp.max(jax.vmap(free_length, (None, 0))(w, yaws)),
                "goal_line_free": free_length(w, to_goal) >= goal_needs}

    keys = jax.random.split(jax.random.key(evaluate.EVALUATION_SEED), worlds)
    return jax.device_get(jax.jit(lambda k: jax.lax.map(one, k, batch_size=8))(keys))


if __name__ == "__main__":
    main()
