"""``python -m pixels2legs.probe_hl CHECKPOINT IMAGE...``: a trained HL on real depth images.

Images: 16-bit PNG in millimetres (as RealSense tools write them) or float ``.npy`` in metres,
any resolution and aspect ratio, one channel. Zeros, NaN and infinities are missing pixels.

How an image becomes the HL's input (``prepare_depth``):
  1. crop the centre to the policy camera's field of view. ``--image-fov-deg`` is the image's
     horizontal field of view (a D435 depth stream: about 87); with square pixels the crop is
     the centre square spanning the camera's ``fov_deg`` (60). Without it, the image is taken
     to span the camera's view already and its centre square (the shorter side) is used;
  2. average the valid pixels of each cell of a resolution x resolution grid (area binning);
     a cell without any valid pixel reads as nothing seen, which the simulated camera reports
     as ``max_range``;
  3. cut at ``max_range`` and divide by it: 0 at the lens, 1 at or beyond the range, exactly as
     the simulated camera normalizes planar depth (``pixels2legs.envs.camera``).

It prints each image's latent command and duration and draws a PNG with each image, the image
as the HL saw it, and its command. Tasks with a task input (maze, goal) get the training
average unless ``--task-input`` gives raw values. An HL with a memory (``--hl-memory``) reads
each image alone, from a zero memory, as at an episode's first decision.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from matplotlib.figure import Figure

from pixels2legs.envs import camera
from pixels2legs.learn import compile_cache
from pixels2legs.learn.evaluation import Evaluation
from pixels2legs.precision import precise


class ImageError(ValueError):
    """An image that cannot be read as one depth channel (one-line message)."""


def read_depth(path: Path) -> np.ndarray:
    """Depth in metres (float, NaN where missing) from a 16-bit PNG (mm) or a ``.npy`` (m)."""
    if not path.is_file():
        raise ImageError(f"{path}: no such file")
    if path.suffix.lower() == ".npy":
        try:
            depth = np.load(path, allow_pickle=False).astype(np.float64)
        except (ValueError, OSError) as error:
            raise ImageError(f"{path}: not a readable .npy array ({error})") from None
    else:
        depth = read_png_millimetres(path) / 1000.0
    if depth.ndim == 3 and depth.shape[-1] == 1:
        depth = depth[..., 0]
    if depth.ndim != 2:
        channels = depth.shape[-1] if depth.ndim == 3 else "no"
        raise ImageError(f"{path}: shape {depth.shape} has {channels} channels; give one depth "
                         "channel (height x width)")
    return np.where(np.isfinite(depth) & (depth > 0), depth, np.nan)


def read_png_millimetres(path: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            mode, pixels = image.mode, np.asarray(image)
    except (UnidentifiedImageError, OSError) as error:
        raise ImageError(f"{path}: not a readable image ({type(error).__name__})") from None
    if pixels.ndim == 3:
        raise ImageError(f"{path}: {pixels.shape[-1]} channels ({mode}); give a single-channel "
                         "16-bit depth PNG in millimetres")
    if pixels.dtype == np.uint8:
        raise ImageError(f"{path}: an 8-bit PNG cannot hold depth in millimetres; write it "
                         "as 16-bit (mode I;16)")
    return pixels.astype(np.float64)


def crop_to_view(depth: np.ndarray, config: camera.CameraConfig, image_fov_deg: float | None):
    """The centre square of ``depth`` that spans the camera's field of view."""
    height, width = depth.shape
    side = min(height, width)
    if image_fov_deg is not None:
        focal = (width / 2) / math.tan(math.radians(image_fov_deg) / 2)
        side = min(side, max(1, round(2 * focal * math.tan(math.radians(config.fov_deg) / 2))))
    top, left = (height - side) // 2, (width - side) // 2
    return depth[top:top + side, left:left + side]


def bin_valid(depth: np.ndarray, resolution: int, empty: float) -> np.ndarray:
    """Mean of the valid (non-NaN) pixels in each cell of a resolution^2 grid, else ``empty``."""
    rows = np.linspace(0, depth.shape[0], resolution + 1).round().astype(int)
    cols = np.linspace(0, depth.shape[1], resolution + 1).round().astype(int)
    out = np.full((resolution, resolution), empty)
    rows[1:] = np.maximum(rows[1:], rows[:-1] + 1)  # an image smaller than the grid
    cols[1:] = np.maximum(cols[1:], cols[:-1] + 1)
    for i in range(resolution):
        for j in range(resolution):
            cell = depth[rows[i]:rows[i + 1], cols[j]:cols[j + 1]]
            valid = cell[np.isfinite(cell)]
            if valid.size:
                out[i, j] = valid.mean()
    return out


def prepare_depth(depth: np.ndarray, config: camera.CameraConfig,
                  image_fov_deg: float | None = None, name: str = "image") -> np.ndarray:
    """A depth image in metres (NaN where missing) as the HL's normalized input."""
    if not np.any(np.isfinite(depth)):
        raise ImageError(f"{name}: every pixel is missing (zero or NaN); no depth to read")
    view = crop_to_view(depth, config, image_fov_deg)
    binned = bin_valid(view, config.resolution, config.max_range)
    return (np.minimum(binned, config.max_range) / config.max_range).astype(np.float32)


