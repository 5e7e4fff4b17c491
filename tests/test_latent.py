"""The latent-space analysis: the command grid, walks of a trained LL from standing on flat
ground, the start frame, and the CLI's outputs and one-line errors. One walk program (9 commands
of 0.2 s, the notebook's CPU size) serves every test."""

import json

import numpy as np
import pytest

from pixels2legs.apps import evaluate, latent
from pixels2legs.learn.walks import command_grid, in_start_frame


@pytest.fixture(scope="module")
def walks(runs):
    evaluation = evaluate.Evaluation(runs["cliff"])
    return latent.walk(evaluation, command_grid(3, 2), seconds=0.2)


def test_command_grid_spans_the_first_two_dimensions():
    commands = command_grid(3, 4)
    assert commands.shape == (9, 4)
    np.testing.assert_array_equal(commands[0], [-1, -1, 0, 0])
    np.testing.assert_array_equal(commands[4], [0, 0, 0, 0])
    np.testing.assert_array_equal(commands[-1], [1, 1, 0, 0])
    with pytest.raises(ValueError, match="at least 2 latent dimensions"):
        command_grid(3, 1)


def test_walks_start_standing_at_the_origin_and_follow_the_command(walks):
    assert walks.xy.shape == (9, 101, 2) and walks.yaw.shape == (9, 101)
    np.testing.assert_array_equal(walks.xy[:, 0], 0.0)
    np.testing.assert_array_equal(walks.yaw[:, 0], 0.0)
    assert np.all(np.isfinite(walks.xy)) and np.all(walks.height[:, 0] > 0.4)
    ends = walks.xy[:, -1]
    assert np.ptp(ends, axis=0).max() > 1e-4  # the LL reads its command: paths part


def test_start_frame_turns_world_offsets_into_the_robot_view():
    xy = np.array([[[0.0, 1.0]]])  # one step north of the start
    np.testing.assert_allclose(in_start_frame(xy, np.array([np.pi / 2])), [[[1.0, 0.0]]],
                               atol=1e-12)  # facing north: straight ahead


def test_cli_writes_the_figure_and_the_displacements(runs, tmp_path, walks):
    out = tmp_path / "latent.png"
    latent.main([str(runs["cliff"]), "--grid", "3", "--seconds", "0.2", "--out", str(out)])
    rows = json.loads(out.with_suffix(".json").read_text())
    assert out.stat().st_size > 10_000 and len(rows) == 9
    np.testing.assert_allclose([r["forward_m"] for r in rows], walks.xy[:, -1, 0], rtol=1e-6)


@pytest.mark.parametrize("extra, message", [
    (["--grid", "1"], "--grid 1 must be at least 2"),
    (["--seconds", "0"], "--seconds 0.0 must be positive"),
])
def test_bad_latent_options_are_one_line(runs, extra, message):
    with pytest.raises(SystemExit) as exit_:
        latent.main([str(runs["cliff"]), *extra])
    assert str(exit_.value.code) == f"pixels2legs.latent: error: {message}"


def test_a_flat_policy_has_no_latent_space(runs):
    with pytest.raises(SystemExit) as exit_:
        latent.main([str(runs["goal"])])
    assert "is a cnn policy, which has no latent command" in str(exit_.value.code)
