"""``python -m pixels2legs.render CHECKPOINT``: one episode of a trained policy as a video.

This module owns the recorded episode and its video. ``record`` runs one episode along the
rollout's own path (``Hierarchy.decide`` at every block start, then ``Hierarchy.ll_step`` for
the block, in one jitted ``while_loop``) and keeps the robot's qpos after every LL step and, per
block, whether the HL decided and the depth image it saw. The video is drawn from that record
with MuJoCo's renderer: the episode's own world (pillars, walkway, goal), a camera following the
trunk, the depth image of the HL's last decision in the top left corner, and every HL decision
marked (an orange border and "HL" on the frames just after it, an orange sphere on the ground
where it was taken). A frame is taken every k-th LL step, k = round(1 / (fps dt)), and the
video plays at 1 / (k dt) frames per second: in real time.

CHECKPOINT is a run directory, ``RUN_DIR/checkpoints/<iteration>`` or a shipped policy's name,
loaded as ``pixels2legs.learn.evaluation`` loads it; ``--seed N`` gives the first episode that
``evaluate --seed N`` runs. The output is an MP4 (H.264), or a GIF by the suffix ``.gif`` or
``--gif``. OpenGL: ``MUJOCO_GL`` if set, else the first of EGL and OSMesa that renders.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import dataclasses
import functools
import math
import os
import sys
import time
import warnings
from pathlib import Path

import imageio.v2 as imageio
import jax
import jax.numpy as jnp
import matplotlib
import mujoco
import numpy as np
from flax import struct
from PIL import Image, ImageDraw, ImageFont

from pixels2legs.envs import robot, tasks
from pixels2legs.envs.world import Reason, World
from pixels2legs.learn import compile_cache, rollout
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation
from pixels2legs.learn.trainer import Trainer
from pixels2legs.plots import gl
from pixels2legs.precision import precise

DEFAULT_FPS = 50.0
FLASH_SECONDS = 0.06  # how long the border flashes after an HL decision
CAMERA_LAG = 0.5  # s: the camera turns after the robot's heading with this time constant
CAMERA_DISTANCE, CAMERA_ELEVATION, CAMERA_SIDE = 3.0, -25.0, 35.0  # m, deg, deg off the heading
MARK = (255, 140, 0)  # decisions: border, label and spheres
GOAL_RGBA = (0.15, 0.8, 0.3, 0.6)
DEPTH_COLOURS = matplotlib.colormaps["viridis_r"]  # as pixels2legs.apps.show draws depth
GIF_COLOURS = 255


@struct.dataclass
class Trajectory:
    """One recorded episode: per LL step the robot's qpos, per HL block its decision."""

    qpos: jax.Array  # (blocks * block + 1, nq): the start, then after every LL step
    decided: jax.Array  # (blocks,) the HL took a decision at the block's first step
    depth: jax.Array  # (blocks, r, r) the image the HL saw at the block's first step
    episode_return: jax.Array
    length: jax.Array  # LL steps lived
    reason: jax.Array  # world.Reason
    world: World


def record(hierarchy: rollout.Hierarchy, params, norm, key) -> Trajectory:
    """The episode of ``key`` along ``Hierarchy.run``'s path (one env), kept step by step."""
    block, blocks = hierarchy.schedule.block, hierarchy.num_blocks
    walker = hierarchy.start(key)
    side = hierarchy.task.camera.resolution
    start = walker.env.data.qpos
    kept = Trajectory(qpos=jnp.zeros((blocks * block + 1, start.shape[0])).at[0].set(start),
                      decided=jnp.zeros(blocks, bool), depth=jnp.zeros((blocks, side, side)),
                      episode_return=walker.episode_return, length=walker.env.step,
                      reason=walker.env.metrics.reason, world=walker.env.world)

    def one(w, _):
        w = hierarchy.ll_step(params, norm, w)
        return w, w.env.data.qpos

    def running(carry):
        i, w, _ = carry
        return (i < blocks) & ~w.env.done

    def advance(carry):
        i, w, kept = carry
        image = hierarchy.task.depth(w.env)  # what ``decide`` feeds the HL
        w, due = hierarchy.decide(params, norm, w)
        w, qpos = jax.lax.scan(one, w, length=block)
        kept = kept.replace(qpos=jax.lax.dynamic_update_slice(kept.qpos, qpos, (i * block + 1, 0)),
                            decided=kept.decided.at[i].set(due), depth=kept.depth.at[i].set(image))
        return i + 1, w, kept

    _, walker, kept = jax.lax.while_loop(running, advance, (jnp.int32(0), walker, kept))
    return kept.replace(episode_return=walker.episode_return, length=walker.env.step,
                        reason=walker.env.metrics.reason)


