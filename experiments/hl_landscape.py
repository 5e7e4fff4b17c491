"""Can ARS climb from a fresh maze HL to one that avoids pillars? Behaviour-clone the free-space
rule of ``oracle_hl.py`` into the paper's HL network (over a checkpoint's trained LL), then score
policies on the straight line from the fresh HL (the run's seed) to the clone.

    python experiments/hl_landscape.py RUN/checkpoints/N --images 4096 --alphas 0 0.5 1

The clone is fitted with Adam (optax) to the rule's commands on depth images taken at random
poses in random maze worlds. Prints, as JSON lines: the fit (loss, distances between the fresh
HL, the checkpoint's ARS-trained HL and the clone, and the cosine between the ARS path and the
line to the clone), then the mean return on fresh worlds at each ``alpha`` of
``fresh + alpha * (clone - fresh)``. A rising line means the landscape is climbable and ARS's
problem is search (directions, samples); a flat or broken one means the design is.
"""

from __future__ import annotations

import argparse
import json
import math

import jax
import jax.numpy as jnp
import optax
from jax.flatten_util import ravel_pytree
from oracle_hl import steering

from pixels2legs.envs import robot, world
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


def random_views(task, norm, count: int, seed: int):
    """(depth images, normalized task inputs) at ``count`` random free poses of random worlds."""
    keys = jax.random.split(jax.random.key(seed), (count, 3))
    half = task.config.arena / 2 - 1.0
    base = jnp.asarray(robot.standing_qpos(task.model))

    def view(k):
        state = task.reset(k[0])
        xy = jax.random.uniform(k[1], (2,), minval=-half, maxval=half)
        yaw = jax.random.uniform(k[2], (), maxval=2 * math.pi)
        qpos = base.at[:2].set(xy).at[3:7].set(world.heading_quat(yaw))
        state = task.teleport(state, qpos)
        free = ~task.touches(xy, yaw, state.world)
        return task.depth(state), state.task_obs, free

    images, task_obs, free = jax.jit(jax.vmap(view))(keys)
    dim = task.task_obs_dim
    task_obs = (task_obs - norm.mean[:dim]) / norm.std[:dim]
    return images[free], task_obs[free]


def clone(pol, high0, images, task_obs, targets, steps: int, lr: float, batch: int = 256):
    """The HL parameters, from ``high0``, that fit ``targets`` (duration, command) by Adam on
    minibatches; returns them with the loss over all views before and after."""
    opt = optax.adam(lr)

    def loss(high, rows):
        out = jax.vmap(lambda i, t: pol.high_net.apply({"params": high}, i, t))(
            images[rows], task_obs[rows])
        return jnp.mean((out - targets[rows]) ** 2)

    @jax.jit
    def update(high, opt_state, key):
        rows = jax.random.randint(key, (batch,), 0, len(images))
        grad = jax.grad(loss)(high, rows)
        updates, opt_state = opt.update(grad, opt_state, high)
        return optax.apply_updates(high, updates), opt_state

    high, opt_state = high0, opt.init(high0)
    for key in jax.random.split(jax.random.key(1), steps):
        high, opt_state = update(high, opt_state, key)
    every = jnp.arange(len(images))
    return high, float(jax.jit(loss)(high, every)), float(jax.jit(loss)(high0, every))


def distances(fresh, trained, cloned) -> dict:
    """Norms of the ARS path and of the line to the clone, and their cosine."""
    f, t, c = (ravel_pytree(x)[0] for x in (fresh, trained, cloned))
    path, line = t - f, c - f
    cosine = jnp.dot(path, line) / (jnp.linalg.norm(path) * jnp.linalg.norm(line))
    return {"ars_path_norm": float(jnp.linalg.norm(path)),
            "clone_line_norm": float(jnp.linalg.norm(line)), "cosine": float(cosine)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a maze checkpoint with a 2-D latent, world frame")
    parser.add_argument("--images", type=int, default=4096)
    parser.add_argument("--steps", type=int, default=2000, help="Adam steps of the fit")
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--gain", type=float, default=4.0)
    parser.add_argument("--straight", type=float, default=0.4)
    parser.add_argument("--alphas", type=float, nargs="+", default=[0.0, 0.25, 0.5, 0.75, 1.0])
    parser.add_argument("--episodes", type=int, default=32)
    parser.add_argument("--max-steps", type=int, default=None, help="LL steps per episode")
    args = parser.parse_args(argv)
    evaluation = Evaluation(args.checkpoint).on(max_steps=args.max_steps)
    task, pol = evaluation.trainer.task, evaluation.trainer.policy
    images, task_obs = random_views(task, evaluation.normalizer, args.images, seed=7)
    command = jax.vmap(lambda i: steering(i, args.straight, args.gain, 0.0))(images)
    targets = jnp.concatenate([-jnp.ones((len(images), 1)), command], axis=1)
    fresh = pol.init(jax.random.key(evaluation.config.seed))["high"]
    cloned, fit, start = clone(pol, fresh, images, task_obs, targets, args.steps, args.lr)
    print(json.dumps({"views": len(images), "loss_fresh": start, "loss_clone": fit,
                      **distances(fresh, evaluation.params["high"], cloned)}), flush=True)
    for alpha in args.alphas:
        high = jax.tree.map(lambda a, b: a + alpha * (b - a), fresh, cloned)
        evaluation.params = {**evaluation.params, "high": high}
        episodes = evaluation.run(args.episodes, EVALUATION_SEED)
        print(json.dumps({"alpha": alpha, **summarize(task, episodes)}), flush=True)


if __name__ == "__main__":
    main()
