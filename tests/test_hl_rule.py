"""The free-space rule, its calibration on a trained LL, the clone, and ``--hl-start``."""

import dataclasses
import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from pixels2legs.learn import ars, checkpoints, hl_rule, policy, walks
from pixels2legs.learn.runs import HL_START_FILE, HL_START_STATE, fresh_state
from pixels2legs.learn.trainer import TrainConfig, trainer_for

SMALL_ARS = ars.ARSConfig(directions=2, top=1, episodes=1)


def test_the_rule_turns_towards_the_deeper_half_of_the_image():
    rule = hl_rule.Rule(straight=(0.1, 0.4), left_turn=(0.0, 1.0), gain=2.0)
    even = jnp.full((16, 16), 0.5)
    left_open = even.at[:8, :8].set(0.7)  # deeper upper-left: free space there
    np.testing.assert_allclose(rule.command(even), [0.1, 0.4], atol=1e-6)
    np.testing.assert_allclose(rule.command(left_open), [0.1, 0.8], atol=1e-6)
    np.testing.assert_allclose(rule.command(even.at[:8, 8:].set(0.7)), [0.1, 0.0], atol=1e-6)
    floor_only = even.at[8:, :8].set(0.9)  # the lower rows are floor: ignored
    np.testing.assert_allclose(rule.command(floor_only), [0.1, 0.4], atol=1e-6)
    towards_goal = dataclasses.replace(rule, goal_gain=0.5)
    np.testing.assert_allclose(towards_goal.command(even, 1.0), [0.1, 0.9], atol=1e-6)


@pytest.fixture(scope="module")
def maze_over_shipped_ll():
    """A maze config over the shipped cliff LL, its trainer and start state's parameters."""
    config = TrainConfig(task="maze", ars=SMALL_ARS, max_steps=100, ll_from="cliff")
    trainer = trainer_for(config)
    state = fresh_state(config, trainer)
    return config, trainer, state


def test_calibration_finds_the_shipped_lls_straight_walk_and_its_left_turn(
        maze_over_shipped_ll, monkeypatch):
    _, trainer, state = maze_over_shipped_ll
    monkeypatch.setattr(hl_rule, "CALIBRATION_GRID", 5)
    monkeypatch.setattr(hl_rule, "CALIBRATION_SECONDS", 1.0)
    params, norm = trainer.unravel(state.theta), ars.normalizer(state.obs)
    rule = hl_rule.calibrate(trainer.hierarchy, params, norm)
    assert np.linalg.norm(rule.left_turn) == pytest.approx(1.0)
    straight, left = np.asarray(rule.straight), np.asarray(rule.left_turn)
    commands = np.clip(np.stack([straight - 0.5 * left, straight, straight + 0.5 * left]), -1, 1)
    held = walks.hold_commands(trainer.hierarchy, params, norm, commands, 1.0)
    right_turn, ahead, left_turn = held.yaw[:, -1]
    assert right_turn < ahead < left_turn  # the measured direction does turn left
    assert held.xy[1, -1, 0] > 0.3  # and the straight command walks forward (m in 1 s)


def test_the_clone_fits_the_rule_on_random_views(maze_over_shipped_ll):
    _, trainer, state = maze_over_shipped_ll
    views = hl_rule.random_views(trainer.task, 64, seed=0)
    assert 0 < len(views.images) < 64  # some poses touch a pillar or wall and are left out
    rule = hl_rule.Rule(straight=(0.0, 0.4), left_turn=(0.0, 1.0))
    high0 = trainer.unravel(state.theta)["high"]
    norm = ars.normalizer(hl_rule.view_stats(views.task_obs))
    _, before, after = hl_rule.clone(trainer.policy.high_net, high0, views.images,
                                     norm(views.task_obs), hl_rule.targets(rule, views),
                                     steps=150, batch=32)
    assert after < 0.5 * before


