"""Sweeps: members trained as one vmapped program are the runs ``train`` would make, each member
is a run directory, the best config goes back into ``train``, resume, the GP search and bad
input. One tiny sweep program (4 members) serves every test."""

import json
import re
import shutil

import jax
import numpy as np
import orbax.checkpoint as ocp
import pytest
from conftest import TINY, train_cli

from pixels2legs.apps import evaluate, sweep, train
from pixels2legs.learn import checkpoints, members, pretrained, progress, runs, search
from pixels2legs.learn.trainer import TrainConfig, trainer_for

GRID = ["--seeds", "0", "1", "--step-size", "0.02", "0.04", "--eval-episodes", "2", "--quiet"]


def sweep_cli(out, *extra):
    sweep.main(["--task", "cliff", *TINY, *GRID, "--out", str(out), *extra])
    return out


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    return sweep_cli(tmp_path_factory.mktemp("sweep") / "cliff")


def member_dir(out, seed, step_size):
    return out / members.MEMBERS_DIR / f"seed{seed}-step{step_size:g}-noise0.02"


def theta(run_dir, iteration=None):
    tree = checkpoints.restore(run_dir, iteration)
    return np.concatenate([np.ravel(x) for x in jax.tree.leaves(tree["params"])])


def test_every_member_is_a_run_directory(swept):
    rows = (swept / members.RESULTS_FILE).read_text().splitlines()
    assert len(rows) == 1 + 4
    for seed in (0, 1):
        for step_size in (0.02, 0.04):
            run_dir = member_dir(swept, seed, step_size)
            config = TrainConfig.from_dict(checkpoints.load_config_dict(run_dir))
            assert (config.seed, config.ars.step_size, config.ars.noise) == (seed, step_size, 0.02)
            assert [int(r) for r in _column(run_dir, "iteration")] == [1, 2]
            assert checkpoints.manager(run_dir).latest_step() == 2
    assert (swept / "sweep.png").stat().st_size > 10_000
    assert (swept / "results.md").read_text().count("\n") == 2 + 2 + 1  # and the untrained row


def _column(run_dir, name):
    lines = (run_dir / "progress.csv").read_text().splitlines()
    index = lines[0].split(",").index(name)
    return [line.split(",")[index] for line in lines[1:]]


def test_a_member_trains_like_its_own_run(swept, tmp_path):
    """train's tiny cliff run of seed 0 at step size and noise 0.02. It is the ``runs``
    fixture's program, often in the session's compilation cache already; training its own
    keeps this module on one worker, so the sweep fixture is built once."""
    own = train_cli(tmp_path / "own", "--task", "cliff")
    np.testing.assert_allclose(theta(member_dir(swept, 0, 0.02)), theta(own),
                               atol=1e-5)


def test_same_seed_members_start_alike_and_part(swept):
    slow, fast = member_dir(swept, 0, 0.02), member_dir(swept, 0, 0.04)
    np.testing.assert_array_equal(theta(slow, 0), theta(fast, 0))
    assert not np.array_equal(theta(slow, 2), theta(fast, 2))
    assert not np.array_equal(theta(slow, 0), theta(member_dir(swept, 1, 0.02), 0))


def test_untrained_rows_score_each_seeds_starting_policy(swept):
    """untrained.csv scores what every member of a seed started from, on the members' worlds."""
    dirs = [member_dir(swept, seed, step_size) for seed in (0, 1) for step_size in (0.02, 0.04)]
    configs = [TrainConfig.from_dict(checkpoints.load_config_dict(d)) for d in dirs]
    trainer = trainer_for(configs[0])
    at_start = members.stack([checkpoints.state_from_tree(checkpoints.restore(d, 0), trainer.ravel,
                                                          trainer.config.max_steps)
                              for d in dirs])
    scored, _ = members.score_members(
        members.Members(configs, dirs, trainer, at_start, [None] * len(dirs)), 2)
    # restored states are placed as trained ones: the sweep's scoring program serves them
    assert members.score_program(trainer, 2, evaluate.EVALUATION_SEED)._cache_size() == 1
    rows = progress.read_rows(swept / members.UNTRAINED_FILE)
    assert [int(r["seed"]) for r in rows] == [0, 1] and "success_rate" in rows[0]
    for row, first in zip(rows, (scored[0], scored[2])):
        assert float(row["mean_return"]) == pytest.approx(first["mean_return"], abs=1e-5)
        assert float(row["mean_length"]) == first["mean_length"]
    assert "| untrained | - | 2 |" in (swept / "results.md").read_text()


