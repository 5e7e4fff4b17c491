"""How much of ARS's step is signal at a given start? The return difference of each antithetic
pair, measured on many independent worlds.

    python experiments/ars_signal.py RUN/checkpoints/N --directions 32 --worlds 16

Draws ``--directions`` directions at the checkpoint's own noise (``--noise`` sets another; the
per-level noise scale stays the run's) and plays each pair theta +- nu delta on the same
``--worlds`` worlds, the centre theta too.
The difference d = r+ - r- on one world is signal (what the direction does on average over
worlds) plus noise (what the world does). An analysis of variance over the worlds gives
``signal_share``, the share of one world's d that is signal, with a bootstrap interval over
directions.

From it, ``gradient_cosine`` predicts how well the V2-t estimate (1/N) sum d_k delta_k points
along the true gradient, for N directions of E episodes each, over P trainable coordinates:
cos^2 = N rho_E / (N rho_E + P), rho_E = E rho / (1 + (E - 1) rho). The model leaves out the
top-b selection. Prints one JSON line.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import jax
import jax.numpy as jnp
import numpy as np

from pixels2legs.envs.world import Reason
from pixels2legs.learn import ars, checkpoints
from pixels2legs.learn.trainer import Trainer, TrainConfig

# (directions, episodes per direction) at which the cosine is predicted: the CPU runs' 32 x 1 and
# 128 x 1, a GPU's 1024 x 1, and the default config's 1024 x 3
POPULATIONS = ((32, 1), (128, 1), (1024, 1), (1024, 3))


def pairs_on_worlds(checkpoint: str, directions: int, worlds: int, seed: int,
                    noise: float | None = None):
    """(returns (2N + 1, W): the + rows, the - rows, then the centre; successes alike; the number
    of trainable coordinates weighted by their noise scale squared; nu). ``noise``: nu (None:
    the run's own)."""
    run_dir, iteration = checkpoints.run_dir_of(checkpoint)
    own = TrainConfig.from_dict(checkpoints.load_config_dict(run_dir))
    config = dataclasses.replace(own, ars=dataclasses.replace(
        own.ars, directions=directions, top=directions, episodes=1,
        noise=own.ars.noise if noise is None else noise))
    trainer = Trainer(config)
    tree = checkpoints.restore(run_dir, iteration)
    checkpoints.check_params(tree["params"], trainer.template, checkpoint)
    state = checkpoints.state_from_tree(tree, trainer.ravel, config.max_steps, trainer.strategy)
    state = state.replace(key=jax.random.key_data(jax.random.key(seed)))
    population, _, _ = trainer.strategy.ask(state)
    population = jnp.concatenate([population, state.theta[None]])
    keys = jnp.repeat(jax.random.split(jax.random.key(seed + 1), (1, worlds)),
                      population.shape[0], axis=0)
    episodes = trainer.episodes(jax.vmap(trainer.unravel)(population),
                                ars.normalizer(state.obs), keys, False)
    weight = jnp.sum(jnp.where(state.trainable, state.noise_scale ** 2, 0.0))
    return (np.asarray(episodes.returns), np.asarray(episodes.reason) == int(Reason.GOAL),
            float(weight), config.ars.noise)


def signal_share(d: np.ndarray) -> float:
    """The share of one world's difference that is signal, from d (N directions, W worlds)."""
    within = d.var(axis=1, ddof=1).mean()
    signal = d.mean(axis=1).var(ddof=1) - within / d.shape[1]
    return float(signal / (signal + within))


def bootstrap(d: np.ndarray, draws: int = 2000, seed: int = 0) -> tuple[float, float]:
    """The 5th and 95th percentiles of ``signal_share`` over directions drawn with replacement."""
    rng = np.random.default_rng(seed)
    shares = [signal_share(d[rng.integers(0, len(d), len(d))]) for _ in range(draws)]
    return tuple(float(p) for p in np.percentile(shares, [5, 95]))


def gradient_cosine(share: float, directions: int, episodes: int, coordinates: float) -> float:
    """The predicted cosine between the V2-t estimate and the gradient (0 for no signal)."""
    if share <= 0:
        return 0.0
    per_direction = episodes * share / (1 + (episodes - 1) * share)
    return math.sqrt(directions * per_direction / (directions * per_direction + coordinates))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a checkpoint of a run (its task, noise and world)")
    parser.add_argument("--directions", type=int, default=32)
    parser.add_argument("--worlds", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", type=float, default=None,
                        help="nu of the directions (default: the run's own)")
    args = parser.parse_args(argv)
    returns, success, coordinates, noise = pairs_on_worlds(
        args.checkpoint, args.directions, args.worlds, args.seed, args.noise)
    n = args.directions
    d = returns[:n] - returns[n:2 * n]
    share = signal_share(d)
    print(json.dumps({
        "checkpoint": args.checkpoint, "directions": n, "worlds": args.worlds,
        "noise": noise,
        "signal_share": share, "signal_share_90": bootstrap(d),
        "pair_difference_std": float(d.std()), "coordinates": coordinates,
        "centre_return": float(returns[-1].mean()), "centre_success": float(success[-1].mean()),
        "perturbed_return": float(returns[:-1].mean()),
        "perturbed_success": float(success[:-1].mean()),
        "gradient_cosine": {f"{dirs}x{eps}": gradient_cosine(share, dirs, eps, coordinates)
                            for dirs, eps in POPULATIONS}}), flush=True)


if __name__ == "__main__":
    main()
