"""Training end to end on the CPU with tiny populations and short episodes.

One CLI run per task (cliff: variable HL; maze: fixed period 50; goal: the flat CNN, period 1)
is shared by every test; resume and transfer reuse the cliff run's compiled program.
"""

import dataclasses
import importlib.metadata
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import jax
import numpy as np
import pytest
from conftest import TINY, VARIANTS, error_of, train_cli

from pixels2legs.apps import evaluate, train
from pixels2legs.bench import parts as bench, profiling
from pixels2legs.learn import checkpoints, progress, trainer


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
    assert summary["devices"] == [summary["device"]]
    assert summary["versions"]["mujoco-mjx"] == importlib.metadata.version("mujoco-mjx")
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


def test_an_evaluation_among_other_pillars_or_worlds_is_written_beside_the_runs_own(runs, capsys):
    evaluate.main([str(runs["maze"]), "--episodes", "2"])
    evaluate.main([str(runs["maze"]), "--episodes", "2", "--pillars", "0"])
    evaluate.main([str(runs["maze"]), "--episodes", "2", "--seed", "1"])
    own = json.loads((runs["maze"] / "evaluation-2.json").read_text())
    open_arena = json.loads((runs["maze"] / "evaluation-2-pillars0.json").read_text())
    other_worlds = json.loads((runs["maze"] / "evaluation-2-seed1.json").read_text())
    assert "pillars" not in own and open_arena["pillars"] == 0
    assert own["world_seed"] == evaluate.EVALUATION_SEED and other_worlds["world_seed"] == 1
    assert "evaluation-2-pillars0.png" in capsys.readouterr().out


def test_evaluations_of_one_program_share_its_compilation(runs):
    first = evaluate.Evaluation(runs["cliff"])
    first.run(4, 1)
    traced = first.trainer.episodes._cache_size()
    again = evaluate.Evaluation(runs["cliff"])  # as solve.py does after each chunk
    again.run(4, 2)
    assert again.trainer.episodes is first.trainer.episodes
    assert again.trainer.episodes._cache_size() == traced


def test_an_evaluation_moves_to_longer_episodes_and_leaves_the_original(runs):
    evaluation = evaluate.Evaluation(runs["cliff"])
    steps = evaluation.config.max_steps
    longer = evaluation.on(max_steps=3 * steps)
    assert longer.trainer.task.max_steps == longer.config.max_steps == 3 * steps
    assert evaluation.trainer.task.max_steps == evaluation.config.max_steps == steps
    assert longer.params is evaluation.params and longer.config.task == "cliff"


def test_a_robot_frame_free_space_maze_policy_moved_to_the_cliff_is_told_of_its_task_inputs(
        runs, tmp_path):
    robot_frame = tmp_path / "robot-frame"
    shutil.copytree(runs["maze"], robot_frame)
    config = json.loads((robot_frame / checkpoints.CONFIG_FILE).read_text())
    (robot_frame / checkpoints.CONFIG_FILE).write_text(json.dumps(
        {**config, "task_frame": "robot", "hl_start": "free-space", "ll_from": "cliff"}))
    evaluation = evaluate.Evaluation(robot_frame)
    assert evaluation.trainer.task.config.task_frame == "robot"
    with pytest.raises(ValueError, match="takes 4 task inputs and the cliff task gives 0"):
        evaluation.on("cliff")


def test_an_evaluation_moves_a_maze_policy_into_an_open_arena_and_back(runs):
    evaluation = evaluate.Evaluation(runs["maze"])
    open_arena = evaluation.on(pillars=0)
    assert open_arena.config.pillars == 0 and open_arena.trainer.task.pillars.size == 0
    assert open_arena.on("goal").config.pillars == 0  # a move keeps the arena
    with pytest.raises(ValueError, match="takes 4 task inputs"):  # not "--pillars 0: ..."
        open_arena.on("cliff")
    assert len(open_arena.on(pillars=40).trainer.task.pillars) == 40
    with pytest.raises(ValueError, match="the cliff task has no pillars"):
        evaluate.Evaluation(runs["cliff"]).on(pillars=3)


