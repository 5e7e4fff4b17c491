"""Training end to end on the CPU with tiny populations and short episodes.

One CLI run per task (cliff: variable HL; maze: fixed period 50; goal: the flat CNN, period 1)
is shared by every test; resume and transfer reuse the cliff run's compiled program.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pixels2legs import bench, checkpoints, evaluate, progress, train

TINY = ["--directions", "2", "--top", "1", "--episodes", "1", "--max-steps", "100",
        "--iterations", "2", "--checkpoint-every", "1"]
VARIANTS = {"cliff": [], "maze": ["--hl-period", "50"], "goal": ["--policy", "cnn"]}


def train_cli(run_dir, *extra):
    train.main(["--run-dir", str(run_dir), *TINY, *extra])
    return run_dir


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    return {name: train_cli(root / name, "--task", name, *extra)
            for name, extra in VARIANTS.items()}


def params_of(run_dir, iteration=None):
    return checkpoints.restore(Path(run_dir), iteration)["params"]


def flat(tree):
    return np.concatenate([np.ravel(x) for x in __import__("jax").tree.leaves(tree)])


@pytest.mark.parametrize("task", list(VARIANTS))
def test_a_cli_run_writes_config_logs_and_checkpoints(runs, task):
    run_dir = runs[task]
    config = json.loads((run_dir / "config.json").read_text())
    assert config["task"] == task and config["ars"]["directions"] == 2
    rows = progress.read_rows(run_dir / progress.CSV_FILE)
    assert [int(r["iteration"]) for r in rows] == [1, 2]
    assert all(0 < float(r["mean_length"]) <= 100 for r in rows)
    assert sorted(int(p.name) for p in (run_dir / "checkpoints").iterdir()) == [0, 1, 2]
    assert list((run_dir / "tb").glob("events.out.tfevents.*"))
    assert (run_dir / progress.PLOT_FILE).stat().st_size > 1000
    summary = json.loads((run_dir / progress.SUMMARY_FILE).read_text())
    assert summary["compile_s"] > 0 and summary["env_steps_total"] > 0
    assert not np.array_equal(flat(params_of(run_dir, 0)), flat(params_of(run_dir, 2)))


def test_hl_decisions_follow_the_schedule(runs):
    decisions = {t: [float(r["mean_decisions"]) for r in progress.read_rows(d / "progress.csv")]
                 for t, d in runs.items()}
    lengths = {t: [float(r["mean_length"]) for r in progress.read_rows(d / "progress.csv")]
               for t, d in runs.items()}
    assert all(1 <= d <= 2 for d in decisions["cliff"])  # durations of 50..300 in 100 steps
    for d, n in zip(decisions["maze"], lengths["maze"]):
        assert d == pytest.approx(np.ceil(n / 50), abs=1)  # one per 50 steps lived
    for d, n in zip(decisions["goal"], lengths["goal"]):
        assert d == pytest.approx(n, abs=1)  # the flat CNN acts every step


@pytest.mark.parametrize("task", list(VARIANTS))
def test_evaluate_loads_each_run(runs, task, tmp_path, capsys):
    out = tmp_path / f"{task}.png"
    evaluate.main([str(runs[task]), "--episodes", "4", "--out", str(out)])
    result = json.loads(out.with_suffix(".json").read_text())
    assert result["episodes"] == 4 and result["iteration"] == 2
    total = result["success_rate"] + result["fall_rate"] + result["off_cliff_rate"] + \
        result["collision_rate"]
    assert 0.0 <= total <= 1.0 and np.isfinite(result["mean_return"])
    assert out.stat().st_size > 1000
    assert "success_rate" in capsys.readouterr().out


def test_resume_ends_where_an_uninterrupted_run_ends(runs, tmp_path):
    split = train_cli(tmp_path / "split", "--task", "cliff", "--iterations", "1")
    train.main(["--resume", str(split), "--iterations", "2"])
    assert flat(params_of(split)).tobytes() == flat(params_of(runs["cliff"])).tobytes()
    killed = tmp_path / "killed"  # killed after logging iteration 2, before its checkpoint
    shutil.copytree(runs["cliff"], killed)
    shutil.rmtree(killed / "checkpoints" / "2")
    train.main(["--resume", str(killed)])
    assert flat(params_of(killed)).tobytes() == flat(params_of(runs["cliff"])).tobytes()
    rows = progress.read_rows(killed / progress.CSV_FILE)
    assert [int(r["iteration"]) for r in rows] == [1, 2]


def test_a_transferred_ll_stays_frozen_unless_finetuned(runs, tmp_path):
    source = params_of(runs["cliff"])
    frozen = train_cli(tmp_path / "frozen", "--task", "cliff", "--seed", "5",
                       "--ll-from", str(runs["cliff"]))
    after = params_of(frozen)
    assert flat(after["low"]).tobytes() == flat(source["low"]).tobytes()
    assert not np.array_equal(flat(after["high"]), flat(params_of(frozen, 0)["high"]))
    stats = checkpoints.restore(frozen)["obs"]
    source_stats = checkpoints.restore(runs["cliff"])["obs"]
    assert stats["mean"].tobytes() == source_stats["mean"].tobytes()
    tuned = train_cli(tmp_path / "tuned", "--task", "cliff", "--seed", "5",
                      "--ll-from", str(runs["cliff"]), "--finetune-ll")
    assert not np.array_equal(flat(params_of(tuned)["low"]), flat(source["low"]))


def error_of(main, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    message = str(info.value.code)
    assert "\n" not in message
    return message


def test_bad_input_gives_one_line_errors_before_compiling(runs, tmp_path):
    assert "unknown task 'stairs'" in error_of(train.main, ["--task", "stairs"])
    assert "unknown policy 'mlp'" in error_of(train.main, ["--policy", "mlp"])
    assert "HL period 7 is not" in error_of(train.main, ["--hl-period", "7"])
    assert "flat cnn policy acts every step" in error_of(
        train.main, ["--policy", "cnn", "--hl-period", "50"])
    assert "latent dimension 2; this run uses 4" in error_of(
        train.main, ["--run-dir", str(tmp_path / "x"), "--latent-dim", "4", "--ll-from",
                     str(runs["cliff"])])
    assert "cnn policy has no LL" in error_of(
        train.main, ["--run-dir", str(tmp_path / "y"), "--ll-from", str(runs["goal"])])
    assert "does not exist" in error_of(train.main, ["--resume", str(tmp_path / "missing")])
    assert "not a pixels2legs run directory" in error_of(train.main, ["--resume", str(tmp_path)])
    assert "already holds a run" in error_of(train.main, ["--run-dir", str(runs["cliff"])])
    foreign = tmp_path / "foreign"
    shutil.copytree(runs["cliff"], foreign)
    config = json.loads((foreign / "config.json").read_text())
    config["policy"]["latent_dim"] = 4
    (foreign / "config.json").write_text(json.dumps(config))
    message = error_of(evaluate.main, [str(foreign)])
    assert "layer high/Dense_0/bias is (3,) in the checkpoint but (5,) in this policy" in message
    assert "has no checkpoint 9" in error_of(evaluate.main, [str(runs["cliff"] / "checkpoints"
                                                                / "9")])


def test_two_devices_give_the_result_of_one(runs, tmp_path):
    run_dir = tmp_path / "two"
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=2",
               JAX_PLATFORMS="cpu")
    done = subprocess.run([sys.executable, "-m", "pixels2legs.train", "--task", "cliff",
                           "--run-dir", str(run_dir), *TINY], env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "on 2 cpu device(s)" in done.stdout
    np.testing.assert_allclose(flat(params_of(run_dir)), flat(params_of(runs["cliff"])),
                               rtol=1e-5, atol=1e-6)


def test_training_benchmark_measures_the_training_program(runs, tmp_path):
    # The same program as the cliff run's (shared compilation): 2 directions, 1 episode, 100 steps.
    bench.main(["train", "--directions", "2", "--train-episodes", "1", "--train-max-steps",
                "100", "--train-iterations", "1", "--steps", "5", "--repeats", "1", "--out",
                str(tmp_path)])
    row = json.loads((tmp_path / "train.json").read_text())["rows"][0]
    assert row["batch"] == 4 and 0 < row["env_steps_per_s"] <= row["computed_steps_per_s"]
    assert "computed / bare" in (tmp_path / "train.md").read_text()


def test_paper_table_benchmark_times_inference_size_and_training(runs, tmp_path):
    # The maze run's program (period 50) serves the training column.
    bench.main(["paper", "--paper-task", "maze", "--periods", "50", "--directions", "2",
                "--train-episodes", "1", "--train-max-steps", "100", "--train-iterations", "1",
                "--calls", "20", "--out", str(tmp_path)])
    row = json.loads((tmp_path / "paper.json").read_text())["rows"][0]
    assert row["hl_period"] == 50 and row["hl_s"] > 0 and row["ll_s"] > 0
    assert row["control_step_s"] == pytest.approx(row["hl_s"] / 50 + row["ll_s"])
    assert row["effective_size"] == pytest.approx(2975 / 50 + 300)
    assert "| 50 |" in (tmp_path / "paper.md").read_text()