def test_best_config_goes_back_into_train(swept):
    best = json.loads((swept / members.BEST_FILE).read_text())
    rows = [r.split(",") for r in (swept / members.RESULTS_FILE).read_text().splitlines()]
    fields, rows = rows[0], rows[1:]
    mean = {}
    for row in rows:
        r = dict(zip(fields, row))
        mean.setdefault(float(r["step_size"]), []).append(float(r["mean_return"]))
    assert best["ars"]["step_size"] == max(mean, key=lambda k: np.mean(mean[k]))
    args = train.parse_args(["--config", str(swept / members.BEST_FILE), "--iterations", "7"])
    config = train.config_from_args(args)
    assert config.to_dict() == {**best, "iterations": 7}


def test_killed_sweep_resumes_to_the_same_members(swept, tmp_path):
    out = sweep_cli(tmp_path / "cut", "--minutes", "0.0001")
    assert checkpoints.manager(member_dir(out, 1, 0.04)).latest_step() == 1
    assert not (out / members.RESULTS_FILE).exists()
    sweep.main(["--resume", str(out), "--quiet"])
    for seed, step_size in ((0, 0.02), (1, 0.04)):
        np.testing.assert_array_equal(theta(member_dir(out, seed, step_size)),
                                      theta(member_dir(swept, seed, step_size)))
    assert [int(r) for r in _column(member_dir(out, 1, 0.04), "iteration")] == [1, 2]


def test_a_resume_at_its_target_scores_without_compiling_the_iteration(swept, tmp_path,
                                                                       monkeypatch):
    out = tmp_path / "done"
    shutil.copytree(swept, out)
    (out / members.RESULTS_FILE).unlink()

    def no_program(*args):
        raise AssertionError("the iteration was compiled for no iteration")
    monkeypatch.setattr(members, "sweep_program", no_program)
    sweep.main(["--resume", str(out), "--iterations", "2", "--quiet"])
    assert (out / members.RESULTS_FILE).read_text() == (swept / members.RESULTS_FILE).read_text()


def test_a_resume_refuses_a_member_trained_on_alone_and_keeps_its_checkpoints(swept, tmp_path):
    """A member with one checkpoint past the others (a sweep killed while saving) resumes; one
    with more was trained on by itself, and the sweep's resume would take it back."""
    out = tmp_path / "branched"
    shutil.copytree(swept, out)
    ahead = member_dir(out, 1, 0.04)
    mgr, tree = checkpoints.manager(ahead), checkpoints.restore(ahead)

    def save_at(step):
        mgr.save(step, args=ocp.args.StandardSave({**tree, "iteration": np.int32(step)}))
        mgr.wait_until_finished()

    save_at(3)
    sweep.plan_to_resume(sweep.parse_args(["--resume", str(out)]))  # one past: a cut save
    save_at(4)
    with pytest.raises(SystemExit, match=re.escape(
            f"{ahead} trained on alone past the sweep's iteration 2; go on with python -m "
            f"pixels2legs.train --resume {ahead}")):
        sweep.main(["--resume", str(out), "--quiet"])
    assert checkpoints.manager(ahead).all_steps()[-1] == 4


def test_policies_of_several_latent_dims_train_as_members_of_one_program(swept, tmp_path):
    """``--latent-active 1 2`` at ``--latent-dim 2``: the 1-D members' second command
    dimension stays at zero through training and resume; the 2-D members train it. The active
    dimensions do not shape the program: these 4 members share the fixture's trainer."""
    out = tmp_path / "latent"
    sweep.main(["--task", "cliff", *TINY, "--seeds", "0", "1", "--latent-dim", "2",
                "--latent-active", "1", "2", "--eval-episodes", "2", "--quiet", "--out", str(out)])
    one, two = (out / members.MEMBERS_DIR / f"seed0-step0.02-noise0.02-latent{n}" for n in (1, 2))
    config = TrainConfig.from_dict(checkpoints.load_config_dict(one))
    assert config.policy.latent_active == 1
    fixture = TrainConfig.from_dict(checkpoints.load_config_dict(member_dir(swept, 0, 0.02)))
    assert trainer_for(config) is trainer_for(fixture)  # one program for both sweeps

    def command_weights(run_dir, iteration=None):
        saved = checkpoints.restore(run_dir, iteration)
        head = saved["params"]["high"]["Dense_0"]
        return (np.asarray(head["kernel"])[:, 2], float(head["bias"][2]),
                np.asarray(saved["params"]["low"]["kernel"])[1], np.asarray(saved["trainable"]))

    kernel, bias, ll_row, trainable = command_weights(one)
    assert not kernel.any() and bias == 0 and not ll_row.any()
    assert 0 < trainable.sum() < trainable.size
    assert not np.array_equal(theta(one, 0), theta(one, 2))  # the rest trained
    kernel, _, _, trainable = command_weights(two)
    assert kernel.any() and trainable.all()
    assert not np.array_equal(command_weights(two, 0)[2], command_weights(two, 2)[2])
    results = (out / "results.md").read_text()
    assert "| variant |" in results and "| 0.02 | 0.02 | latent1 | 2 |" in results
    sweep.main(["--resume", str(out), "--iterations", "3", "--quiet"])
    kernel, bias, ll_row, _ = command_weights(one)
    assert checkpoints.manager(one).latest_step() == 3
    assert not kernel.any() and bias == 0 and not ll_row.any()