def test_resume_ends_where_an_uninterrupted_run_ends(runs, tmp_path, monkeypatch):
    split = train_cli(tmp_path / "split", "--task", "cliff", "--iterations", "1")
    first = json.loads((split / progress.SUMMARY_FILE).read_text())
    del first["devices"]  # its first call on a GPU, summed up as before every call's card was kept
    (split / progress.SUMMARY_FILE).write_text(json.dumps({**first, "device": "NVIDIA H200"}))
    train.main(["--resume", str(split), "--iterations", "2"])
    summary = json.loads((split / progress.SUMMARY_FILE).read_text())
    assert (summary["iterations_this_run"], summary["iterations_total"]) == (1, 2)
    assert summary["devices"] == ["NVIDIA H200", summary["device"]]
    assert flat(params_of(split)).tobytes() == flat(params_of(runs["cliff"])).tobytes()
    killed = tmp_path / "killed"  # killed after logging iteration 2, before its checkpoint
    shutil.copytree(runs["cliff"], killed)
    shutil.rmtree(killed / "checkpoints" / "2")
    train.main(["--resume", str(killed)])
    assert flat(params_of(killed)).tobytes() == flat(params_of(runs["cliff"])).tobytes()
    rows = progress.read_rows(killed / progress.CSV_FILE)
    assert [int(r["iteration"]) for r in rows] == [1, 2]
    summary = (killed / progress.SUMMARY_FILE).read_text()

    def no_compiling(*_):
        raise AssertionError("a resume at its target compiled the iteration")
    monkeypatch.setattr(trainer.Trainer, "compiled", no_compiling)
    train.main(["--resume", str(killed)])  # at its target already: trains nothing
    assert (killed / progress.SUMMARY_FILE).read_text() == summary
    assert flat(params_of(killed)).tobytes() == flat(params_of(runs["cliff"])).tobytes()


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
    # the cliff has no task input: every statistic is the LL's
    assert not np.array_equal(checkpoints.restore(tuned)["obs"]["mean"], source_stats["mean"])
    kept = train_cli(tmp_path / "kept", "--task", "cliff", "--seed", "5",
                     "--ll-from", str(runs["cliff"]), "--finetune-ll", "--keep-ll-stats")
    assert not np.array_equal(flat(params_of(kept)["low"]), flat(source["low"]))
    assert checkpoints.restore(kept)["obs"]["mean"].tobytes() == source_stats["mean"].tobytes()


def latest_step(run_dir) -> int:
    return checkpoints.manager(run_dir).latest_step()


def test_a_run_from_another_runs_checkpoint_starts_at_its_policy_and_trains_as_told(runs,
                                                                                  tmp_path):
    source = checkpoints.restore(runs["cliff"])
    steps_before = sorted(p.name for p in (runs["cliff"] / "checkpoints").iterdir())
    branch = train_cli(tmp_path / "branch", "--task", "cliff", "--seed", "5", "--init-from",
                       str(runs["cliff"] / "checkpoints" / "1"), "--ll-from", str(runs["cliff"]))
    start = checkpoints.restore(branch, 0)
    one = checkpoints.restore(runs["cliff"], 1)
    assert flat(start["params"]).tobytes() == flat(one["params"]).tobytes()
    assert start["obs"]["mean"].tobytes() == one["obs"]["mean"].tobytes()
    assert int(start["iteration"]) == 0
    after = params_of(branch)  # its own flags: the LL loaded by --ll-from stays frozen
    assert flat(after["low"]).tobytes() == flat(one["params"]["low"]).tobytes()
    assert not np.array_equal(flat(after["high"]), flat(one["params"]["high"]))
    assert sorted(p.name for p in (runs["cliff"] / "checkpoints").iterdir()) == steps_before
    assert flat(params_of(runs["cliff"])).tobytes() == flat(source["params"]).tobytes()
    # statistics fixed in the checkpoint (here by the frozen LL) stay fixed in a branch of it,
    # whose LL now trains
    again = train_cli(tmp_path / "again", "--task", "cliff", "--seed", "6", "--init-from",
                      str(branch))
    assert bool(np.all(checkpoints.restore(again, 0)["obs_frozen"]))
    # a run directory given is saved as the checkpoint it named then, however far it trains on
    began = trainer.TrainConfig.from_dict(checkpoints.load_config_dict(again))
    assert began.init_from == str(branch / "checkpoints" / str(latest_step(branch)))
    first = trainer.TrainConfig.from_dict(checkpoints.load_config_dict(branch))
    cliff_latest = runs["cliff"] / "checkpoints" / str(latest_step(runs["cliff"]))
    assert first.ll_from == str(cliff_latest)
    assert checkpoints.restore(again)["obs"]["mean"].tobytes() == one["obs"]["mean"].tobytes()
    assert not np.array_equal(flat(params_of(again)["low"]), flat(one["params"]["low"]))
    wide = error_of(train.main, ["--run-dir", str(tmp_path / "wide"), "--latent-dim", "4",
                                 "--init-from", str(runs["cliff"])])
    assert f"--init-from {cliff_latest}: layer high/" in wide and "in the checkpoint but" in wide
    assert not (tmp_path / "wide").exists()


