"""The demo and the physics benchmark run end to end (tiny sizes) and write their outputs."""

import json

import pytest

from pixels2legs.apps import demo, show
from pixels2legs.bench import parts as bench
from pixels2legs.envs import camera, maze, tasks


def test_demo_prints_the_trot_and_writes_a_png(tmp_path, trot_rollout, capsys):
    path = demo.main(["--out", str(tmp_path)])  # default 1500 steps: reuses the compiled rollout
    assert path.is_file() and path.stat().st_size > 20_000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "forward +" in printed and "wrote" in printed


@pytest.mark.parametrize("argv, problem", [
    (["--intensity", "1.5"], "PMTG intensity 1.5 is outside"),
    (["--steps", "0"], "--steps must be at least 1"),
])
def test_demo_refuses_bad_arguments_with_one_line(argv, problem, capsys):
    with pytest.raises(SystemExit):
        demo.main(argv)
    assert problem in capsys.readouterr().err


def test_physics_benchmark_writes_json_and_markdown(tmp_path):
    bench.main(["physics", "--batch", "2", "--steps", "4", "--repeats", "1",
                "--out", str(tmp_path)])
    result = json.loads((tmp_path / "physics.json").read_text())
    (row,) = result["rows"]
    assert row["batch"] == 2 and row["steps"] == 4 and row["finite"]
    assert row["env_steps_per_s"] > 0 and row["solver"] == "1/5"
    assert "env steps/s" in (tmp_path / "physics.md").read_text()


def test_benchmark_refuses_a_malformed_solver(capsys):
    with pytest.raises(SystemExit):
        bench.main(["physics", "--solver", "four"])
    assert "is not ITERATIONS/LS_ITERATIONS" in capsys.readouterr().err


def test_worlds_benchmark_compares_a_task_with_bare_physics(tmp_path):
    bench.main(["worlds", "--task", "maze", "--worlds-batch", "2", "--steps", "3",
                "--repeats", "1", "--out", str(tmp_path)])
    (row,) = json.loads((tmp_path / "worlds.json").read_text())["rows"]
    assert row["task"] == "maze" and row["batch"] == 2 and row["finite"]
    assert row["depth_ms"] > 0 and row["depth_max_error_m"] < 1e-3
    assert "share of bare physics" in (tmp_path / "worlds.md").read_text()


@pytest.mark.parametrize("argv, problem", [
    (["--task", "stairs"], "invalid choice: 'stairs'"),
])
def test_show_refuses_an_unknown_task_and_lists_the_valid_ones(argv, problem, capsys):
    with pytest.raises(SystemExit):
        show.main(argv)
    err = capsys.readouterr().err
    assert problem in err and "cliff" in err and "goal" in err


def test_tasks_make_names_the_valid_tasks():
    with pytest.raises(ValueError, match="unknown task 'stairs'; choose one of cliff, maze, goal"):
        tasks.make("stairs")


@pytest.mark.parametrize("resolution", [3, 129])
def test_camera_refuses_a_resolution_outside_4_to_128(resolution):
    with pytest.raises(ValueError, match=f"camera resolution {resolution} is outside") as info:
        camera.CameraConfig(resolution=resolution)
    assert "\n" not in str(info.value)


def test_a_maze_too_full_for_its_spacing_is_refused():
    with pytest.raises(ValueError, match="do not fit"):
        maze.MazeConfig(num_pillars=200)


def test_tasks_make_refuses_an_unknown_setting():
    with pytest.raises(ValueError, match="task 'maze' has no setting pillars; its settings are"):
        tasks.make("maze", pillars=3)


def test_show_draws_a_world_beside_its_depth_images(tmp_path, capsys):
    path = show.main(["--task", "goal", "--seed", "3", "--out", str(tmp_path)])
    assert path.name == "world_goal_seed3.png"
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
    assert "wrote" in capsys.readouterr().out


def test_cpu_benchmark_steps_mujoco_c_on_every_core(tmp_path):
    bench.main(["cpu", "--batch", "4", "--steps", "20", "--repeats", "1", "--out", str(tmp_path)])
    result = json.loads((tmp_path / "cpu.json").read_text())
    row = result["rows"][0]
    assert row["batch"] == 4 and row["threads"] >= 1 and row["finite"]
    assert row["env_steps_per_s"] > 0


def test_scaling_plot_draws_training_against_bare_physics(tmp_path):
    rows = [{"task": "cliff", "batch": b, "computed_steps_per_s": 3e3 * b,
             "env_steps_per_s": 1e3 * b} for b in (256, 1024, 4096)]
    physics = {b: {"env_steps_per_s": 4e3 * b} for b in (256, 1024, 4096)}
    bench.plot_scaling(rows, physics, tmp_path / "scaling.png")
    assert (tmp_path / "scaling.png").stat().st_size > 1000
