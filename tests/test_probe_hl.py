"""The HL on real depth images: reading, cropping, binning and normalizing, and bad files."""

import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image

from pixels2legs.apps import probe_hl
from pixels2legs.envs import camera

CAMERA = camera.CameraConfig()


def png_mm(path, depth_m):
    Image.fromarray(np.round(depth_m * 1000).astype(np.uint16)).save(path)
    return path


def test_a_uniform_image_reads_as_its_depth_over_the_range():
    image = probe_hl.prepare_depth(np.full((480, 640), 2.0), CAMERA)
    assert image.shape == (16, 16) and np.allclose(image, 0.5)


def test_missing_pixels_are_left_out_and_an_empty_cell_reads_as_nothing_seen():
    depth = np.full((64, 64), 1.0)
    depth[::2] = np.nan  # every other row missing: each cell still has valid pixels
    depth[:, :4] = np.nan  # the first cell column has none
    image = probe_hl.prepare_depth(depth, CAMERA)
    assert np.allclose(image[:, 0], 1.0) and np.allclose(image[:, 1:], 0.25)


def test_the_crop_spans_the_camera_view_given_the_image_field_of_view():
    # A D435-like 87 deg wide 640x480 image: the 60 deg square is about 390 px.
    view = probe_hl.crop_to_view(np.zeros((480, 640)), CAMERA, 87.0)
    assert view.shape == (389, 389)  # 640 tan(30 deg) / tan(43.5 deg)
    assert probe_hl.crop_to_view(np.zeros((480, 640)), CAMERA, None).shape == (480, 480)


@settings(max_examples=60, deadline=None)
@given(depth=hnp.arrays(np.float64, st.tuples(st.integers(1, 40), st.integers(1, 40)),
                        elements=st.one_of(st.floats(0.0, 50.0), st.just(np.nan))),
       fov=st.one_of(st.none(), st.floats(20.0, 160.0)))
def test_any_depth_image_normalizes_into_zero_to_one(depth, fov):
    if not np.any(np.isfinite(depth)):
        with pytest.raises(probe_hl.ImageError, match="every pixel is missing"):
            probe_hl.prepare_depth(depth, CAMERA, fov)
        return
    image = probe_hl.prepare_depth(depth, CAMERA, fov)
    assert image.shape == (16, 16) and np.all(np.isfinite(image))
    assert np.all((image >= 0.0) & (image <= 1.0))


def test_probe_runs_the_trained_hl_on_png_and_npy_images(runs, tmp_path, capsys):
    wall = np.where(np.arange(640) < 40, 0.0, 1.5)[None].repeat(480, 0)  # a missing strip
    png = png_mm(tmp_path / "wall.png", wall)
    npy = tmp_path / "far.npy"
    far = np.full((90, 160), 3.0)
    far[10:20] = np.nan
    np.save(npy, far)
    out = tmp_path / "probe.png"
    result = probe_hl.main([str(runs["maze"]), str(png), str(npy), "--image-fov-deg", "87",
                            "--task-input", "0", "0", "1", "0", "--out", str(out)])
    printed = capsys.readouterr().out
    assert "wall.png: command [" in printed and "far.npy: command [" in printed
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result["command"].shape == (2, 2) and np.all(np.abs(result["command"]) <= 1)
    assert set(result["duration_steps"]) <= {50}  # the maze run's fixed period
    evaluation = probe_hl.Evaluation(runs["maze"])
    image = probe_hl.prepare_depth(probe_hl.read_depth(npy), CAMERA)
    norm = evaluation.normalizer
    task_obs = (jnp.array([0.0, 0.0, 1.0, 0.0]) - norm.mean[:4]) / norm.std[:4]
    direct = evaluation.trainer.policy.high(evaluation.params, jnp.asarray(image), task_obs,
                                            jnp.zeros(0))
    np.testing.assert_allclose(result["command"][1], np.asarray(direct.command), atol=1e-6)