def probe(evaluation: Evaluation, images: np.ndarray, task_input=None) -> dict:
    """The HL's command and duration (LL steps) for each normalized image (n, res, res), each
    from a zero memory (an HL with ``hl_memory``; the others have none)."""
    trainer = evaluation.trainer
    norm = evaluation.normalizer
    dim = trainer.task.task_obs_dim
    raw = norm.mean[:dim] if task_input is None else jnp.asarray(task_input, jnp.float32)
    task_obs = (raw - norm.mean[:dim]) / norm.std[:dim]
    memory = trainer.policy.initial_memory()
    high = jax.jit(precise(jax.vmap(
        lambda image: trainer.policy.high(evaluation.params, image, task_obs, memory))))
    out = high(jnp.asarray(images))
    steps = np.asarray(trainer.hierarchy.duration(out))
    return {"command": np.asarray(out.command), "duration_steps": steps,
            "duration_s": steps * trainer.hierarchy.dt}


def draw(paths: list[Path], originals: list[np.ndarray], images: np.ndarray, result: dict,
         out: Path) -> None:
    """One row per image: the image (m), as the HL saw it, and its command."""
    count = len(paths)
    fig = Figure(figsize=(11, 3.2 * count), constrained_layout=True)
    axes = fig.subplots(count, 3, squeeze=False)
    for i, (left, middle, right) in enumerate(axes):
        shown = left.imshow(originals[i], cmap="viridis")
        fig.colorbar(shown, ax=left, label="depth (m)", shrink=0.8)
        left.set_title(paths[i].name)
        middle.imshow(images[i], cmap="viridis", vmin=0.0, vmax=1.0)
        middle.set_title(f"HL input {images.shape[1]}x{images.shape[2]} (depth / max range)")
        command = result["command"][i]
        right.bar(range(len(command)), command, color="tab:orange")
        right.set(ylim=(-1.05, 1.05), xticks=range(len(command)),
                  xlabel="latent command dimension",
                  title=f"duration {int(result['duration_steps'][i])} LL steps "
                        f"({result['duration_s'][i]:.2f} s)")
        right.axhline(0.0, color="grey", lw=0.8)
        for axis in (left, middle):
            axis.set(xticks=[], yticks=[])
    fig.savefig(out, dpi=80)


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.probe_hl", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="run directory, RUN_DIR/checkpoints/<iteration>, or "
                                           "a shipped policy's name (pixels2legs.learn.pretrained)")
    parser.add_argument("images", nargs="+", type=Path, metavar="IMAGE",
                        help="16-bit PNG (mm) or .npy (m) depth images")
    parser.add_argument("--image-fov-deg", type=float, default=None,
                        help="the images' horizontal field of view (default: the camera's)")
    parser.add_argument("--task-input", type=float, nargs="+", default=None,
                        help="raw task input for maze and goal policies (default: the "
                             "training average)")
    parser.add_argument("--out", type=Path, default=Path("probe_hl.png"))
    args = parser.parse_args(argv)
    if args.image_fov_deg is not None and not 0 < args.image_fov_deg < 170:
        parser.error(f"--image-fov-deg {args.image_fov_deg} must lie in (0, 170)")
    return args


def load(args: argparse.Namespace):
    """(evaluation, raw depth images, HL inputs), checked before anything compiles."""
    evaluation = Evaluation(args.checkpoint)
    config = evaluation.config
    if not config.policy.hierarchical:
        raise ValueError(f"{args.checkpoint} holds a {config.policy.kind} policy; probe_hl "
                         "reads a hierarchical policy's HL")
    dim = evaluation.trainer.task.task_obs_dim
    if args.task_input is not None and len(args.task_input) != dim:
        raise ValueError(f"--task-input has {len(args.task_input)} values; the {config.task} "
                         f"task's input has {dim}")
    cam = evaluation.trainer.task.camera
    originals = [read_depth(path) for path in args.images]
    images = np.stack([prepare_depth(d, cam, args.image_fov_deg, str(p))
                       for d, p in zip(originals, args.images)])
    return evaluation, originals, images


def main(argv=None) -> dict:
    args = parse_args(argv)
    compile_cache.enable()
    try:
        evaluation, originals, images = load(args)
    except ValueError as error:
        sys.exit(f"pixels2legs.probe_hl: error: {error}")
    result = probe(evaluation, images, args.task_input)
    for i, path in enumerate(args.images):
        command = ", ".join(f"{c:+.3f}" for c in result["command"][i])
        steps = int(result["duration_steps"][i])
        print(f"{path}: command [{command}], duration {steps} LL steps "
              f"({result['duration_s'][i]:.2f} s)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    draw(args.images, originals, images, result, args.out)
    print(f"wrote {args.out}")
    return result


if __name__ == "__main__":
    main()
