"""Our tasks as brax environments (``pixels2legs.learn.brax_env``): the adapter's shapes and its
open-loop trot, and one tiny run of brax's own ARS on the cliff, end to end."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from pixels2legs.envs import pmtg, tasks
from pixels2legs.learn import brax_env, policy
from pixels2legs.envs.world import Reason
from brax.training.agents.ars import train as brax_ars  # noqa: I001

TROT_STEPS = 750  # 1.5 s: the nominal trot walks about 0.45 m from the standing start


@pytest.fixture(scope="module")
def cliff():
    return brax_env.BraxTask(tasks.make("cliff", max_steps=TROT_STEPS + 50))


@pytest.fixture(scope="module")
def trot(cliff):
    """TROT_STEPS steps of zero actions from a fresh cliff: (last state, per-step trace)."""
    def run(key):
        def one(state, _):
            state = cliff.step(state, jnp.zeros(cliff.action_size))
            return state, (state.reward, state.done, state.pipeline_state.env.data.qpos[:3])
        return jax.lax.scan(one, cliff.reset(key), length=TROT_STEPS)
    return jax.device_get(jax.jit(run)(jax.random.PRNGKey(0)))


def test_sizes_match_what_reset_gives():
    for name, depth, size in (("cliff", False, 18), ("cliff", True, 18 + 16 * 16),
                              ("goal", False, 22)):
        env = brax_env.BraxTask(tasks.make(name), depth=depth)
        state = jax.eval_shape(env.reset, jax.random.PRNGKey(0))  # traced, not compiled
        assert env.observation_size == size and state.obs.shape == (size,)
        assert env.action_size == policy.LL_OUTPUTS == 15 and env.backend == "mjx"
        after = jax.eval_shape(env.step, state, jnp.zeros(env.action_size))
        assert after.done.dtype == after.reward.dtype == jnp.float32
        assert jax.tree.structure(after) == jax.tree.structure(state)


def test_zero_actions_run_the_nominal_trot_forward(cliff, trot):
    state, (reward, done, trunk) = trot
    assert np.all(np.isfinite(state.obs)) and np.all(np.isfinite(reward))
    assert not done.any(), "the open-loop trot fell within 1.5 s"
    assert trunk[-1, 0] > 0.3 and abs(trunk[-1, 1]) < 0.15 and trunk[:, 2].min() > 0.3
    assert math.isclose(float(reward.sum()), float(trunk[-1, 0]), abs_tol=0.02)
    phase = 2 * math.pi * pmtg.NOMINAL["frequency"] * cliff.dt * TROT_STEPS
    np.testing.assert_allclose(state.obs[16:18], [math.cos(phase), math.sin(phase)], atol=1e-3)
    assert float(state.pipeline_state.env.metrics.reason) == Reason.RUNNING


def test_brax_ars_trains_on_the_cliff():
    """One epoch (brax compiles its epoch a second time for the next: one keeps the test short)
    of 2 directions, both signs, 20 steps each: 80 env steps, all lived."""
    env = brax_env.BraxTask(tasks.make("cliff", max_steps=20))
    seen = []
    make_policy, params, metrics = brax_ars.train(
        env, num_timesteps=80, episode_length=20, number_of_directions=2, top_directions=1,
        num_eval_envs=2, num_evals=1, normalize_observations=True, seed=0,
        progress_fn=lambda steps, m: seen.append(steps))
    normalizer, weights = params
    assert weights.shape == (env.observation_size, env.action_size)
    assert np.all(np.isfinite(weights)) and np.any(weights != 0)  # it took a step
    assert seen == [80] and int(normalizer.count) == 80  # its statistics saw every step
    assert metrics["eval/avg_episode_length"] == 20  # nobody falls in 20 steps
    assert np.isfinite(metrics["eval/episode_reward"]) and "eval/episode_progress" in metrics
    action, _ = make_policy(params)(jnp.zeros(env.observation_size), jax.random.PRNGKey(1))
    assert action.shape == (env.action_size,) and np.all(np.isfinite(action))
