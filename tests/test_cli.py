"""The demo and the physics benchmark run end to end (tiny sizes) and write their outputs."""

import json

import pytest

from pixels2legs import bench, demo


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
    assert row["env_steps_per_s"] > 0 and row["solver"] == "1/4"
    assert "env steps/s" in (tmp_path / "physics.md").read_text()


def test_benchmark_refuses_a_malformed_solver(capsys):
    with pytest.raises(SystemExit):
        bench.main(["physics", "--solver", "four"])
    assert "is not ITERATIONS/LS_ITERATIONS" in capsys.readouterr().err
