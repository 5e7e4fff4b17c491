"""``python -m pixels2legs.render``: the recorded episode is the evaluation's own, and its MP4 and
GIF have the frames, size and decision marks that the recording implies.

This process compiles one program, the render program (the cliff run's episode); the evaluation it
is checked against is the 4-episode one the ``evaluate`` tests share. The videos are made by the
CLI in a subprocess, which loads the render program from the session's compilation cache and picks
its OpenGL backend itself (``MUJOCO_GL`` if set, else EGL or OSMesa), as it does for a user: this
process imported mujoco before any backend could be chosen.
"""

import os
import subprocess
import sys
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest

from pixels2legs.apps import render
from pixels2legs.plots import gl
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation

# The CLI runs in a subprocess; JAX warns of every fork once it has started.
pytestmark = pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning")

WIDTH, HEIGHT = 160, 120
SIZE = ["--width", str(WIDTH), "--height", str(HEIGHT), "--max-steps", "100"]


@pytest.fixture(scope="module")
def cliff(runs):
    """(evaluation, hierarchy, recorded episode) of the cliff run at the CLI's default seed."""
    evaluation = Evaluation(runs["cliff"])
    hierarchy = evaluation.trainer.hierarchy
    trajectory = render.record_episode(hierarchy, evaluation.params, evaluation.normalizer,
                                       EVALUATION_SEED)
    return evaluation, hierarchy, trajectory


def render_cli(*args) -> str:
    paths = [str(Path(render.__file__).resolve().parents[2]), os.environ.get("PYTHONPATH")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, paths))}
    done = subprocess.run([sys.executable, "-m", "pixels2legs.render", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


@pytest.fixture(scope="module")
def videos(runs, cliff, tmp_path_factory):
    """{suffix: (frames, CLI output)} of the cliff episode as an MP4 and as a GIF."""
    folder = tmp_path_factory.mktemp("videos")
    mp4, gif = folder / "episode.mp4", folder / "episode.gif"
    mp4_output = render_cli(runs["cliff"], "-o", mp4, *SIZE)
    gif_output = render_cli(runs["cliff"], "--gif", "-o", gif, *SIZE)
    return {".mp4": (np.array(imageio.mimread(mp4, format="FFMPEG")), mp4_output),
            ".gif": (np.array(imageio.mimread(gif))[..., :3], gif_output)}


def frame_steps(hierarchy, trajectory):
    """LL step of every frame at the default 50 fps: every round(1 / (50 dt)) = 10th step."""
    stride = round(1.0 / (render.DEFAULT_FPS * hierarchy.dt))
    assert stride == 10
    return np.arange(0, int(trajectory.length) + 1, stride), stride


def border_colour(frame):
    """Median colour of the bottom and right borders, away from the inset and the caption."""
    strip = np.concatenate([frame[-2, WIDTH // 2:-8], frame[20:-20, -2]]).astype(float)
    return np.median(strip, axis=0)


def test_the_recorded_episode_is_the_evaluation_episode(cliff):
    evaluation, hierarchy, trajectory = cliff
    episodes = evaluation.run(4, EVALUATION_SEED)  # the first of them is recorded
    np.testing.assert_allclose(trajectory.episode_return, episodes.returns[0, 0], rtol=1e-5)
    assert trajectory.length == episodes.length[0, 0] and trajectory.reason == episodes.reason[0, 0]
    assert int(np.sum(trajectory.decided)) == episodes.decisions[0, 0] >= 1
    ran = int(episodes.blocks)
    path = episodes.path[0, 0, :ran]
    np.testing.assert_array_equal(trajectory.decided[:ran], path[:, 2] > 0)
    block_starts = trajectory.qpos[np.arange(ran) * hierarchy.schedule.block, :2]
    np.testing.assert_allclose(block_starts, path[:, :2], atol=1e-5)
    w, x, y, z = trajectory.qpos[np.arange(ran) * hierarchy.schedule.block, 3:7].T
    yaws = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y ** 2 + z ** 2))
    assert np.abs(yaws).max() > 1e-3  # so a column of zeros would fail the check below
    np.testing.assert_allclose(np.angle(np.exp(1j * (path[:, 3] - yaws))), 0.0, atol=1e-4)
    assert not trajectory.decided[ran:].any()


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_a_video_has_one_frame_every_stride_of_the_episode(cliff, videos, suffix):
    _, hierarchy, trajectory = cliff
    frames, output = videos[suffix]
    steps, _ = frame_steps(hierarchy, trajectory)
    assert frames.shape == (len(steps), HEIGHT, WIDTH, 3)
    assert f"{suffix} ({len(steps)} frames)" in output
    assert "MUJOCO_GL=" in output and "ended: " in output


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_frames_just_after_an_hl_decision_have_the_orange_border(cliff, videos, suffix):
    _, hierarchy, trajectory = cliff
    frames, _ = videos[suffix]
    steps, stride = frame_steps(hierarchy, trajectory)
    decisions = np.flatnonzero(trajectory.decided) * hierarchy.schedule.block
    flash = max(stride, round(render.FLASH_SECONDS / hierarchy.dt))
    since = steps[:, None] - decisions[None, :]
    marked = np.any((since >= 0) & (since < flash), axis=1)
    assert marked[0] and not marked.all()
    for frame, expected in zip(frames, marked, strict=True):
        distance = np.max(np.abs(border_colour(frame) - render.MARK))
        assert distance < 40 if expected else distance > 80


def test_a_missing_checkpoint_is_refused_with_one_line(tmp_path):
    with pytest.raises(SystemExit) as info:
        render.main([str(tmp_path / "no-such-run")])
    message = str(info.value.code)
    assert message.startswith("pixels2legs.render: error: ") and "does not exist" in message
    assert "\n" not in message


def test_a_checkpoint_of_another_task_is_refused_naming_its_task(runs):
    with pytest.raises(SystemExit) as info:
        render.main([str(runs["cliff"]), "--task", "maze"])
    message = str(info.value.code)
    assert "was trained on the cliff task" in message and "use --task cliff" in message
    assert message.startswith("pixels2legs.render: error: ") and "\n" not in message


@pytest.mark.parametrize("argv, problem", [
    (["-o", "episode.avi"], "the output must end in .mp4 or .gif"),
    (["--gif", "-o", "episode.mp4"], "does not end in .gif"),
    (["--width", "0"], "--width must be positive"),
    (["--height", "-4"], "--height must be positive"),
    (["--fps", "0"], "--fps must be positive"),
    (["--max-steps", "0"], "--max-steps must be positive"),
])
def test_bad_options_are_refused_with_one_line_before_loading(tmp_path, argv, problem):
    with pytest.raises(SystemExit) as info:
        render.main([str(tmp_path / "not-loaded"), *argv])
    message = str(info.value.code)
    assert message.startswith("pixels2legs.render: error: ") and problem in message
    assert "\n" not in message


def test_without_a_working_backend_the_error_names_the_fix(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(gl, "gl_works", lambda backend: False)
    assert gl.choose_gl_backend() is None
    assert "tried egl, osmesa" in gl.NO_GL and "apt-get install libosmesa6" in gl.NO_GL