def episode_key(seed: int) -> jax.Array:
    """The world key of the first episode that ``Evaluation.run(episodes, seed)`` runs."""
    return jax.random.split(jax.random.key(seed), (1, 1))[0, 0]


def record_episode(hierarchy: rollout.Hierarchy, params, norm, seed: int) -> Trajectory:
    """``record`` compiled and run for ``seed``, on the host."""
    program = jax.jit(precise(functools.partial(record, hierarchy)))
    return jax.device_get(program(params, norm, episode_key(seed)))


@dataclasses.dataclass(frozen=True)
class Storyboard:
    """What each frame shows (host arrays)."""

    steps: np.ndarray  # (frames,) LL steps: frame i shows the robot after steps[i] steps
    images: np.ndarray  # (frames, r, r) the depth image of the HL's last decision
    flash: np.ndarray  # (frames,) an HL decision within the last FLASH_SECONDS
    captions: list[str]  # (frames,) the status line
    inset_label: str  # what the depth image in the corner is
    azimuths: np.ndarray  # (frames,) camera azimuth (deg)
    decision_steps: np.ndarray  # (decisions,) LL step of every marked HL decision
    decision_xy: np.ndarray  # (decisions, 2) where the trunk was then
    stride: int  # LL steps from one frame to the next
    fps: float  # frames per second of real time


def frame_stride(fps: float, dt: float) -> int:
    """LL steps between frames so that the video plays in real time at about ``fps``."""
    return max(1, round(1.0 / (fps * dt)))


def frame_steps(length: int, stride: int) -> np.ndarray:
    return np.arange(0, int(length) + 1, stride)


def flashing(steps: np.ndarray, decisions: np.ndarray, flash_steps: int) -> np.ndarray:
    """Per frame: whether an HL decision lies within ``flash_steps`` LL steps before it."""
    since = steps[:, None] - decisions[None, :]
    return np.any((since >= 0) & (since < flash_steps), axis=1)


def following(headings: np.ndarray, frame_dt: float) -> np.ndarray:
    """Camera azimuths (deg) turning after the robot's heading with a CAMERA_LAG time constant."""
    heading = np.unwrap(headings)
    blend = 1.0 - math.exp(-frame_dt / CAMERA_LAG)
    smooth = np.empty_like(heading)
    smooth[0] = heading[0]
    for i in range(1, len(heading)):
        smooth[i] = smooth[i - 1] + blend * (heading[i] - smooth[i - 1])
    return np.degrees(smooth) + CAMERA_SIDE


