"""ARS V2-t on known objectives: the update's sign and scale, frozen coordinates, statistics."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from pixels2legs.learn import ars, checkpoints

OPTIMUM = jnp.array([1.0, -2.0, 0.5, 3.0, -1.0, 0.0, 2.0, -0.5])


def quadratic(theta):
    return -jnp.sum((theta - OPTIMUM) ** 2, axis=-1)


def optimize(config, state, iterations):
    def one(state, _):
        population, deltas, state = ars.ask(config, state)
        return ars.tell(config, state, deltas, quadratic(population)), None

    return jax.jit(lambda s: jax.lax.scan(one, s, length=iterations)[0])(state)


def test_ars_climbs_a_quadratic_to_its_optimum():
    config = ars.ARSConfig(directions=16, top=8, step_size=0.05, noise=0.05, episodes=1)
    state = ars.init(jnp.zeros(8), jax.random.key_data(jax.random.key(0)), obs_dim=1)
    start = float(jnp.linalg.norm(state.theta - OPTIMUM))
    final = optimize(config, state, 400)
    assert float(jnp.linalg.norm(final.theta - OPTIMUM)) < 0.05 * start
    assert int(final.iteration) == 400


def test_one_step_moves_along_the_gradient_by_alpha():
    # With every direction kept, the step is alpha * (sum of normalized differences * delta) / b:
    # its projection on the gradient is positive, and its size is about alpha * sqrt(dim).
    config = ars.ARSConfig(directions=64, top=64, step_size=0.1, noise=0.01, episodes=1)
    state = ars.init(jnp.zeros(8), jax.random.key_data(jax.random.key(1)), obs_dim=1)
    population, deltas, asked = ars.ask(config, state)
    told = ars.tell(config, asked, deltas, quadratic(population))
    step = np.asarray(told.theta - state.theta)
    gradient = np.asarray(jax.grad(quadratic)(state.theta))
    assert float(step @ gradient) > 0.8 * np.linalg.norm(step) * np.linalg.norm(gradient)
    assert np.linalg.norm(step) == pytest.approx(0.1 * np.sqrt(8), rel=0.5)


def test_frozen_coordinates_stay_bitwise_unchanged():
    config = ars.ARSConfig(directions=8, top=4, episodes=1)
    theta = jnp.array([0.3, -0.0, 1e-8, 2.0, 0.1, 0.2, 0.3, 0.4])
    trainable = jnp.arange(8) >= 4
    state = ars.init(theta, jax.random.key_data(jax.random.key(2)), 1, trainable)
    final = optimize(config, state, 20)
    before, after = np.asarray(theta), np.asarray(final.theta)
    assert before[:4].tobytes() == after[:4].tobytes()
    assert not np.array_equal(before[4:], after[4:])


def test_scaled_coordinates_get_scaled_directions_and_old_checkpoints_scale_one():
    config = ars.ARSConfig(directions=512, top=4, episodes=1)
    scale = jnp.array([1.0, 1.0, 0.25, 0.25])
    state = ars.init(jnp.zeros(4), jax.random.key_data(jax.random.key(4)), 1, noise_scale=scale)
    _, deltas, _ = ars.ask(config, state)
    spread = np.asarray(deltas).std(axis=0)
    assert spread[2:] == pytest.approx(0.25 * spread[:2], rel=0.2)
    tree = jax.tree.map(np.asarray, checkpoints.state_tree(state, lambda t: {"w": t}))
    ravel = lambda params: jnp.asarray(params["w"])  # noqa: E731
    assert checkpoints.state_from_tree(tree, ravel, 100).noise_scale.tolist() == scale.tolist()
    del tree["noise_scale"]  # as a checkpoint written before the scale existed
    assert checkpoints.state_from_tree(tree, ravel, 100).noise_scale.tolist() == [1.0] * 4


def test_population_is_antithetic_and_top_b_uses_the_best_directions():
    config = ars.ARSConfig(directions=4, top=1, step_size=1.0, noise=0.5, episodes=1)
    state = ars.init(jnp.zeros(3), jax.random.key_data(jax.random.key(3)), 1)
    population, deltas, asked = ars.ask(config, state)
    np.testing.assert_allclose(population[:4] + population[4:], 0.0, atol=1e-7)
    np.testing.assert_allclose(population[:4], 0.5 * deltas, atol=1e-7)
    returns = jnp.array([0.0, 5.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0])  # direction 1 is best
    told = ars.tell(config, asked, deltas, returns)
    sigma = np.std([5.0, 1.0])
    np.testing.assert_allclose(told.theta, (5.0 - 1.0) / sigma * deltas[1], rtol=1e-5)


def test_running_statistics_match_numpy_over_several_batches():
    rng = np.random.default_rng(0)
    batches = [rng.normal([1.0, -3.0, 0.5], [0.1, 2.0, 1.0], size=(n, 3)) for n in (50, 7, 300)]
    stats = ars.stats_init(3)
    for batch in batches:
        sums = ars.ObservationSums(jnp.float32(len(batch)), jnp.asarray(batch.sum(0)),
                                   jnp.asarray((batch ** 2).sum(0)))
        stats = ars.merge(stats, sums)
    everything = np.concatenate(batches)
    norm = ars.normalizer(stats)
    np.testing.assert_allclose(norm.mean, everything.mean(0), rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(norm.std, everything.std(0, ddof=1), rtol=1e-3)


def test_normalizer_is_the_identity_before_any_observation_and_frozen_inputs_stay():
    state = ars.init(jnp.zeros(2), jax.random.key_data(jax.random.key(4)), 3)
    norm = ars.normalizer(state.obs)
    np.testing.assert_array_equal(norm(jnp.array([1.0, 2.0, 3.0])), [1.0, 2.0, 3.0])
    state = state.replace(obs_frozen=jnp.array([False, True, False]))
    sums = ars.ObservationSums(jnp.float32(4), jnp.array([4.0, 8.0, 12.0]),
                               jnp.array([5.0, 20.0, 40.0]))
    observed = ars.observe(state, sums)
    assert float(observed.obs.count[0]) == 4 and float(observed.obs.count[1]) == 0
    assert float(observed.obs.mean[2]) == pytest.approx(3.0)


@pytest.mark.parametrize("settings, message", [({"top": 0}, "ARS top 0"),
                                               ({"directions": 4, "top": 5}, "ARS top 5"),
                                               ({"noise": 0.0}, "must be positive")])
def test_bad_ars_settings_are_refused(settings, message):
    with pytest.raises(ValueError, match=message):
        ars.ARSConfig(**settings)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_return_counts_as_the_worst_and_never_poisons_the_step(bad):
    config = ars.ARSConfig(directions=4, top=2, step_size=0.05, noise=0.05, episodes=1)
    state = ars.init(jnp.zeros(8), jax.random.key_data(jax.random.key(3)), obs_dim=1)
    population, deltas, state = ars.ask(config, state)
    returns = quadratic(population)
    poisoned = ars.tell(config, state, deltas, returns.at[1].set(bad))
    assert np.all(np.isfinite(np.asarray(poisoned.theta)))
    as_worst = ars.tell(config, state, deltas, returns.at[1].set(jnp.min(returns)))
    np.testing.assert_array_equal(np.asarray(poisoned.theta), np.asarray(as_worst.theta))
