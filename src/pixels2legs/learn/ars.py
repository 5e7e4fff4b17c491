"""Augmented Random Search, variant V2-t (Mania, Guy and Recht 2018), as pure init / ask / tell.

Per iteration: ``ask`` draws N directions delta_k ~ N(0, I) (zero on frozen coordinates, and
times ``noise_scale`` per coordinate: 1 but where a level is meant to move less) and
returns the antithetic population theta + nu delta_k (rows 0..N-1) and theta - nu delta_k (rows
N..2N-1); the caller scores every row; ``tell`` keeps the b directions with the largest
max(r+, r-), and steps theta <- theta + alpha / (b sigma_R) sum_k (r+_k - r-_k) delta_k, with
sigma_R the std of those 2b returns. ARS maximizes. ``ARS`` is this as a strategy (init / ask /
tell / observe) that the trainer, its sweeps and the checkpoints take; a strategy that keeps the
sampling and changes the step (``adam.Adam``) overrides ``step_state`` and ``step``, and
``optimizers`` names them all.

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
from flax import struct

MIN_STD = 1e-2  # observation std floor: constant inputs pass through unscaled, not amplified


@dataclasses.dataclass(frozen=True)
class ARSConfig:
    directions: int = 1024  # N
    top: int = 512  # b, the directions kept
    step_size: float = 0.02  # alpha
    noise: float = 0.02  # nu
    episodes: int = 3  # per perturbation; the + and - twins share their worlds
    optimizer: str = "ars"  # a strategy of ``optimizers.STRATEGIES``; "adam": Adam's step size

    def __post_init__(self):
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
    noise_scale: jax.Array  # (P,) factor on each coordinate's directions (1: the paper's one nu)
    obs: RunningStats
    obs_frozen: jax.Array  # (dim,) bool: inputs whose statistics stay fixed (a frozen LL's)
    key: jax.Array  # uint32 PRNG key data
    iteration: jax.Array
    horizon: jax.Array  # LL steps of the next training episodes (the trainer's; ARS ignores it)
    step_state: dict  # the strategy's own arrays (Adam's moments; empty for V2-t)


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
         horizon: int = NO_HORIZON, step_state: dict | None = None,
         noise_scale=None) -> ARSState:
    trainable = jnp.ones(theta.shape, bool) if trainable is None else jnp.asarray(trainable)
    scale = jnp.ones(theta.shape) if noise_scale is None else noise_scale
    return ARSState(theta=jnp.asarray(theta, jnp.float32), trainable=trainable.astype(bool),
                    noise_scale=jnp.asarray(scale, jnp.float32),
                    obs=stats_init(obs_dim), obs_frozen=jnp.zeros(obs_dim, bool),
                    key=jnp.asarray(key, jnp.uint32), iteration=jnp.int32(0),
                    horizon=jnp.int32(horizon), step_state=step_state or {})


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
    deltas = jax.random.normal(k_directions, shape) * (state.trainable * state.noise_scale)
    population = jnp.concatenate([state.theta + noise * deltas, state.theta - noise * deltas])
    return population, deltas, state.replace(key=key)


def tell(config: ARSConfig, state: ARSState, deltas: jax.Array, returns: jax.Array,
         rates: Rates | None = None, step=None) -> ARSState:
    """The V2-t step from the population's returns (2N,), in ``ask``'s row order; ``rates``
    (default: the config's) gives the step size; ``step`` ((gradient, step size, state) ->
    (parameter step, state), default alpha times the gradient) is a strategy's own rule.

    A non-finite return (which the rollout never produces: an unstable episode ends with what
    it earned) counts as the population's worst finite one, so it cannot poison the step."""
    finite = jnp.isfinite(returns)
    worst = jnp.min(jnp.where(finite, returns, jnp.inf))
    returns = jnp.where(finite, returns, jnp.where(jnp.isfinite(worst), worst, 0.0))
    plus, minus = returns[:config.directions], returns[config.directions:]
    _, top = jax.lax.top_k(jnp.maximum(plus, minus), config.top)
    sigma = jnp.std(jnp.concatenate([plus[top], minus[top]]))
    weights = (plus[top] - minus[top]) / jnp.maximum(sigma, 1e-8)
    gradient = (weights @ deltas[top]) / config.top
    step_size = (config.rates if rates is None else rates).step_size
    change, state = (step_size * gradient, state) if step is None else step(gradient, step_size,
                                                                            state)
    theta = jnp.where(state.trainable, state.theta + change, state.theta)
    return state.replace(theta=theta, iteration=state.iteration + 1)


class ARS:
    """ARS V2-t as a strategy over ``ARSState``: ``init``, ``ask``, ``tell``, ``observe``."""

    def __init__(self, config: ARSConfig):
        self.config = config

    def step_state(self, theta: jax.Array) -> dict:
        """The strategy's own arrays for parameters ``theta`` (V2-t keeps none)."""
        return {}

    def step(self, gradient, step_size, state: ARSState) -> tuple[jax.Array, ARSState]:
        """The parameter step for the gradient estimate: alpha times it, for V2-t."""
        return step_size * gradient, state

    def init(self, theta, key, obs_dim: int, trainable=None,
             horizon: int = NO_HORIZON, noise_scale=None) -> ARSState:
        return init(theta, key, obs_dim, trainable, horizon,
                    self.step_state(jnp.asarray(theta, jnp.float32)), noise_scale)

    def ask(self, state: ARSState, rates: Rates | None = None):
        return ask(self.config, state, rates)

    def tell(self, state: ARSState, deltas, returns, rates: Rates | None = None) -> ARSState:
        return tell(self.config, state, deltas, returns, rates, self.step)

    def observe(self, state: ARSState, sums: ObservationSums) -> ARSState:
        return observe(state, sums)