def storyboard(trajectory: Trajectory, hierarchy: rollout.Hierarchy, fps: float) -> Storyboard:
    """The frames of ``trajectory`` at ``fps``; decisions are marked where the HL has a period
    (a period-1 policy decides every step)."""
    block, dt = hierarchy.schedule.block, hierarchy.dt
    stride = frame_stride(fps, dt)
    steps = frame_steps(trajectory.length, stride)
    blocks = np.flatnonzero(trajectory.decided)
    starts = blocks * block  # LL steps where the HL decided
    taken = np.searchsorted(starts, steps, side="right")  # decisions up to each frame
    marked = starts if block > 1 else np.zeros(0, int)
    captions = [f"t {step * dt:.2f} s" + (f"   HL decisions {n}" if block > 1 else "")
                for step, n in zip(steps, taken, strict=True)]
    headings = np.asarray(robot.trunk_yaw(trajectory))[steps]
    seen = blocks[np.maximum(taken - 1, 0)]  # block of each frame's last decision
    return Storyboard(steps=steps, images=np.asarray(trajectory.depth)[seen],
                      flash=flashing(steps, marked, max(stride, round(FLASH_SECONDS / dt))),
                      captions=captions, inset_label="HL depth" if block > 1 else "depth",
                      azimuths=following(headings, stride * dt),
                      decision_steps=marked,
                      decision_xy=np.asarray(robot.trunk_xy(trajectory))[marked],
                      stride=stride, fps=1.0 / (stride * dt))


def world_model(task: tasks.Task, w: World, width: int, height: int) -> mujoco.MjModel:
    """A copy of the task's model holding this episode's geometry, its offscreen buffer large
    enough for ``width`` x ``height``."""
    model = copy.copy(task.model)
    model.geom_pos[:], model.geom_quat[:] = np.asarray(w.geom_pos), np.asarray(w.geom_quat)
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    return model


def tracking_camera(trunk: np.ndarray, azimuth: float) -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = trunk
    camera.distance, camera.elevation, camera.azimuth = (CAMERA_DISTANCE, CAMERA_ELEVATION,
                                                         azimuth)
    return camera


def add_marker(scene: mujoco.MjvScene, kind, size, pos, rgba) -> None:
    """One decorative geom (no physics) into ``scene``, if it has room."""
    if scene.ngeom >= scene.maxgeom:
        return
    mujoco.mjv_initGeom(scene.geoms[scene.ngeom], kind, np.asarray(size, np.float64),
                        np.asarray(pos, np.float64), np.eye(3).reshape(-1),
                        np.asarray(rgba, np.float32))
    scene.ngeom += 1


def add_markers(scene: mujoco.MjvScene, board: Storyboard, step: int, goal) -> None:
    """Spheres where the HL has decided so far, and the goal (a disc and a pole)."""
    sphere, cylinder = mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CYLINDER
    for x, y in board.decision_xy[board.decision_steps <= step]:
        add_marker(scene, sphere, (0.05, 0, 0), (x, y, 0.05), (*np.divide(MARK, 255), 1.0))
    if goal is not None:
        centre, radius = goal
        add_marker(scene, cylinder, (radius, 0.005, 0), (*centre, 0.005), GOAL_RGBA)
        add_marker(scene, cylinder, (0.05, 1.0, 0), (*centre, 1.0), GOAL_RGBA)


def font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow before 10.1 has one bitmap font size
        return ImageFont.load_default()