def test_a_free_space_start_replaces_the_hl_and_freezes_the_task_statistics(
        maze_over_shipped_ll, monkeypatch, capsys, tmp_path):
    config, trainer, state = maze_over_shipped_ll
    for name, value in (("CALIBRATION_GRID", 3), ("CALIBRATION_SECONDS", 0.2), ("VIEWS", 64),
                        ("FIT_STEPS", 20)):
        monkeypatch.setattr(hl_rule, name, value)
    cloned = fresh_state(dataclasses.replace(config, hl_start="free-space"), trainer, tmp_path)
    assert "HL cloned from the free-space rule" in capsys.readouterr().out
    report = json.loads((tmp_path / HL_START_FILE).read_text())
    assert report["loss_after"] < report["loss_before"] and len(report["straight"]) == 2
    before, after = trainer.unravel(state.theta), trainer.unravel(cloned.theta)
    same = jax.tree.map(np.array_equal, before["low"], after["low"])
    assert all(jax.tree.leaves(same))
    assert not np.array_equal(*(jax.flatten_util.ravel_pytree(p["high"])[0]
                                for p in (before, after)))
    dim = trainer.task.task_obs_dim
    assert np.all(np.asarray(cloned.obs_frozen[:dim])) and np.all(cloned.obs.count[:dim] > 1)
    np.testing.assert_array_equal(cloned.obs.mean[dim:], state.obs.mean[dim:])
    # a run started before starts were saved clones again and keeps its report
    checkpoints.save_config_dict(tmp_path, config.to_dict())
    (tmp_path / HL_START_STATE).unlink()
    fresh_state(dataclasses.replace(config, hl_start="free-space"), trainer, tmp_path)
    assert json.loads((tmp_path / HL_START_FILE).read_text()) == report
    assert (tmp_path / HL_START_STATE).exists()
    # a run of that config reuses its saved clone (scoring the untrained seed, a resume)
    monkeypatch.setattr(hl_rule, "cloned_start", None)  # cloning again would fail
    again = fresh_state(dataclasses.replace(config, hl_start="free-space"), trainer, tmp_path)
    for a, b in zip(jax.tree.leaves(again), jax.tree.leaves(cloned)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("changes, problem", [
    (dict(hl_start="random"), "--hl-start 'random' is not one of fresh, free-space"),
    (dict(task="cliff", ll_from="cliff", hl_start="free-space"), "the cliff task has none"),
    (dict(task="maze", hl_start="free-space"), "needs an LL that walks: add --ll-from"),
    (dict(task="maze", ll_from="cliff", hl_start="free-space",
          policy=policy.PolicyConfig(latent_dim=1)), "this run has 1"),
])
def test_a_free_space_start_is_refused_where_it_cannot_work(changes, problem):
    with pytest.raises(ValueError, match=problem):
        TrainConfig(**changes)


def test_a_schedule_walks_its_first_command_until_it_switches(maze_over_shipped_ll):
    _, trainer, state = maze_over_shipped_ll
    params, norm = trainer.unravel(state.theta), ars.normalizer(state.obs)
    first, second = np.array([0.2, -0.6], np.float32), np.array([0.8, 0.6], np.float32)
    schedules = np.stack([np.repeat(first[None], 100, 0),
                          np.concatenate([np.repeat(first[None], 50, 0),
                                          np.repeat(second[None], 50, 0)])])
    walked = walks.follow_schedules(trainer.hierarchy, params, norm, schedules)
    held = walks.hold_commands(trainer.hierarchy, params, norm, first[None], 0.2)
    # holding is a constant schedule (to float rounding: the batches differ in size)
    np.testing.assert_allclose(walked.xy[0], held.xy[0], atol=1e-6)
    np.testing.assert_allclose(walked.xy[1, :51], held.xy[0, :51], atol=1e-6)
    assert np.abs(walked.xy[1, -1] - held.xy[0, -1]).max() > 1e-4  # the switch shows
    np.testing.assert_array_equal(walked.commands, [first, first])
