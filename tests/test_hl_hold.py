"""The held HL duration (``PolicyConfig.hl_hold``, ``--hl-hold P``): a fixed HL period P as the
variable schedule's program, the duration output held where it gives P. It must run the
episodes that ``--hl-period P`` runs, and a run must start with it held and untrainable (ARS
then leaves it where it is, as it leaves ``--latent-active``'s held weights)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import error_of

from pixels2legs.apps import sweep, train
from pixels2legs.envs import tasks
from pixels2legs.learn import ars, policy, rollout
from pixels2legs.learn.trainer import TrainConfig, trainer_for

STEPS, HOLD = 300, 150  # a tiny cliff episode: two decisions at the period held


@pytest.mark.parametrize("grid", [10, 25, 50])
def test_each_held_duration_on_the_grid_is_the_duration_the_schedule_gives(grid):
    assert rollout.durations(grid)[0] == 50 and rollout.durations(grid)[-1] == 300
    for steps in rollout.durations(grid):
        unit = rollout.duration_unit(steps)
        assert -1.0 <= unit <= 1.0
        assert int(rollout.duration_steps(jnp.float32(unit), grid)) == steps


def held_params(pol: policy.Policy, hold: int) -> dict:
    """A fresh policy whose LL follows its command (so that the HL's decisions move the
    return), with the duration output held at ``hold`` as a run's start holds it."""
    params = pol.init(jax.random.key(0))
    rows = 0.3 * jax.random.normal(jax.random.key(1), (2, policy.LL_OUTPUTS))
    params["low"]["kernel"] = params["low"]["kernel"].at[:2].set(rows)
    config = policy.PolicyConfig(hl_hold=hold)
    held = policy.held(params, config)
    values = policy.held_values(params, rollout.duration_unit(hold))
    return jax.tree.map(jnp.where, held, values, params)


def episodes(schedule: rollout.Schedule, params: dict) -> rollout.Episodes:
    task = tasks.make("cliff", max_steps=STEPS)
    hierarchy = rollout.Hierarchy(task, policy.Policy(policy.PolicyConfig(), 0), schedule)
    norm = ars.normalizer(ars.stats_init(hierarchy.obs_dim))
    keys = jax.random.split(jax.random.key(2), (1, 2))
    return jax.jit(hierarchy.run)(jax.tree.map(lambda x: x[None], params), norm, keys)


def test_a_held_duration_runs_the_episodes_of_that_fixed_period():
    pol = policy.Policy(policy.PolicyConfig(), 0)
    params = held_params(pol, HOLD)
    fixed = episodes(rollout.Schedule(hl_period=HOLD), params)
    held = episodes(rollout.Schedule(), params)  # the variable schedule, HL every 50 steps
    assert int(held.blocks) == STEPS // 50 and int(fixed.blocks) == STEPS // HOLD
    np.testing.assert_array_equal(held.decisions, fixed.decisions)
    assert np.all(np.asarray(held.decisions) == STEPS // HOLD)
    np.testing.assert_array_equal(held.length, fixed.length)
    np.testing.assert_allclose(held.returns, fixed.returns, rtol=1e-6)
    shorter = episodes(rollout.Schedule(), held_params(pol, 50))
    assert np.all(np.asarray(shorter.decisions) == STEPS // 50)  # the hold sets the period


def test_a_runs_start_holds_the_duration_untrainable_and_the_program_is_the_variable_ones():
    config = TrainConfig(task="cliff", max_steps=100, policy=policy.PolicyConfig(hl_hold=300))
    variable = TrainConfig(task="cliff", max_steps=100)
    trainer = trainer_for(config)
    assert trainer is trainer_for(variable)
    held_members = sweep.member_configs(["--task", "cliff", "--seeds", "0", "--variant=p50="
                                         "--hl-hold 50", "--variant=free=", "--out", "unused"])
    assert [c.policy.hl_hold for c in held_members] == [50, None]  # one program: variants
    state = trainer.initial_state(0, hl_hold=300)
    head = trainer.unravel(state.theta)["high"]["Dense_0"]
    assert float(head["bias"][0]) == 1.0 and not np.any(np.asarray(head["kernel"])[:, 0])
    held = trainer.ravel(policy.held(trainer.unravel(state.theta), config.policy))
    assert int(held.sum()) == head["kernel"].shape[0] + 1
    assert not np.any(np.asarray(state.trainable)[np.asarray(held)])
    fresh = trainer.initial_state(0)
    np.testing.assert_array_equal(np.asarray(state.theta)[~np.asarray(held)],
                                  np.asarray(fresh.theta)[~np.asarray(held)])


@pytest.mark.parametrize("argv, message", [
    (["--hl-hold", "150", "--hl-period", "150"], "--hl-hold 150 holds the variable schedule's "
                                                  "duration; leave out --hl-period 150"),
    (["--hl-hold", "125"], "--hl-hold 125 must be a multiple of --hl-grid 50 from 50 to 300"),
    (["--hl-hold", "100", "--policy", "cnn"], "--hl-hold holds a hierarchical HL's duration"),
    (["--hl-hold", "100", "--init-from", "cliff"], "--init-from cliff sets the HL's duration")])
def test_a_held_duration_that_cannot_hold_is_one_line(argv, message):
    assert message in error_of(train.main, ["--task", "cliff", *argv])
