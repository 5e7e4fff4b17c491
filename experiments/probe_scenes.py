"""The goal-finding HL on real-style depth images: does it turn away from an obstacle?

    python experiments/probe_scenes.py [CHECKPOINT] [--distances 1.0 1.5 2.5]
        [--goal-ahead 7.0] [--out DIR]

Four scenes from the robot's head camera, standing at the arena's centre and facing +x: open
floor, a pillar ahead to the left, one ahead to the right, and a wall of pillars ahead, each
obstacle at each of ``--distances`` (m from the trunk's centre to the pillar's). MuJoCo
ray-casts each (``camera.reference_depth``) through a D435-like view: 87 degrees wide, 4:3,
planar depth. Each image gets depth noise (sd 0.1% of z squared, z in m), 2% missing pixels,
and no reading where nothing lies within 10 m. Saved as a RealSense tool saves depth (16-bit
PNG, millimetres, 0 where missing), each is read back as ``probe_hl`` reads a camera's file:
cropped to the policy camera's 60 degrees, binned, normalized. The goal is
straight ahead (``--goal-ahead`` m), so any turn comes from the image. Each command is then held
1 s from standing by the policy's own LL (``latent.walk``). Its turn (rad, + left) says
where the HL steers. A side obstacle counts as avoided when the scene turns further away from
it than the open floor does.

Writes ``DIR/<distance>/<scene>.png``, ``DIR/probe-<distance>.png`` (``probe_hl``'s figure)
and ``DIR/probe.json``.
The default is the shipped goal policy (``pixels2legs.learn.pretrained``, 62% of 768 fresh
goals); ``probe.json`` names its iteration.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import jax
import numpy as np
from common import machine, REPO
from PIL import Image

from pixels2legs.apps import latent, probe_hl
from pixels2legs.envs import camera, maze
from pixels2legs.learn.evaluation import Evaluation

DEFAULT = "goal"  # the shipped goal policy's name
WIDE = camera.CameraConfig(resolution=128, fov_deg=87.0, max_range=10.0)  # a D435's width
ROWS = 96  # of WIDE's 128: the 4:3 image's height at square pixels
SIDE = 0.35  # m, a side obstacle's centre off the line ahead


def scene_pillars(scene: str, size: float, ahead: float) -> list[tuple[float, float]]:
    """Pillar centres (x, y) of a scene with its obstacle ``ahead`` m away, the robot at the
    origin facing +x."""
    if scene == "open":
        return []
    if scene in ("pillar left", "pillar right"):
        return [(ahead, SIDE if scene == "pillar left" else -SIDE)]
    return [(ahead, y) for y in np.arange(-2.0, 2.0 + 1e-6, size)]  # "wall ahead"


SCENES = ("open", "pillar left", "pillar right", "wall ahead")


def cast(task, scene: str, ahead: float, rng: np.random.Generator) -> np.ndarray:
    """The scene's real-style (ROWS, 128) planar depth in metres, NaN where missing."""
    w, qpos = task.sample_world(jax.random.key(0))
    qpos = np.array(qpos)
    qpos[:2], qpos[3:7] = 0.0, (1.0, 0.0, 0.0, 0.0)  # at the centre, facing +x
    geom_pos = np.array(w.geom_pos)
    geom_pos[task.pillars, :2] = 100.0  # out of sight
    for i, xy in enumerate(scene_pillars(scene, task.config.pillar_size, ahead)):
        geom_pos[task.pillars[i], :2] = xy
    depth = camera.reference_depth(task.model, geom_pos, np.array(w.geom_quat), qpos,
                                   task.head, WIDE)
    top = (WIDE.resolution - ROWS) // 2
    depth = depth[top:top + ROWS].copy()
    depth[depth >= WIDE.max_range] = np.nan
    depth += rng.normal(0.0, 1.0, depth.shape) * 1e-3 * depth ** 2
    depth[rng.random(depth.shape) < 0.02] = np.nan
    return depth


def save_png_millimetres(path: Path, depth: np.ndarray) -> None:
    """Depth in metres (NaN where missing) as a 16-bit PNG in millimetres, 0 where missing."""
    millimetres = np.round(np.nan_to_num(depth, nan=0.0) * 1000.0)
    Image.fromarray(np.clip(millimetres, 0, 65535).astype(np.uint16)).save(path)


def turns(evaluation: Evaluation, commands: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(turn in rad, + left; metres ahead) of each command held 1 s by the policy's LL."""
    walked = latent.walk(evaluation, commands, 1.0)
    return np.asarray(walked.yaw)[:, -1], np.asarray(walked.xy)[:, -1, 0]


def verdicts(turn: dict[str, float]) -> dict[str, bool]:
    """Whether each side obstacle turns the robot further away from it than open floor."""
    return {"pillar left: turns right of open": turn["pillar left"] < turn["open"],
            "pillar right: turns left of open": turn["pillar right"] > turn["open"]}


def probe_at(evaluation: Evaluation, ahead: float, goal_ahead: float, out: Path,
             rng: np.random.Generator) -> dict:
    """Every scene with its obstacle ``ahead`` m away: saved, probed, drawn, its command held."""
    task = evaluation.trainer.task
    folder = out / f"{ahead:g}"
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / f"{scene.replace(' ', '-')}.png" for scene in SCENES]
    for path, scene in zip(paths, SCENES):
        save_png_millimetres(path, cast(task, scene, ahead, rng))
    originals = [probe_hl.read_depth(path) for path in paths]
    images = np.stack([probe_hl.prepare_depth(d, task.camera, WIDE.fov_deg, str(path))
                       for d, path in zip(originals, paths)])
    result = probe_hl.probe(evaluation, images, [goal_ahead, 0.0, 1.0, 0.0])
    turn, forward = turns(evaluation, result["command"])
    probe_hl.draw(paths, originals, images, result, out / f"probe-{ahead:g}.png")
    rows = {scene: {"command": [round(float(c), 3) for c in result["command"][i]],
                    "duration_s": float(result["duration_s"][i]),
                    "turn_rad_in_1s": round(float(turn[i]), 3),
                    "ahead_m_in_1s": round(float(forward[i]), 3)}
            for i, scene in enumerate(SCENES)}
    return {"scenes": rows, "avoids": verdicts({s: rows[s]["turn_rad_in_1s"] for s in SCENES})}


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", nargs="?", default=None, help=f"default: {DEFAULT}")
    p.add_argument("--distances", type=float, nargs="+", default=[1.0, 1.5, 2.5],
                   help="m from the robot to each obstacle")
    p.add_argument("--goal-ahead", type=float, default=7.0, help="m, the goal straight ahead")
    p.add_argument("--out", type=Path, default=REPO / "experiments/results/probe_scenes")
    args = p.parse_args(argv)
    checkpoint = args.checkpoint or DEFAULT
    evaluation = Evaluation(checkpoint)
    if evaluation.config.task != "goal" or evaluation.config.task_frame != "robot":
        p.error(f"{checkpoint} is not a goal-finding policy with --task-frame robot")
    evaluation = evaluation.on(pillars=maze.MazeConfig.num_pillars)  # pillars to place
    rng = np.random.default_rng(0)
    command = shlex.join(["python", "experiments/probe_scenes.py",
                          *(sys.argv[1:] if argv is None else argv)])
    out = {"command": command, **machine(), "checkpoint": checkpoint,
           "iteration": evaluation.iteration,
           "goal_ahead_m": args.goal_ahead,
           "distances": {f"{d:g}": probe_at(evaluation, d, args.goal_ahead, args.out, rng)
                         for d in args.distances}}
    (args.out / "probe.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