def overlay(picture: np.ndarray, depth: np.ndarray, labels: tuple[str, str],
            flash: bool) -> np.ndarray:
    """The rendered picture with the HL's depth image top left, the labels (the image's, the
    status line) and, on a decision's frames, an orange border and "HL"."""
    height, text_size = picture.shape[0], max(8, picture.shape[0] // 28)
    border = max(3, height // 60)
    scale = max(1, height // (3 * depth.shape[0]))
    inset = np.uint8(255 * DEPTH_COLOURS(depth)[..., :3]).repeat(scale, 0).repeat(scale, 1)
    frame = picture.copy()
    top = left = border + 2
    frame[top - 1:top + inset.shape[0] + 1, left - 1:left + inset.shape[1] + 1] = 255
    frame[top:top + inset.shape[0], left:left + inset.shape[1]] = inset
    if flash:
        frame[:border], frame[-border:] = MARK, MARK
        frame[:, :border], frame[:, -border:] = MARK, MARK
    image = Image.fromarray(frame)
    draw, text = ImageDraw.Draw(image), font(text_size)
    draw.text((left, top + inset.shape[0] + 3), labels[0], fill="white", font=text)
    draw.text((left, height - border - 3 - text_size), labels[1], fill="white", font=text)
    if flash:
        draw.text((left + inset.shape[1] + 4, top), "HL", fill=MARK, font=text)
    return np.asarray(image)


def frames(renderer: mujoco.Renderer, trajectory: Trajectory, board: Storyboard, goal):
    """The video's frames, one per storyboard entry; ``goal`` is (centre, radius) or None."""
    model = renderer.model
    data = mujoco.MjData(model)
    for i, step in enumerate(board.steps):
        data.qpos[:] = trajectory.qpos[step]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        renderer.update_scene(data, camera=tracking_camera(data.qpos[:3], board.azimuths[i]))
        # The walkway's boxes overlap with coplanar tops, which speckles shadow maps.
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        add_markers(renderer.scene, board, step, goal)
        yield overlay(renderer.render(), board.images[i],
                      (board.inset_label, board.captions[i]), bool(board.flash[i]))


def is_gif(path: Path) -> bool:
    return path.suffix.lower() == ".gif"


@contextlib.contextmanager
def video_writer(path: Path, fps: float):
    """A function that appends a frame (h, w, 3 uint8) to ``path``: a GIF by its suffix, else an
    H.264 MP4 (yuv420p, so even sizes)."""
    if is_gif(path):
        kept = []
        yield lambda frame: kept.append(Image.fromarray(frame).quantize(GIF_COLOURS))
        kept[0].save(path, save_all=True, append_images=kept[1:], duration=round(1000 / fps),
                     loop=0)
        return
    with warnings.catch_warnings(), imageio.get_writer(
            path, format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p",
            macro_block_size=2, quality=7, ffmpeg_log_level="error") as writer:
        # JAX warns of any fork; ffmpeg's is followed by exec and runs no JAX code.
        warnings.filterwarnings("ignore", "os.fork", RuntimeWarning)
        yield writer.append_data


def write_video(path: Path, task: tasks.Task, trajectory: Trajectory, board: Storyboard,
                size: tuple[int, int]) -> int:
    """Render ``board``'s frames of ``trajectory`` in its own world into ``path``; frame count."""
    width, height = size
    goal = task.goal_marker(trajectory.world)
    count = 0
    with mujoco.Renderer(world_model(task, trajectory.world, width, height), height,
                         width) as renderer, video_writer(path, board.fps) as append:
        for frame in frames(renderer, trajectory, board, goal):
            append(frame)
            count += 1
    return count


def output_path(args: argparse.Namespace, evaluation: Evaluation, task: str) -> Path:
    if args.out is not None:
        return args.out
    suffix = ".gif" if args.gif else ".mp4"
    return evaluation.run_dir / f"episode-{evaluation.iteration}-{task}-seed{args.seed}{suffix}"


def argument_problem(args: argparse.Namespace) -> str | None:
    """What is wrong with the options (checked before anything is loaded), or None."""
    for name in ("width", "height", "fps", "max_steps"):
        value = getattr(args, name)
        if value is not None and not value > 0:
            return f"--{name.replace('_', '-')} must be positive (got {value:g})"
    if args.out is not None and args.out.suffix.lower() not in (".mp4", ".gif"):
        return f"cannot write {args.out}: the output must end in .mp4 or .gif"
    if args.gif and args.out is not None and not is_gif(args.out):
        return f"--gif writes a GIF, but the output {args.out} does not end in .gif"
    return None


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m pixels2legs.render", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="run directory, RUN_DIR/checkpoints/<iteration>, or "
                                           "a shipped policy's name (pixels2legs.learn.pretrained)")
    parser.add_argument("--task", choices=tasks.names(), default=None,
                        help="the world to run in (default: the checkpoint's task)")
    parser.add_argument("-o", "--out", type=Path, default=None,
                        help="output .mp4 or .gif (default: "
                             "<run>/episode-<iteration>-<task>-seed<seed>.mp4)")
    parser.add_argument("--gif", action="store_true", help="write a GIF instead of an MP4")
    parser.add_argument("--seed", type=int, default=EVALUATION_SEED,
                        help="world seed: the first episode of evaluate --seed SEED")
    parser.add_argument("--max-steps", type=int, default=None,
                        help="episode length in LL steps (default: the checkpoint's)")
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS,
                        help="frames per second; a frame every round(1 / (fps dt)) LL steps "
                             "keeps the video in real time (default 50)")
    parser.add_argument("--width", type=int, default=640, help="pixels (default 640)")
    parser.add_argument("--height", type=int, default=480, help="pixels (default 480)")
    args = parser.parse_args(argv)
    problem = argument_problem(args)
    if problem:
        sys.exit(f"pixels2legs.render: error: {problem}")
    return args


def load(args: argparse.Namespace) -> tuple[Evaluation, Trainer]:
    """The checkpoint's evaluation and the trainer of the task it is rendered on."""
    evaluation = Evaluation(args.checkpoint)
    return evaluation, evaluation.on(args.task, args.max_steps).trainer


def gl_problem() -> str | None:
    """Why MuJoCo cannot render in this process (a tiny offscreen render is tried), or None."""
    try:
        with mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), 8, 8) as renderer:
            renderer.render()
    except (mujoco.FatalError, RuntimeError, ImportError, OSError) as error:
        backend = os.environ.get("MUJOCO_GL")
        if not backend:
            return gl.GL_TOO_LATE
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        return (f"MUJOCO_GL={backend} does not render here ({reason}); set MUJOCO_GL=egl "
                "or MUJOCO_GL=osmesa, or unset it to let python -m pixels2legs.render choose")
    return None