def bad_files(tmp_path):
    rgb = tmp_path / "rgb.png"
    Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(rgb)
    gray8 = tmp_path / "gray8.png"
    Image.fromarray(np.zeros((8, 8), np.uint8)).save(gray8)
    png_mm(tmp_path / "empty.png", np.zeros((8, 8)))
    stack = tmp_path / "stack.npy"
    np.save(stack, np.ones((4, 4, 2)))
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not an image")
    return {"missing.png": "no such file", "rgb.png": "3 channels (RGB)",
            "gray8.png": "an 8-bit PNG cannot hold depth", "empty.png": "every pixel is missing",
            "stack.npy": "has 2 channels", "junk.png": "not a readable image"}


def test_bad_images_and_checkpoints_are_refused_in_one_line(runs, tmp_path):
    for name, problem in bad_files(tmp_path).items():
        with pytest.raises(SystemExit) as info:
            probe_hl.main([str(runs["cliff"]), str(tmp_path / name)])
        assert problem in str(info.value.code) and "\n" not in str(info.value.code), name
    good = png_mm(tmp_path / "good.png", np.full((8, 8), 1.0))
    for checkpoint, argv, problem in [
        (runs["goal"], [], "holds a cnn policy; probe_hl reads a hierarchical"),
        (runs["maze"], ["--task-input", "1"], "--task-input has 1 values; the maze task's"),
        (tmp_path / "nowhere", [], "does not exist"),
    ]:
        with pytest.raises(SystemExit) as info:
            probe_hl.main([str(checkpoint), str(good), *argv])
        assert problem in str(info.value.code)


def test_probe_scenes_casts_real_style_scenes_and_holds_the_hls_commands(tmp_path, monkeypatch):
    """experiments/probe_scenes.py on the shipped goal policy: 16-bit PNGs in mm with missing
    pixels, the pillar where the scene puts it, and each command's 1 s turn."""
    monkeypatch.chdir(tmp_path)  # the shipped policy's pictures folder
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "experiments"))
    import probe_scenes

    out = probe_scenes.main(["--distances", "1.5", "--out", str(tmp_path)])
    depth = {s: probe_hl.read_depth(tmp_path / "1.5" / f"{s.replace(' ', '-')}.png")
             for s in probe_scenes.SCENES}
    assert depth["open"].shape == (probe_scenes.ROWS, 128)
    assert 0.01 < np.mean(np.isnan(depth["pillar left"])) < 0.5  # 2% dropped, and the sky
    middle = slice(40, 60)  # rows at the camera's height
    # the pillar's face spans 0.15 to 0.55 m left at 1 m from the lens: columns 27 to 54
    left, right = depth["pillar left"][middle, 30:50], depth["pillar left"][middle, 78:98]
    assert np.nanmedian(left) < 1.3 < np.nanmedian(right)  # the pillar stands on the left
    wall = np.nanmedian(depth["wall ahead"][middle])  # the pillars' face, from the head
    assert wall == pytest.approx(1.5 - 0.2 - 0.29, abs=0.03)
    assert out["checkpoint"] == probe_scenes.DEFAULT and out["iteration"] >= 20
    scenes = out["distances"]["1.5"]["scenes"]
    assert set(scenes) == set(probe_scenes.SCENES)
    assert all(abs(c) <= 1 for row in scenes.values() for c in row["command"])
    assert set(out["distances"]["1.5"]["avoids"]) == {"pillar left: turns right of open",
                                                      "pillar right: turns left of open"}
    assert (tmp_path / "probe-1.5.png").read_bytes()[:4] == b"\x89PNG"
    # a policy trained without pillars still gets its scene's pillars placed
    opened = probe_scenes.main([str(probe_scenes.REPO / "experiments/results/solve/cpu-goal/"
                                    "run-open/checkpoints/260"),
                                "--distances", "1.0", "--out", str(tmp_path / "open")])
    assert set(opened["distances"]["1"]["scenes"]) == set(probe_scenes.SCENES)