def test_a_config_files_active_latent_dims_are_the_grids_default(tmp_path):
    config = tmp_path / "best.json"
    config.write_text(json.dumps({"task": "cliff", "policy": {"latent_dim": 4,
                                                              "latent_active": 2}}))
    common = ["--config", str(config), *TINY, "--seeds", "0"]
    plan = sweep.plan_from_args(sweep.parse_args([*common, "--out", str(tmp_path / "a")]))
    assert plan.grid.variants == () and plan.base.policy.latent_active == 2
    plan = sweep.plan_from_args(sweep.parse_args([*common, "--latent-active", "1", "4",
                                                  "--out", str(tmp_path / "b")]))
    assert [c.policy.latent_active for c in plan.grid.members(plan.base)] == [1, 4]


def test_variants_of_the_config_train_as_members_with_their_own_baselines(swept, tmp_path):
    """A frozen shipped LL beside learning from scratch, two seeds each: 4 members in the
    fixture's program. The frozen members keep the shipped LL; each variant has its own
    untrained baseline."""
    out = tmp_path / "variants"
    sweep.main(["--task", "cliff", *TINY, "--seeds", "0", "1", "--variant", "from scratch=",
                "--variant", "frozen=--ll-from cliff", "--eval-episodes", "2", "--quiet",
                "--out", str(out)])
    frozen = out / members.MEMBERS_DIR / "seed0-step0.02-noise0.02-frozen"
    scratch = out / members.MEMBERS_DIR / "seed0-step0.02-noise0.02-from-scratch"
    shipped = pretrained.load("cliff")
    np.testing.assert_array_equal(checkpoints.restore(frozen)["params"]["low"]["kernel"],
                                  shipped.params["low"]["kernel"])
    low = [checkpoints.restore(scratch, i)["params"]["low"]["kernel"] for i in (0, 2)]
    assert not np.array_equal(*low)
    assert TrainConfig.from_dict(checkpoints.load_config_dict(frozen)).ll_from == "cliff"
    rows = progress.read_rows(out / members.UNTRAINED_FILE)
    assert [(r["seed"], r["variant"]) for r in rows] == [
        ("0", "from scratch"), ("1", "from scratch"), ("0", "frozen"), ("1", "frozen")]
    assert rows[0]["mean_return"] != rows[2]["mean_return"]  # the starts differ
    results = (out / "results.md").read_text()
    assert "| untrained | - | frozen | 2 |" in results
    assert {r["variant"] for r in progress.read_rows(out / members.RESULTS_FILE)} == {
        "from scratch", "frozen"}


def test_a_run_directory_as_source_is_pinned_and_a_resumed_member_keeps_its_pin(swept,
                                                                                 tmp_path):
    source = member_dir(swept, 0, 0.02)
    latest = checkpoints.manager(source).latest_step()
    pinned = runs.pinned(TrainConfig(ll_from=str(source), init_from="cliff"))
    assert pinned.ll_from == str(source / "checkpoints" / str(latest))
    assert pinned.init_from == "cliff"  # a shipped policy's name stays a name
    assert runs.pinned(pinned) == pinned  # a checkpoint stays that checkpoint
    member = tmp_path / "member"
    checkpoints.save_config_dict(member, pinned.to_dict())
    resumed = members.with_saved_sources(TrainConfig(ll_from=str(source)), member)
    assert resumed.ll_from == pinned.ll_from and resumed.init_from == "cliff"


