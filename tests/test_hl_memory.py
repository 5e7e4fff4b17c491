"""The HL memory (``PolicyConfig.hl_memory``, ``--hl-memory``; not the paper's): an Elman
recurrence on the HL's tanh feature whose matrix U starts at zero, so that it changes nothing
until trained; the rollout carries the feature from one HL decision to the next."""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import error_of, train_cli

from pixels2legs.apps import evaluate, train
from pixels2legs.envs import tasks
from pixels2legs.learn import ars, checkpoints, policy, rollout, trainer

GOAL_INPUTS = 4  # the maze and goal tasks' task input
HL_WEIGHTS = 2975  # the hrl HL at GOAL_INPUTS (the paper: about 2956)


def pair(kind: str, task_obs_dim: int = GOAL_INPUTS, seed: int = 0):
    """(policy without the memory, its params, policy with it, the same params and U = 0)."""
    off = policy.Policy(policy.PolicyConfig(kind), task_obs_dim)
    on = policy.Policy(policy.PolicyConfig(kind, hl_memory=True), task_obs_dim)
    params = off.init(jax.random.key(seed))
    return off, params, on, policy.with_memory_of(params, on.init(jax.random.key(seed)))


def memory_kernel(params):
    return params["high"]["ConvFeatures_0"]["memory"]["kernel"]


def with_memory_kernel(params, kernel):
    return policy.with_memory_of(params, {"high": {"ConvFeatures_0": {"memory": {
        "kernel": kernel}}}})


def shapes(tree):
    return jax.tree.map(lambda x: tuple(x.shape), tree)


@pytest.mark.parametrize("kind, feature", [("hrl", 10), ("hrl-big", 64)])
def test_the_memory_adds_feature_squared_weights_and_renames_no_layer(kind, feature):
    off, params, on, _ = pair(kind)
    fresh = on.init(jax.random.key(0))
    without = {**fresh, "high": {**fresh["high"], "ConvFeatures_0": {
        k: v for k, v in fresh["high"]["ConvFeatures_0"].items() if k != "memory"}}}
    assert shapes(without) == shapes(params)  # every other layer keeps its name and shape
    assert all(np.array_equal(a, b) for a, b in zip(jax.tree.leaves(without),
                                                    jax.tree.leaves(params)))
    assert memory_kernel(fresh).shape == (feature, feature) and not np.any(memory_kernel(fresh))
    counts_off = policy.parameter_counts(off.config, GOAL_INPUTS)
    counts_on = policy.parameter_counts(on.config, GOAL_INPUTS)
    assert counts_on["high"] - counts_off["high"] == feature ** 2
    assert counts_on["low"] == counts_off["low"]
    assert off.config.memory_dim == 0 and on.config.memory_dim == feature


def test_without_the_memory_the_hl_has_the_weights_it_had():
    counts = policy.parameter_counts(policy.PolicyConfig("hrl"), GOAL_INPUTS)
    assert counts["high"] == HL_WEIGHTS and counts["low"] == 300
    for kind in policy.KINDS:  # and an empty memory, passed through
        pol = policy.Policy(policy.PolicyConfig(kind), GOAL_INPUTS)
        image = jnp.full((pol.config.resolution,) * 2, 0.5)
        out = pol.high(pol.init(jax.random.key(0)), image, jnp.ones(GOAL_INPUTS),
                       pol.initial_memory())
        assert out.memory.shape == (0,)


@pytest.mark.parametrize("kind", ["hrl", "hrl-big"])
def test_a_zero_memory_matrix_gives_exactly_the_outputs_without_the_memory(kind):
    off, params, on, zero_u = pair(kind)
    side = off.config.resolution
    images = jax.random.uniform(jax.random.key(1), (8, side, side))
    task_obs = jax.random.normal(jax.random.key(2), (8, GOAL_INPUTS))
    memories = jax.random.uniform(jax.random.key(3), (8, on.config.memory_dim), minval=-1)
    plain = jax.jit(jax.vmap(lambda i, t: off.high(params, i, t, off.initial_memory())))
    remembering = jax.jit(jax.vmap(lambda i, t, m: on.high(zero_u, i, t, m)))
    expected, got = plain(images, task_obs), remembering(images, task_obs, memories)
    np.testing.assert_array_equal(got.command, expected.command)
    np.testing.assert_array_equal(got.duration, expected.duration)
    assert got.memory.shape == memories.shape and np.all(np.abs(got.memory) <= 1.0)
    assert not np.array_equal(got.memory, memories)  # the new feature, not the one passed in


def test_with_a_nonzero_memory_matrix_the_decision_depends_on_the_memory():
    _, _, on, zero_u = pair("hrl")
    kernel = jax.random.normal(jax.random.key(4), memory_kernel(zero_u).shape)
    params = with_memory_kernel(zero_u, kernel)
    image, task_obs = jax.random.uniform(jax.random.key(5), (16, 16)), jnp.ones(GOAL_INPUTS)
    fresh = on.high(params, image, task_obs, on.initial_memory())
    recalled = on.high(params, image, task_obs, fresh.memory)
    assert not np.array_equal(fresh.command, recalled.command)
    assert not np.array_equal(fresh.memory, recalled.memory)
    unchanged = on.high(zero_u, image, task_obs, fresh.memory)  # U = 0: the memory is unread
    np.testing.assert_array_equal(unchanged.command,
                                  on.high(zero_u, image, task_obs, on.initial_memory()).command)