def gl_description() -> str:
    backend = os.environ.get("MUJOCO_GL")
    return f"MUJOCO_GL={backend}" if backend else "the default OpenGL (glfw)"


def video_size(args: argparse.Namespace, out: Path) -> tuple[int, int]:
    """(width, height); an MP4's (yuv420p) rounded up to even numbers."""
    if is_gif(out):
        return args.width, args.height
    return args.width + args.width % 2, args.height + args.height % 2


def describe(trajectory: Trajectory, hierarchy: rollout.Hierarchy) -> str:
    length = int(trajectory.length)
    decisions = (f"{int(np.sum(trajectory.decided))} HL decisions"
                 if hierarchy.policy.config.hierarchical else "the flat CNN acts every step")
    return (f"return {float(trajectory.episode_return):.3f}, {length} LL steps "
            f"({length * hierarchy.dt:.2f} s), ended: {Reason(int(trajectory.reason)).name.lower()}"
            f", {decisions}")


def main(argv=None) -> Path:
    args = parse_args(argv)
    compile_cache.enable()
    try:
        evaluation, chosen = load(args)
    except ValueError as error:
        sys.exit(f"pixels2legs.render: error: {error}")
    config, hierarchy = chosen.config, chosen.hierarchy
    out = output_path(args, evaluation, config.task)
    problem = gl_problem()
    if problem:
        sys.exit(f"pixels2legs.render: error: {problem}")
    print(f"{args.checkpoint}: {evaluation.config.task} / {config.policy.kind}, iteration "
          f"{evaluation.iteration}; compiling one {config.task} episode of up to "
          f"{config.max_steps} LL steps (on a CPU, a minute or so the first time)", flush=True)
    began = time.perf_counter()
    trajectory = record_episode(hierarchy, evaluation.params, evaluation.normalizer, args.seed)
    print(f"episode of seed {args.seed} ({time.perf_counter() - began:.1f} s): "
          f"{describe(trajectory, hierarchy)}", flush=True)
    board, size = storyboard(trajectory, hierarchy, args.fps), video_size(args, out)
    print(f"rendering {len(board.steps)} frames of {size[0]}x{size[1]} at {board.fps:.3g} fps "
          f"(one per {board.stride} LL steps) with "
          f"{gl_description()}",
          flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    count = write_video(out, chosen.task, trajectory, board, size)
    print(f"wrote {out} ({count} frames)")
    return out


if __name__ == "__main__":
    main()