def test_members_trained_on_another_reward_are_scored_on_the_papers(monkeypatch, tmp_path):
    """Scores compare with ``evaluate``'s: a sweep on ``--goal-reward progress`` scores its
    members with the paper's reward (another trainer), not with the one it trains on."""
    config = TrainConfig.from_dict({"task": "goal", "policy": {"kind": "cnn"}, "max_steps": 100,
                                    "goal_reward": "progress",
                                    "ars": {"directions": 2, "top": 1, "episodes": 1}})
    trainer = trainer_for(config)
    assert trainer.task.config.goal_reward == "progress"
    state = trainer.initial_state(0)
    team = members.Members([config], [tmp_path / "m"], trainer, members.stack([state]), [None])
    scored_on = []

    def recording(scorer, episodes, seed):
        scored_on.append(scorer.task.config.goal_reward)
        raise StopIteration
    monkeypatch.setattr(members, "score_program", recording)
    with pytest.raises(StopIteration):
        members.score_members(team, 2)
    assert scored_on == ["paper"]


def test_search_runs_trials_and_keeps_the_best(tmp_path):
    """The GP proposes within a space of one shape, so every trial reuses the sweep program."""
    out = sweep_cli(tmp_path / "search", "--search", "2", "--directions-range", "2", "2",
                    "--top-range", "0.5", "0.5")
    trials = [json.loads((out / f"trial-{t:02d}" / search.TRIAL_FILE).read_text())
              for t in range(2)]
    assert all(t["directions"] == 2 and t["top"] == 1 for t in trials)
    lines = (out / "search.csv").read_text().splitlines()
    assert len(lines) == 3
    best = max(trials, key=lambda t: t["score"])
    assert json.loads((out / members.BEST_FILE).read_text()) == best["best"]
    assert (out / "search.png").exists()


def test_values_and_geometric_ranges():
    assert members.parse_values(["0.01", "0.04"], float) == (0.01, 0.04)
    np.testing.assert_allclose(members.parse_values(["0.01:0.04:3"], float), [0.01, 0.02, 0.04])


@pytest.mark.parametrize("argv, message", [
    (["--step-size", "0.04:0.01:3"], "empty sweep range: 0.04:0.01:3"),
    (["--noise", "0.01:0.02:0"], "empty sweep range"),
    (["--seeds", "1", "1"], "--seeds repeats a value"),
    (["--step-size", "0"], "must be positive and finite"),
    (["--search", "2", "--directions-range", "64", "8"], "empty search range"),
    (["--top-range", "0.5", "1"], "add --search TRIALS"),
    (["--eval-episodes", "0"], "--eval-episodes must be at least 1"),
    (["--task", "moon"], "unknown task 'moon'"),
    (["--resume", "nowhere"], "nowhere is not a sweep directory"),
    (["--resume", "nowhere", "--task", "maze"], "drop --task"),
    (["--variant", "short=--max-steps 50"], "--variant 'short' changes the compiled program"),
    (["--variant", "s=--seed 3"], "sets --seed, which the sweep sets for every member"),
    (["--variant", "i=--iterations 9"], "sets --iterations, which the sweep sets"),
    (["--variant", "a=--step 0.1"], "--variant 'a': --step 0.1 is not a train flag"),
    (["--variant", "x=--bogus"], "--variant 'x': --bogus is not a train flag"),
    (["--variant", "nolabel"], "is not LABEL=FLAGS"),
    (["--variant", "a b=", "--variant", "a-b="], "must name their members apart"),
    (["--variant", "a=", "--variant", "a="], "--variant repeats a value"),
    (["--variant", "a=", "--latent-active", "1"], "--latent-active is short for variants"),
    (["--latent-active", "3"], "--latent-active 3 must be from 1 to the latent dimension 2"),
])
def test_bad_sweep_options_are_one_line(argv, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        sweep.main([*argv, "--out", str(tmp_path / "x")] if "--resume" not in argv else argv)
    text = str(exit_.value.code)
    assert text.startswith("pixels2legs.sweep: error: ") and message in text
    assert "\n" not in text
    assert not (tmp_path / "x").exists()


def test_a_bad_config_file_is_one_line(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"task": "cliff", "oops": 1}')
    with pytest.raises(SystemExit) as exit_:
        train.parse_args(["--config", str(bad)])
    assert str(exit_.value.code).startswith("pixels2legs.train: error: --config")
    assert "\n" not in str(exit_.value.code)