def test_tg_turn_widens_a_transferred_ll_by_a_zero_turn_column_and_trains_it(runs, tmp_path):
    source = params_of(runs["cliff"])["low"]["kernel"]
    turned = train_cli(tmp_path / "turned", "--task", "cliff", "--seed", "5", "--ll-from",
                       str(runs["cliff"]), "--finetune-ll", "--tg-turn")
    start = params_of(turned, 0)["low"]["kernel"]
    assert start.shape == (source.shape[0], source.shape[1] + 1)
    assert start[:, :-1].tobytes() == source.tobytes() and not np.any(start[:, -1])
    assert np.any(params_of(turned)["low"]["kernel"][:, -1])  # ARS moves the new column
    assert "sets the TG's turning swing; add --tg-turn" in error_of(
        train.main, ["--run-dir", str(tmp_path / "back"), "--ll-from", str(turned)])


def test_bad_input_gives_one_line_errors_before_compiling(runs, tmp_path):
    assert "unknown task 'stairs'" in error_of(train.main, ["--task", "stairs"])
    assert "unknown policy 'mlp'" in error_of(train.main, ["--policy", "mlp"])
    assert "HL period 7 is not" in error_of(train.main, ["--hl-period", "7"])
    assert "flat cnn policy acts every step" in error_of(
        train.main, ["--policy", "cnn", "--hl-period", "50"])
    assert "latent dimension 2; this run uses 4" in error_of(
        train.main, ["--run-dir", str(tmp_path / "x"), "--latent-dim", "4", "--ll-from",
                     str(runs["cliff"])])
    assert "trains all command dimensions; this run 1 (set --latent-active" in error_of(
        train.main, ["--run-dir", str(tmp_path / "z"), "--latent-active", "1", "--ll-from",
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


def cpu_env(devices: int = 1) -> dict:
    # JAX_NUM_CPU_DEVICES leaves XLA_FLAGS as they are, so the one-device program of the same
    # config loads from the session's compilation cache.
    return dict(os.environ, JAX_NUM_CPU_DEVICES=str(devices), JAX_PLATFORMS="cpu")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def start(argv: list[str], devices: int = 1) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", *argv], env=cpu_env(devices),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(process: subprocess.Popen) -> str:
    out, err = process.communicate(timeout=900)
    assert process.returncode == 0, err[-2000:]
    return out


def test_two_devices_and_two_processes_give_the_result_of_one(runs, tmp_path):
    """The tiny cliff run on two (fake CPU) devices of one process, through the devices
    benchmark, and on two processes under jax.distributed (two hosts' stand-in) sharing one run
    directory; the three programs compile side by side."""
    bench_out, run_dir, port = tmp_path / "bench", tmp_path / "shared", free_port()
    benchmark = start(["pixels2legs.bench", "devices", "--device-counts", "2", "--scaling",
                       "strong", "--directions", "2", "--train-episodes", "1",
                       "--train-max-steps", "100", "--train-iterations", "1", "--out",
                       str(bench_out)], devices=2)
    hosts = [start(["pixels2legs.train", "--coordinator", f"localhost:{port}", "--num-processes",
                    "2", "--process-id", str(i), "--task", "cliff", "--run-dir", str(run_dir),
                    *TINY, "--iterations", "1"]) for i in range(2)]
    finish(benchmark)
    rows = json.loads((bench_out / "devices.json").read_text())["rows"]
    assert [(r["scaling"], r["devices"], r["batch"]) for r in rows] == [("strong", 1, 4),
                                                                         ("strong", 2, 4)]
    assert rows[0]["efficiency"] == 1.0 and 0 < rows[1]["efficiency"]
    assert rows[1]["max_param_diff"] <= 1e-5
    assert (bench_out / "devices.png").stat().st_size > 0
    assert "on 2 cpu device(s)" in [finish(h) for h in hosts][0]
    np.testing.assert_allclose(flat(params_of(run_dir)), flat(params_of(runs["cliff"], 1)),
                               rtol=1e-5, atol=1e-6)
    logged = progress.read_rows(run_dir / progress.CSV_FILE)
    assert [r["iteration"] for r in logged] == ["1"]  # written once, by process 0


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


def test_profile_benchmark_times_the_iteration_and_its_variants(runs, tmp_path):
    # The full iteration is the cliff run's program; physics and ars are cheap variants.
    bench.main(["profile", "--directions", "2", "--train-episodes", "1", "--train-max-steps",
                "100", "--train-iterations", "1", "--leave-out", "physics", "ars",
                "--out", str(tmp_path)])
    rows = json.loads((tmp_path / "profile.json").read_text())["rows"]
    assert [r["left_out"] for r in rows] == ["nothing", "physics", "ars"]
    full, still, update = rows
    assert still["computed_steps"] == 4 * 100  # without physics nobody falls
    assert update["computed_steps"] == 0 and update["iteration_s"] < full["iteration_s"]
    assert "share of the iteration" in (tmp_path / "profile.md").read_text()


@pytest.mark.parametrize("stage", ["rays", "cnn", "ll"])
def test_every_profile_variant_traces_the_training_iteration(stage):
    config = bench.train_config("goal", 2, 1, 100)
    program = trainer.Trainer(config, profiling.VARIANTS[stage])
    state, log = jax.eval_shape(program.iteration, program.initial_state(0))
    assert log.computed_steps.shape == ()
    assert state.theta.shape == program.ravel(program.template).shape


def test_stage_shares_split_the_iteration_by_the_variants():
    rows = [{"left_out": "nothing", "iteration_s": 10.0, "computed_steps": 1000},
            {"left_out": "physics", "iteration_s": 6.0, "computed_steps": 2000},
            {"left_out": "ars", "iteration_s": 1.0, "computed_steps": 0}]
    physics, update = profiling.stage_shares(rows)
    assert update["stage_s"] == 1.0 and update["share"] == pytest.approx(0.1)
    # per step: full (10 - 1) / 1000 = 9 ms, without physics (6 - 1) / 2000 = 2.5 ms
    assert physics["stage_s"] == pytest.approx(6.5) and physics["share"] == pytest.approx(0.65)


def test_a_run_killed_mid_iteration_resumes_and_loses_nothing(runs, tmp_path):
    # The subprocess loads the cliff run's program from the session's compilation cache.
    args = ["--task", "cliff", *TINY, "--iterations", "40", "--checkpoint-every", "3"]
    killed = tmp_path / "killed"
    child = subprocess.Popen([sys.executable, "-m", "pixels2legs.train", "--run-dir",
                              str(killed), *args], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while len(progress.read_rows(killed / progress.CSV_FILE)) < 7:
        assert child.poll() is None and time.monotonic() < deadline, "the run ended early"
        time.sleep(0.02)
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert len(progress.read_rows(killed / progress.CSV_FILE)) < 40
    train.main(["--resume", str(killed)])
    reference = train_cli(tmp_path / "reference", "--task", "cliff", "--iterations", "40",
                          "--checkpoint-every", "3")
    assert flat(params_of(killed)).tobytes() == flat(params_of(reference)).tobytes()
    rows = progress.read_rows(killed / progress.CSV_FILE)
    assert [int(r["iteration"]) for r in rows] == list(range(1, 41))


def test_a_damaged_latest_checkpoint_is_passed_over_with_a_warning(runs, tmp_path):
    damaged = tmp_path / "damaged"
    shutil.copytree(runs["cliff"], damaged)
    files = [f for f in (damaged / "checkpoints" / "2").rglob("*") if f.is_file()]
    for f in files:
        f.write_bytes(f.read_bytes()[: len(f.read_bytes()) // 2])  # truncated by a full disk
    with pytest.warns(UserWarning, match="checkpoint 2 of .* is damaged"):
        assert int(checkpoints.restore(damaged)["iteration"]) == 1
    with pytest.raises(checkpoints.CheckpointError, match="checkpoint 2 of .* is damaged"):
        checkpoints.restore(damaged, 2)
    with pytest.warns(UserWarning, match="using the checkpoint before it"):
        train.main(["--resume", str(damaged)])
    assert flat(params_of(damaged)).tobytes() == flat(params_of(runs["cliff"])).tobytes()


def test_the_same_seed_gives_the_same_parameters_and_another_seed_others(runs, tmp_path):
    again = train_cli(tmp_path / "again", "--task", "cliff")
    assert flat(params_of(again)).tobytes() == flat(params_of(runs["cliff"])).tobytes()
    other = train_cli(tmp_path / "other", "--task", "cliff", "--seed", "1")
    assert not np.array_equal(flat(params_of(other)), flat(params_of(runs["cliff"])))


INVALID_TRAIN = [
    (["--task", "stairs"], "unknown task 'stairs'; choose one of cliff, maze, goal"),
    (["--policy", "mlp"], "unknown policy 'mlp'"),
    (["--latent-dim", "3"], "latent dimension 3 is not one of 1, 2, 4, 8"),
    (["--latent-active", "3"], "--latent-active 3 must be from 1 to the latent dimension 2"),
    (["--task", "maze", "--ll-from", "cliff", "--hl-start", "free-space", "--latent-active", "1"],
     "--hl-start free-space fits every command dimension"),
    (["--hl-period", "7"], "HL period 7 is not variable or one of 1, 50, 150, 300"),
    (["--policy", "cnn", "--hl-period", "50"], "the flat cnn policy acts every step"),
    (["--hl-grid", "0"], "HL grid 0 must lie in [1, 50]"),
    (["--hl-period", "50", "--hl-grid", "10"], "--hl-grid sets the variable period's grid"),
    (["--directions", "0"], "at least one direction"),
    (["--episodes", "0"], "at least one direction and one episode"),
    (["--top", "2000"], "ARS top 2000 must lie in [1, directions=1024]"),
    (["--step-size", "0"], "must be positive and finite"),
    (["--noise", "nan"], "must be positive and finite"),
    (["--max-steps", "0"], "max steps 0 must be at least 1"),
    (["--iterations", "-1"], "iterations -1 must be at least 0"),
    (["--checkpoint-every", "0"], "checkpoint every 0 must be at least 1"),
    (["--minutes", "0"], "--minutes 0.0 must be a positive number"),
    (["--seed", "-1"], "--seed -1 must be zero or positive"),
    (["--finetune-ll"], "--finetune-ll needs --ll-from CHECKPOINT"),
    (["--ll-from", "cliff", "--keep-ll-stats"], "a frozen LL (or none) keeps its statistics"),
    (["--ll-noise-scale", "0"], "--ll-noise-scale 0.0 must be a positive number"),
    (["--ll-from", "cliff", "--ll-noise-scale", "0.5"], "the loaded LL is frozen"),
    (["--task", "cliff", "--task-frame", "robot"], "the cliff task has no task input to turn"),
    (["--task", "cliff", "--pillars", "0"], "the cliff task has no pillars"),
    (["--task", "goal", "--pillars", "-1"], "--pillars -1 must not be negative"),
    (["--task", "goal", "--pillars", "500"], "500 pillars 1.2 m apart do not fit the 13.0 m"),
    (["--task", "maze", "--goal-distance", "2"], "only goal finding has a goal, not maze"),
    (["--task", "maze", "--goal-reward", "progress"], "only goal finding has a goal, not maze"),
    (["--task", "maze", "--ll-from", "cliff", "--hl-start", "free-space", "--init-from", "maze"],
     "--init-from maze gives the HL; leave out --hl-start free-space"),
    (["--init-from", "cliff", "--latent-active", "1"], "takes every weight as saved; leave out"),
    (["--init-from", "nowhere"], "--init-from nowhere does not exist; give a run directory"),
    (["--task", "goal", "--goal-distance", "2"], "draws goals in the open arena; add --pillars 0"),
    (["--task", "goal", "--pillars", "0", "--goal-distance", "9"], "must lie in (0, 5.5]"),
    (["--policy", "cnn", "--ll-from", "somewhere"], "the cnn policy has none"),
    (["--ll-from", "nowhere"], "nowhere does not exist; give a run directory or checkpoint"),
    (["--coordinator", "localhost:1"], "needs all of --coordinator, --num-processes and"),
    (["--coordinator", "localhost:1", "--num-processes", "2", "--process-id", "2"],
     "--process-id 2 must be in 0..1"),
    (["--coordinator", "localhost:1", "--num-processes", "0", "--process-id", "0"],
     "--num-processes 0 must be at least 1"),
]


@pytest.mark.parametrize("argv, problem", INVALID_TRAIN, ids=[a[0] for a, _ in INVALID_TRAIN])
def test_every_invalid_train_option_is_refused_in_one_line(argv, problem, tmp_path):
    assert problem in error_of(train.main, ["--run-dir", str(tmp_path / "run"), *argv])
    assert not (tmp_path / "run").exists()  # refused before anything was written


def test_resume_refuses_options_that_would_change_the_run(runs):
    message = error_of(train.main, ["--resume", str(runs["cliff"]), "--task", "maze",
                                    "--noise", "0.1"])
    assert "drop --noise, --task (only --iterations and --minutes may change)" in message


def test_every_field_that_shapes_the_program_reaches_the_trainer():
    changed = trainer.TrainConfig(task="goal", task_frame="robot", max_steps=30, seed=5,
                                  pillars=3)
    built = trainer.trainer_for(changed)
    assert built.task.config.task_frame == "robot" and built.task.max_steps == 30
    assert built.task.config.num_pillars == len(built.task.pillars) == 3
    assert built.config.program == changed.program and built.config.seed == 0


def test_more_devices_than_jax_sees_are_refused_in_one_line():
    message = error_of(bench.main, ["devices", "--device-counts", "1", "4"])
    assert f"JAX sees {jax.device_count()} device(s)" in message
    assert "CUDA_VISIBLE_DEVICES" in message


@pytest.mark.parametrize("main, argv, problem", [
    (evaluate.main, ["somewhere", "--episodes", "0"], "--episodes must be at least 1"),
    (evaluate.main, ["somewhere", "--max-steps", "0"], "--max-steps must be at least 1"),
    (bench.main, ["train", "--directions", "0"], "--directions, --calls and --train-episodes"),
    (bench.main, ["profile", "--train-iterations", "0"], "need --train-iterations of at least"),
    (bench.main, ["physics", "--batch", "0"], "must be positive"),
])
def test_invalid_evaluate_and_bench_options_are_refused(main, argv, problem, capsys):
    with pytest.raises(SystemExit):
        main(argv)
    assert problem in capsys.readouterr().err


class _Counter:
    """A stand-in for a state: only its iteration (a stacked one has one per member)."""

    def __init__(self, iteration):
        self.iteration = np.asarray(iteration)


def _one_iteration(state):
    return _Counter(state.iteration + 1), {"iteration": state.iteration + 1}


def test_iterate_runs_to_the_last_iteration_or_until_its_minutes_are_up():
    done = list(trainer.iterate(_one_iteration, _Counter(2), last=5))
    assert [int(s.iteration) for s, *_ in done] == [3, 4, 5]
    assert [int(stats["iteration"]) for _, stats, *_ in done] == [3, 4, 5]
    assert not any(out_of_time for *_, out_of_time in done)
    cut = list(trainer.iterate(_one_iteration, _Counter([0, 0]), last=5, minutes=0.0))
    assert len(cut) == 1 and cut[0][-1] and cut[0][0].iteration.tolist() == [1, 1]
    assert list(trainer.iterate(_one_iteration, _Counter(5), last=5)) == []


def test_a_near_goal_run_keeps_its_goals_in_the_open_and_meets_corners_among_pillars(runs):
    from pixels2legs.learn.evaluation import Evaluation
    near = Evaluation(str(runs["goal"]))
    near.config = dataclasses.replace(near.config, pillars=0, goal_distance=2.0)
    assert near.on("goal").config.goal_distance == 2.0
    among = near.on("goal", pillars=40)
    assert among.config.goal_distance is None and among.config.pillars == 40
    assert among.trainer.task.config.goal_distance is None


def test_a_run_on_the_progress_reward_trains_on_it_and_is_scored_on_the_papers(runs):
    from pixels2legs.learn.evaluation import Evaluation
    scored = Evaluation(str(runs["goal"]))
    scored.config = dataclasses.replace(scored.config, goal_reward="progress")
    assert trainer.Trainer(scored.config).task.config.goal_reward == "progress"
    assert scored.config.program != dataclasses.replace(scored.config, goal_reward="paper").program
    assert scored.on("goal").trainer.task.config.goal_reward == "paper"
    paper_run = Evaluation(str(runs["goal"]))  # and any run is scored on a reward named
    assert paper_run.on("goal", goal_reward="progress").trainer.task.config.goal_reward == \
        "progress"
