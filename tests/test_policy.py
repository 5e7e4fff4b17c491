"""Policies and the HL schedule: the paper's parameter counts, outputs, durations on the grid."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from pixels2legs.envs import pmtg, robot, tasks
from pixels2legs.learn import policy, rollout

PAPER_HL, PAPER_LL = 2956, 300


@pytest.mark.parametrize("task_obs_dim", [0, 4])
def test_hierarchical_policy_has_the_papers_sizes(task_obs_dim):
    counts = policy.parameter_counts(policy.PolicyConfig("hrl", 2), task_obs_dim)
    assert abs(counts["high"] - PAPER_HL) <= 0.02 * PAPER_HL
    assert counts["low"] == PAPER_LL
    for period, paper in [(1, 3256), (50, 359.1), (150, 319.7), (300, 309.8)]:
        assert policy.effective_size(counts, period) == pytest.approx(paper, rel=0.02)


@pytest.mark.parametrize("latent_dim", policy.LATENT_DIMS)
def test_latent_dimension_sets_the_hl_outputs_and_ll_inputs(latent_dim):
    pol = policy.Policy(policy.PolicyConfig("hrl", latent_dim), 4)
    params = pol.init(jax.random.key(0))
    out = pol.high(params, jnp.full((16, 16), 0.5), jnp.ones(4), pol.initial_memory())
    assert out.command.shape == (latent_dim,) and out.duration.shape == ()
    assert params["low"]["kernel"].shape == (latent_dim + 18, policy.LL_OUTPUTS)


def test_big_variant_reads_32_pixels_and_has_more_than_1e5_parameters():
    config = policy.PolicyConfig("hrl-big", 2)
    assert config.resolution == 32
    assert policy.parameter_counts(config, 4)["total"] > 1e5
    pol = policy.Policy(config, 4)
    out = pol.high(pol.init(jax.random.key(1)), jnp.full((32, 32), 0.3), jnp.zeros(4),
                   pol.initial_memory())
    assert out.command.shape == (2,)


def test_outputs_are_clipped_and_a_fresh_ll_is_zero():
    pol = policy.Policy(policy.PolicyConfig("hrl", 2), 0)
    params = pol.init(jax.random.key(2))
    params["high"] = jax.tree.map(lambda x: 100.0 * x, params["high"])
    out = pol.high(params, jax.random.uniform(jax.random.key(3), (16, 16)), jnp.zeros(0),
                   pol.initial_memory())
    assert np.all(np.abs(np.asarray(out.command)) <= 1.0) and abs(float(out.duration)) <= 1.0
    assert np.all(np.asarray(pol.low(params, out.command, jnp.ones(18))) == 0.0)


def test_flat_cnn_maps_image_and_all_observations_to_the_actions():
    pol = policy.Policy(policy.PolicyConfig("cnn"), 4)
    params = pol.init(jax.random.key(4))
    out = pol.high(params, jnp.full((16, 16), 0.5), jnp.ones(4), pol.initial_memory())
    assert out.command.shape == (14,)  # 10-D feature and the task input
    assert pol.low(params, out.command, jnp.ones(18)).shape == (policy.LL_OUTPUTS,)
    assert params["low"]["Dense_0"]["kernel"].shape == (14 + 18, 10)


@pytest.mark.parametrize("kind, latent, message", [("big", 2, "unknown policy 'big'"),
                                                   ("hrl", 3, "latent dimension 3")])
def test_bad_policy_settings_give_one_line_errors(kind, latent, message):
    with pytest.raises(ValueError, match=message) as info:
        policy.PolicyConfig(kind, latent)
    assert "\n" not in str(info.value)


def test_durations_fall_on_the_grid_within_50_to_300_steps():
    units = jnp.linspace(-1.0, 1.0, 101)
    steps = np.asarray(rollout.duration_steps(units, 50))
    assert steps[0] == 50 and steps[-1] == 300
    assert set(steps.tolist()) == {50, 100, 150, 200, 250, 300}
    assert np.all(np.diff(steps) >= 0)
    fine = np.asarray(rollout.duration_steps(units, 10))
    assert fine.min() == 50 and fine.max() == 300 and np.all(fine % 10 == 0)


@pytest.mark.parametrize("period, message", [(7, "HL period 7"), ("often", "HL period 'often'")])
def test_bad_hl_periods_are_refused(period, message):
    with pytest.raises(ValueError, match=message):
        rollout.Schedule(hl_period=period)


def test_zero_ll_output_runs_the_nominal_trot():
    tg = pmtg.init()
    ctrl, new_tg = rollout.ll_control(tg, jnp.zeros(policy.LL_OUTPUTS), 0.002)
    expected, _ = pmtg.step(tg, pmtg.make_params(**pmtg.NOMINAL), 0.002)
    np.testing.assert_allclose(ctrl, expected, atol=1e-6)
    residual = jnp.zeros(policy.LL_OUTPUTS).at[0].set(1.0)
    shifted, _ = rollout.ll_control(tg, residual, 0.002)
    assert float(shifted[0] - expected[0]) == pytest.approx(policy.RESIDUAL_SCALE)
    assert ctrl.shape == (robot.NUM_MOTORS,) and float(new_tg.phase) > 0


def test_a_policy_and_camera_of_different_resolutions_are_refused():
    task = tasks.make("cliff")
    big = policy.Policy(policy.PolicyConfig("hrl-big"), 0)
    with pytest.raises(ValueError, match="needs a 32x32 image"):
        rollout.Hierarchy(task, big, rollout.Schedule())


@pytest.mark.parametrize("kind, head_inputs", [("hrl", 10 + 4), ("hrl-big", 32 + 4)])
def test_a_policy_of_fewer_active_latent_dims_holds_the_rest_and_its_ll_ignores_them(
        kind, head_inputs):
    config = policy.PolicyConfig(kind, 4, latent_active=1)
    pol = policy.Policy(config, 4)
    params = pol.init(jax.random.key(0))
    params["low"]["kernel"] = jax.random.normal(jax.random.key(1), params["low"]["kernel"].shape)
    held = policy.held(params, config)
    assert policy.count(jax.tree.leaves(held)) == policy.count(params)
    held_count = sum(int(x.sum()) for x in jax.tree.leaves(held))
    assert held_count == 3 * (head_inputs + 1) + 3 * policy.LL_OUTPUTS
    params = jax.tree.map(lambda x, h: jnp.where(h, 0.0, x), params, held)
    image = jnp.full((config.resolution,) * 2, 0.4)
    out = pol.high(params, image, jnp.ones(4), pol.initial_memory())
    assert out.command[0] != 0 and np.all(np.asarray(out.command[1:]) == 0)
    other = out.command.at[1:].set(jnp.array([0.5, -0.5, 0.9]))
    np.testing.assert_array_equal(pol.low(params, out.command, jnp.ones(18)),
                                  pol.low(params, other, jnp.ones(18)))
    assert not np.array_equal(pol.low(params, out.command, jnp.ones(18)),
                              pol.low(params, -out.command, jnp.ones(18)))
    for everything in (None, 4):  # every dimension active: nothing held
        whole = policy.held(params, policy.PolicyConfig(kind, 4, latent_active=everything))
        assert not any(bool(x.any()) for x in jax.tree.leaves(whole))


@pytest.mark.parametrize("settings, message", [
    (dict(latent_dim=2, latent_active=3), "--latent-active 3 must be from 1 to the latent"),
    (dict(latent_dim=2, latent_active=0), "--latent-active 0 must be from 1"),
    (dict(kind="cnn", latent_active=1), "the cnn policy has none")])
def test_bad_active_latent_dims_are_one_line(settings, message):
    with pytest.raises(ValueError, match=message) as info:
        policy.PolicyConfig(**settings)
    assert "\n" not in str(info.value)