def test_the_memory_is_refused_for_the_flat_cnn_in_one_line():
    with pytest.raises(ValueError, match="--hl-memory gives a hierarchical HL a memory; the "
                                         "cnn policy has no HL") as info:
        policy.PolicyConfig("cnn", hl_memory=True)
    assert "\n" not in str(info.value)
    assert "--hl-memory gives a hierarchical HL a memory" in error_of(
        train.main, ["--policy", "cnn", "--hl-memory"])


# A tiny rollout: the cliff (no task input), the HL every 50 LL steps, two blocks.
STEPS, PERIOD = 100, 50


def hierarchies():
    """(without the memory, its params, with it, its params at U = 0): an LL that follows
    the command, so that the HL's decisions move the return."""
    task = tasks.make("cliff", max_steps=STEPS)
    off, params, on, zero_u = pair("hrl", task_obs_dim=0)
    command_rows = 0.3 * jax.random.normal(jax.random.key(6), (2, policy.LL_OUTPUTS))
    low = {"kernel": params["low"]["kernel"].at[:2].set(command_rows)}
    schedule = rollout.Schedule(hl_period=PERIOD)
    return (rollout.Hierarchy(task, off, schedule), {**params, "low": low},
            rollout.Hierarchy(task, on, schedule), {**zero_u, "low": low})


def episodes_of(hierarchy):
    """``params`` -> two episodes' ``Episodes``, compiled once."""
    norm = ars.normalizer(ars.stats_init(hierarchy.obs_dim))
    keys = jax.random.split(jax.random.key(7), (1, 2))
    run = jax.jit(hierarchy.run)
    return lambda params: run(jax.tree.map(lambda x: x[None], params), norm, keys)


def test_the_rollout_carries_the_memory_and_updates_it_only_at_decisions():
    _, _, hierarchy, zero_u = hierarchies()
    params = with_memory_kernel(zero_u, 2.0 * jax.random.normal(jax.random.key(8), (10, 10)))
    norm = ars.normalizer(ars.stats_init(hierarchy.obs_dim))
    walker = hierarchy.start(jax.random.key(9))
    assert walker.memory.shape == (10,) and not np.any(walker.memory)
    decide = jax.jit(lambda w: hierarchy.decide(params, norm, w))
    decided, due = decide(walker)
    assert bool(due) and np.any(decided.memory) and np.all(np.abs(decided.memory) < 1.0)
    waiting, due = decide(decided.replace(until_hl=jnp.int32(PERIOD)))  # not due: kept
    assert not bool(due)
    np.testing.assert_array_equal(waiting.memory, decided.memory)
    np.testing.assert_array_equal(waiting.command, decided.command)
    again, due = decide(decided.replace(until_hl=jnp.int32(0)))
    assert bool(due) and not np.array_equal(again.memory, decided.memory)


def test_a_zero_memory_matrix_gives_the_episodes_without_the_memory_and_a_trained_one_others():
    off, params, on, zero_u = hierarchies()
    remembered = episodes_of(on)
    plain, same = episodes_of(off)(params), remembered(zero_u)
    assert int(np.max(plain.decisions)) == 2  # the second decision reads the memory
    np.testing.assert_array_equal(same.returns, plain.returns)
    np.testing.assert_array_equal(same.length, plain.length)
    remembering = with_memory_kernel(zero_u, 3.0 * jax.random.normal(jax.random.key(8),
                                                                    (10, 10)))
    assert not np.array_equal(remembered(remembering).returns, plain.returns)


def test_a_memory_run_starts_from_a_checkpoint_without_one_and_resumes_with_it(runs, tmp_path):
    source = checkpoints.restore(runs["cliff"], 1)["params"]
    run_dir = train_cli(tmp_path / "memory", "--task", "cliff", "--hl-memory", "--iterations",
                        "1", "--init-from", str(runs["cliff"] / "checkpoints" / "1"))
    start = checkpoints.restore(run_dir, 0)["params"]
    assert not np.any(memory_kernel(start)) and memory_kernel(start).shape == (10, 10)
    features = {k: v for k, v in start["high"]["ConvFeatures_0"].items() if k != "memory"}
    saved = {**start, "high": {**start["high"], "ConvFeatures_0": features}}
    assert shapes(saved) == shapes(source)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(jax.tree.leaves(saved),
                                                          jax.tree.leaves(source)))
    assert np.any(memory_kernel(checkpoints.restore(run_dir, 1)["params"]))  # it trains
    config = trainer.TrainConfig.from_dict(checkpoints.load_config_dict(run_dir))
    assert config.policy.hl_memory
    assert json.loads((run_dir / checkpoints.CONFIG_FILE).read_text())["policy"]["hl_memory"]
    train.main(["--resume", str(run_dir), "--iterations", "2"])
    assert int(checkpoints.restore(run_dir)["iteration"]) == 2
    evaluation = evaluate.Evaluation(run_dir)
    assert evaluation.trainer.policy.config.hl_memory
    assert memory_kernel(evaluation.params).shape == (10, 10)
    back = error_of(train.main, ["--run-dir", str(tmp_path / "back"), *TINY_CLIFF,
                                 "--init-from", str(run_dir)])
    assert "its HL has a memory; add --hl-memory to load it" in back
    assert not (tmp_path / "back").exists()
    wide = error_of(train.main, ["--run-dir", str(tmp_path / "wide"), "--hl-memory",
                                 "--latent-dim", "4", "--init-from", str(runs["cliff"])])
    assert "layer high/Dense_0/bias is (3,) in the checkpoint but (5,) in this policy" in wide


TINY_CLIFF = ["--task", "cliff", "--directions", "2", "--top", "1", "--episodes", "1",
              "--max-steps", "100"]
