"""Shipped policies: a run's checkpoint exported by name loads with the same numbers, and the
tools take the name where they take a checkpoint. The policies the package ships themselves
beat an untrained policy on a few fresh worlds."""

import copy
import dataclasses
import json
import sys
from pathlib import Path

import jax
import numpy as np
import pytest

from pixels2legs.apps import evaluate
from pixels2legs.learn import ars, checkpoints, pretrained, progress
from pixels2legs.learn.runs import fresh_state, policy_source
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation, summarize
from pixels2legs.learn.trainer import TrainConfig, trainer_for

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
import ship  # noqa: E402

SHIPPED_MARGIN = 1.0  # the least lead in mean return of a shipped policy over an untrained one


@pytest.fixture
def shipped(runs, tmp_path, monkeypatch):
    """The tiny cliff run exported as the shipped policy "tiny" into a folder of its own."""
    monkeypatch.setattr(pretrained, "POLICIES_DIR", tmp_path / "policies")
    pretrained.export(runs["cliff"], "tiny", {"command": "tests", "minutes": 0.0})
    monkeypatch.chdir(tmp_path)
    return runs["cliff"]


def leaves(tree):
    return [np.asarray(x) for _, x in sorted(pretrained._flatten(tree))]


def test_an_exported_policy_loads_with_its_parameters_statistics_and_record(shipped):
    policy = pretrained.load("tiny")
    tree = checkpoints.restore(shipped)
    assert policy.config == TrainConfig.from_dict(checkpoints.load_config_dict(shipped))
    assert all(np.array_equal(a, b) for a, b in zip(leaves(policy.params),
                                                    leaves(tree["params"])))
    assert np.array_equal(policy.obs.mean, tree["obs"]["mean"])
    assert policy.iteration == int(tree["iteration"]) and policy.record["command"] == "tests"


def test_a_shipped_policy_keeps_which_statistics_stay_fixed(shipped, monkeypatch):
    tree = checkpoints.restore(shipped)
    tree["obs_frozen"] = np.arange(tree["obs_frozen"].size) < 3  # e.g. a cloned HL's inputs
    monkeypatch.setattr(pretrained.checkpoints, "restore", lambda *args, **kwargs: tree)
    pretrained.export(shipped, "fixed", {"command": "tests"})
    assert pretrained.load("fixed").obs_frozen.tolist() == tree["obs_frozen"].tolist()
    *_, frozen = policy_source("fixed", "--init-from")
    assert np.asarray(frozen).tolist() == tree["obs_frozen"].tolist()
    assert not pretrained.load("tiny").obs_frozen.any()  # the tiny run fixes none


def test_evaluate_takes_a_shipped_policy_by_name(shipped, tmp_path):
    evaluate.main(["tiny", "--episodes", "4"])
    by_name = json.loads((tmp_path / "pretrained" / "tiny" / "evaluation-2.json").read_text())
    out = tmp_path / "run.png"
    evaluate.main([str(shipped), "--episodes", "4", "--out", str(out)])
    by_path = json.loads(out.with_suffix(".json").read_text())
    assert by_name["mean_return"] == by_path["mean_return"]


def test_an_unknown_name_lists_the_shipped_policies(shipped):
    with pytest.raises(ValueError, match="no shipped policy 'nothing'; the package has tiny"):
        pretrained.load("nothing")
    assert not pretrained.is_shipped(shipped) and pretrained.is_shipped("tiny")


def test_a_shipped_policy_gives_its_ll_to_a_new_run(shipped):
    config = TrainConfig.from_dict(checkpoints.load_config_dict(shipped))
    config = dataclasses.replace(config, seed=3, ll_from="tiny")
    trainer = trainer_for(config)
    state = fresh_state(config, trainer)
    source = checkpoints.restore(shipped)
    fresh = trainer.policy.init(jax.random.key(3))
    expected = trainer.ravel({**fresh, "low": source["params"]["low"]})
    assert np.array_equal(np.asarray(state.theta), np.asarray(expected))
    assert not np.array_equal(np.asarray(state.theta),
                              np.asarray(trainer.ravel(source["params"])))  # a fresh HL


