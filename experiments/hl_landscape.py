"""Can ARS climb from a fresh maze HL to one that avoids pillars? Behaviour-clone the free-space
rule of ``oracle_hl.py`` into the paper's HL network (over a checkpoint's trained LL), then score
policies on the straight line from the fresh HL (the run's seed) to the clone.

    python experiments/hl_landscape.py RUN/checkpoints/N --images 4096 --alphas 0 0.5 1

The clone is fitted by ``pixels2legs.learn.hl_rule`` (Adam on the rule's commands at random
free poses of random maze worlds) with the task inputs normalized by the checkpoint's
statistics; the rule's straight command is ``(0, --straight)``. The results in
``experiments/results/solve/maze-landscape/`` were measured at commit ce3b706, before the rule
moved into the package and its turn clip changed.

Prints, as JSON lines: the fit (loss, distances between the fresh HL, the checkpoint's
ARS-trained HL and the clone, and the cosine between the ARS path and the line to the clone),
then the mean return on fresh worlds at each ``alpha`` of ``fresh + alpha * (clone - fresh)``.
A rising line means the landscape is climbable and ARS's problem is search (directions,
samples); a flat or broken one means the design is.
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
from jax.flatten_util import ravel_pytree

from pixels2legs.learn import hl_rule
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize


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
    views = hl_rule.random_views(task, args.images, seed=7)
    dim = task.task_obs_dim
    norm = evaluation.normalizer
    task_obs = (views.task_obs - norm.mean[:dim]) / norm.std[:dim]
    rule = hl_rule.Rule(straight=(0.0, args.straight), left_turn=(0.0, 1.0), gain=args.gain)
    fresh = pol.init(jax.random.key(evaluation.config.seed))["high"]
    cloned, start, fit = hl_rule.clone(pol.high_net, fresh, views.images, task_obs,
                                       hl_rule.targets(rule, views), args.steps, args.lr, seed=1)
    print(json.dumps({"views": len(views.images), "loss_fresh": start, "loss_clone": fit,
                      **distances(fresh, evaluation.params["high"], cloned)}), flush=True)
    for alpha in args.alphas:
        high = jax.tree.map(lambda a, b: a + alpha * (b - a), fresh, cloned)
        evaluation.params = {**evaluation.params, "high": high}
        episodes = evaluation.run(args.episodes, EVALUATION_SEED)
        print(json.dumps({"alpha": alpha, **summarize(task, episodes)}), flush=True)


if __name__ == "__main__":
    main()
