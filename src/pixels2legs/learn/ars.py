"""Augmented Random Search, variant V2-t (Mania, Guy and Recht 2018), as pure init / ask / tell.

Per iteration: ``ask`` draws N directions delta_k ~ N(0, I) (zero on frozen coordinates) and
returns the antithetic population theta + nu delta_k (rows 0..N-1) and theta - nu delta_k (rows
N..2N-1); the caller scores every row; ``tell`` keeps the b directions with the largest
max(r+, r-), and steps theta <- theta + alpha / (b sigma_R) sum_k (r+_k - r-_k) delta_k, with
sigma_R the std of those 2b returns. ARS maximizes. ``ARSConfig(optimizer="adam")`` (an option,
not the paper's) instead steps alpha times Adam's direction (optax's ``scale_by_adam``) for the
same gradient estimate, with Adam's moments kept in the state.

Observation normalization (the "V2"): ``RunningStats`` holds the count, mean and sum of squared
deviations of every observation seen in training; the policy sees (x - mean) / std with the
statistics frozen for a whole iteration, and ``merge`` folds the iteration's sums in after it.
The sums come from the rollout's own accumulators (count, sum, sum of squares per env) rather
than from a batch of stored observations, which is why brax's ``running_statistics`` (which
takes the batch) is not used: an episode keeps no per-step history.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import optax
from flax import struct

MIN_STD = 1e-2  # observation std floor: constant inputs pass through unscaled, not amplified
OPTIMIZERS = ("ars", "adam")  # the V2-t step itself, or Adam (optax) on its gradient estimate


@dataclasses.dataclass(frozen=True)
class ARSConfig:
    directions: int = 1024  # N
    top: int = 512  # b, the directions kept
    step_size: float = 0.02  # alpha
    noise: float = 0.02  # nu
    episodes: int = 3  # per perturbation; the + and - twins share their worlds
    optimizer: str = "ars"  # one of OPTIMIZERS; with "adam" the step size is Adam's

    def __post_init__(self):
        if self.optimizer not in OPTIMIZERS:
            raise ValueError(f"unknown optimizer {self.optimizer!r}; choose one of "
                             f"{', '.join(OPTIMIZERS)}")
        if self.directions < 1 or self.episodes < 1:
            raise ValueError("ARS needs at least one direction and one episode per direction")
        if not 1 <= self.top <= self.directions:
            raise ValueError(f"ARS top {self.top} must lie in [1, directions={self.directions}]")
        if not (0 < self.step_size < float("inf") and 0 < self.noise < float("inf")):
            raise ValueError(f"ARS step size {self.step_size} and noise {self.noise} must be "
                             "positive and finite")

    @property
    def population(self) -> int:
        """Perturbed policies per iteration (both signs)."""
        return 2 * self.directions

    @property
    def rates(self) -> Rates:
        return Rates(step_size=jnp.float32(self.step_size), noise=jnp.float32(self.noise))


@struct.dataclass
class Rates:
    """The ARS numbers that shape no array: one sweep program vmaps them over its members."""

    step_size: jax.Array  # alpha
    noise: jax.Array  # nu


@struct.dataclass
class RunningStats:
    count: jax.Array  # (dim,) observations seen (per input: frozen inputs stop counting)
    mean: jax.Array  # (dim,)
    m2: jax.Array  # (dim,) sum of squared deviations from the mean


@struct.dataclass
class ObservationSums:
    """What a rollout accumulates: counts and sums of observations and of their squares."""

    count: jax.Array
    total: jax.Array
    squares: jax.Array


@struct.dataclass
class Normalizer:
    mean: jax.Array
    std: jax.Array

    def __call__(self, x):
        return (x - self.mean) / self.std


@struct.dataclass
class ARSState:
    theta: jax.Array  # (P,) flat parameters
    trainable: jax.Array  # (P,) bool: False where frozen
    obs: RunningStats
    obs_frozen: jax.Array  # (dim,) bool: inputs whose statistics stay fixed (a frozen LL's)
    key: jax.Array  # uint32 PRNG key data
    iteration: jax.Array
    horizon: jax.Array  # LL steps of the next training episodes (the trainer's; ARS ignores it)
    mu: jax.Array  # (P,) Adam's first moment of the gradient estimate (zeros for plain ARS)
    nu: jax.Array  # (P,) Adam's second moment


def stats_init(dim: int) -> RunningStats:
    return RunningStats(count=jnp.zeros(dim), mean=jnp.zeros(dim), m2=jnp.zeros(dim))


def merge(stats: RunningStats, sums: ObservationSums) -> RunningStats:
    """Fold a batch's sums into the running statistics (Chan et al.'s parallel update)."""
    n = jnp.sum(sums.count)
    total = jnp.sum(sums.total.reshape(-1, stats.mean.shape[0]), axis=0)
    squares = jnp.sum(sums.squares.reshape(-1, stats.mean.shape[0]), axis=0)
    safe_n = jnp.maximum(n, 1.0)
    batch_mean = total / safe_n
    batch_m2 = jnp.maximum(squares - safe_n * batch_mean ** 2, 0.0)
    count = stats.count + n
    delta = batch_mean - stats.mean
    mean = stats.mean + delta * n / jnp.maximum(count, 1.0)
    m2 = stats.m2 + batch_m2 + delta ** 2 * stats.count * n / jnp.maximum(count, 1.0)
    return RunningStats(count=count, mean=mean, m2=m2)


def normalizer(stats: RunningStats) -> Normalizer:
    """(x - mean) / std of the statistics so far; the identity before any observation."""
    seen = stats.count > 1
    std = jnp.sqrt(stats.m2 / jnp.maximum(stats.count - 1, 1.0))
    std = jnp.where(seen, jnp.maximum(std, MIN_STD), 1.0)
    return Normalizer(mean=jnp.where(seen, stats.mean, 0.0), std=std)


NO_HORIZON = 2 ** 31 - 1  # a horizon that cuts no episode


def init(theta: jax.Array, key: jax.Array, obs_dim: int, trainable=None,
         horizon: int = NO_HORIZON) -> ARSState:
    trainable = jnp.ones(theta.shape, bool) if trainable is None else jnp.asarray(trainable)
    return ARSState(theta=jnp.asarray(theta, jnp.float32), trainable=trainable.astype(bool),
                    obs=stats_init(obs_dim), obs_frozen=jnp.zeros(obs_dim, bool),
                    key=jnp.asarray(key, jnp.uint32), iteration=jnp.int32(0),
                    horizon=jnp.int32(horizon), mu=jnp.zeros(theta.shape, jnp.float32),
                    nu=jnp.zeros(theta.shape, jnp.float32))


def observe(state: ARSState, sums: ObservationSums) -> ARSState:
    """Fold an iteration's observation sums into the statistics, except frozen inputs'."""
    merged = merge(state.obs, sums)
    obs = jax.tree.map(lambda old, new: jnp.where(state.obs_frozen, old, new), state.obs, merged)
    return state.replace(obs=obs)


def ask(config: ARSConfig, state: ARSState, rates: Rates | None = None):
    """(population (2N, P), directions (N, P), state with the key advanced); ``rates``
    (default: the config's) gives the noise."""
    noise = (config.rates if rates is None else rates).noise
    key, k_directions = jax.random.split(state.key)
    shape = (config.directions, state.theta.shape[0])
    deltas = jax.random.normal(k_directions, shape) * state.trainable
    population = jnp.concatenate([state.theta + noise * deltas, state.theta - noise * deltas])
    return population, deltas, state.replace(key=key)


def tell(config: ARSConfig, state: ARSState, deltas: jax.Array, returns: jax.Array,
         rates: Rates | None = None) -> ARSState:
    """The V2-t step from the population's returns (2N,), in ``ask``'s row order; ``rates``
    (default: the config's) gives the step size.

    A non-finite return (which the rollout never produces: an unstable episode ends with what
    it earned) counts as the population's worst finite one, so it cannot poison the step."""
    finite = jnp.isfinite(returns)
    worst = jnp.min(jnp.where(finite, returns, jnp.inf))
    returns = jnp.where(finite, returns, jnp.where(jnp.isfinite(worst), worst, 0.0))
    plus, minus = returns[:config.directions], returns[config.directions:]
    _, top = jax.lax.top_k(jnp.maximum(plus, minus), config.top)
    sigma = jnp.std(jnp.concatenate([plus[top], minus[top]]))
    weights = (plus[top] - minus[top]) / jnp.maximum(sigma, 1e-8)
    step_size = (config.rates if rates is None else rates).step_size
    if config.optimizer == "adam":
        direction, state = adam_direction(state, (weights @ deltas[top]) / config.top)
        step = step_size * direction
    else:
        step = step_size / config.top * (weights @ deltas[top])
    theta = jnp.where(state.trainable, state.theta + step, state.theta)
    return state.replace(theta=theta, iteration=state.iteration + 1)


def adam_direction(state: ARSState, gradient: jax.Array) -> tuple[jax.Array, ARSState]:
    """Adam's (optax's) step direction for the ascent ``gradient``, and the state with its
    moments advanced; the iteration counts Adam's steps."""
    moments = optax.ScaleByAdamState(count=state.iteration, mu=state.mu, nu=state.nu)
    direction, moments = optax.scale_by_adam().update(gradient, moments)
    return direction, state.replace(mu=moments.mu, nu=moments.nu)