def test_ship_refuses_a_policy_below_its_threshold_and_records_one_it_ships(runs, tmp_path,
                                                                             monkeypatch):
    monkeypatch.setattr(pretrained, "POLICIES_DIR", tmp_path / "policies")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit, match="^ship: error: .*nowhere does not exist"):
        ship.main([str(tmp_path / "nowhere"), "--name", "tiny"])
    with pytest.raises(SystemExit, match="below the cliff threshold"):
        ship.main([str(runs["cliff"]), "--name", "tiny", "--episodes", "2"])
    assert pretrained.names() == []
    ship.main([str(runs["cliff"]), "--name", "tiny", "--episodes", "2", "--force",
               "--command", "python -m pixels2legs.train tiny"])
    record = pretrained.load("tiny").record
    assert record["command"] == "python -m pixels2legs.train tiny"
    assert record["iterations"] == 2 and record["training_minutes"] >= 0
    assert record["evaluation"]["episodes"] == 2 and record["evaluation"]["card"]


def test_ship_scores_a_goal_policy_on_the_papers_reward_whatever_it_trained_on(tmp_path,
                                                                              monkeypatch):
    monkeypatch.chdir(tmp_path)  # the shipped policy's pictures folder
    assert Evaluation("goal").config.goal_reward == "progress"  # the shipped policy's own
    assert ship.scored("goal").config.goal_reward == "paper"


def test_a_run_begun_from_another_runs_checkpoint_records_the_whole_chain(tmp_path):
    def run(name, iterations, seconds, init_from=None):
        rows = [{"iteration": i, "seconds": seconds} for i in range(1, iterations + 1)]
        (tmp_path / name).mkdir()
        progress.write_rows(tmp_path / name / progress.CSV_FILE, rows, list(rows[0]))
        checkpoints.write_json(tmp_path / name / checkpoints.CONFIG_FILE,
                               {"task": "goal", "init_from": init_from})
        return tmp_path / name
    first = run("first", 6, 30.0)  # 3 minutes, of which the branch begins at iteration 4
    branch = run("branch", 2, 60.0, init_from=str(first / "checkpoints" / "4"))
    checkpoints.write_json(branch / progress.SUMMARY_FILE,
                           {"device": "H100", "devices": ["H200", "H100"]})
    record = ship.training_record(branch, 2, None)
    assert record["card"] == "H100" and record["cards"] == ["H200", "H100"]
    assert record["began_from"]["cards"] == []  # its summary.json is not here
    assert record["iterations"] == 2 and record["training_minutes"] == 2.0
    assert record["began_from"]["iterations"] == 4
    assert record["began_from"]["training_minutes"] == 2.0
    assert record["total_iterations"] == 6 and record["total_training_minutes"] == 4.0
    twig = run("twig", 1, 60.0, init_from=str(branch / "checkpoints" / "2"))
    assert ship.training_record(twig, 1, None)["total_iterations"] == 7
    lost = run("lost", 1, 60.0, init_from=str(tmp_path / "gone" / "checkpoints" / "3"))
    with pytest.raises(checkpoints.CheckpointError, match="began --init-from .*gone.* not here"):
        ship.training_record(lost, 1, None)


def untrained_like(trained: Evaluation) -> Evaluation:
    """The same policy and config at a fresh policy's parameters and statistics (those of its
    seed, without any LL it may have been given)."""
    fresh = trained.trainer.initial_state(trained.config.seed)
    untrained = copy.copy(trained)
    untrained.params = trained.trainer.unravel(fresh.theta)
    untrained.normalizer = ars.normalizer(fresh.obs)
    return untrained


@pytest.mark.parametrize("name", pretrained.names())
def test_each_shipped_policy_beats_an_untrained_one(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    trained = Evaluation(name).on()
    scores = [summarize(trained.config.task, policy.run(4, EVALUATION_SEED))["mean_return"]
              for policy in (trained, untrained_like(trained))]
    assert scores[0] > scores[1] + SHIPPED_MARGIN, scores
