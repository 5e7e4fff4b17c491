"""Where does a goal policy fail: by the goal's bearing at the start, and by whether the straight
line to the goal is clear?

    python experiments/goal_bearing.py CHECKPOINT [--episodes 64] [--pillars 40]
        [--goal-reward paper] [--turn-first RAD] [--flank-reflex M] [--camera-fov DEG]

Runs the checkpoint's own HL and LL on the evaluation worlds (``evaluate``'s seed) and prints one
JSON line: success, collisions and mean return (the paper's reward unless ``--goal-reward``
names another) in five bins of the goal's bearing from the start heading (behind to the right,
right, ahead, left, behind to the left), and the same where the straight line from the start
to the goal's disc meets no pillar (a strip ``--strip`` m wide) or does. Under ``ends``, for each
way of ending (goal, collision, time limit, fell): when (s), after how far a walk (m), how far
from the goal (m), and at what angle between the last 0.5 s of walking and the goal (degrees),
as 10th, 50th and 90th percentiles. Under ``facing``, per bearing bin: how many episodes come to
walk within 30 degrees of the goal (over 0.5 s), and after how many seconds (percentiles).
Under ``hits``, for the collisions: how many end at a wall, and for the rest where the nearest
pillar lay from the trunk's heading at the last HL block: ahead (within half the camera's
field of view), beside (up to 90 degrees) or behind; and for those beside, how many were never
in view (the pillar's centre within the view and the camera's range of the lens at a block
start) and how many seconds before the end they last were.

``--turn-first RAD`` overrules the learned HL while the goal lies more than RAD off the
heading: the LL then holds its sharpest turn towards it (``oracle_hl.with_turn_first``): what
turning round sooner, blind, gives this policy. ``--flank-reflex M`` overrules it while a
pillar lies within M m beside the trunk, out of the camera's view: the LL then holds its
sharpest turn away from it (``oracle_hl.with_flank_reflex``), what knowing of the pillar
being passed would give. ``--camera-fov DEG`` shows the trained HL a camera of that field of
view instead of its own (the image keeps its size): whether a wider view would serve it
without retraining.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

import goal_paths
import oracle_hl
from pixels2legs.envs import maze, world
from pixels2legs.envs.world import Reason
from pixels2legs.learn.evaluation import EVALUATION_SEED, Evaluation

BINS = (("right behind", -math.pi, -2.0), ("right", -2.0, -0.6), ("ahead", -0.6, 0.6),
        ("left", 0.6, 2.0), ("left behind", 2.0, math.pi))


def wrapped(angle):
    """``angle`` (rad) wrapped to (-pi, pi]."""
    return np.angle(np.exp(1j * angle))


def direction(vectors):
    """The heading (rad) of each (x, y) in the last axis."""
    return np.arctan2(vectors[..., 1], vectors[..., 0])


def degrees_between(a, b):
    """Degrees between headings ``a`` and ``b`` (rad), in [0, 180]."""
    return np.degrees(np.abs(wrapped(a - b)))


def in_bin(bearings, low: float, high: float):
    """Whether each bearing lies in [low, high), or [low, pi] for the last bin."""
    return (bearings >= low) & ((bearings < high) | (high == math.pi))


def percentiles(values, digits: int = 2) -> list[float]:
    """The 10th, 50th and 90th percentiles of ``values``, rounded."""
    return [round(float(q), digits) for q in np.percentile(values, [10, 50, 90])]


def start_bearings(goals, yaws) -> np.ndarray:
    """The goal's bearing (rad, + left) from each start heading; the robot starts at the origin."""
    return wrapped(direction(goals) - yaws)


def line_clear(goals, pillars, pillar_half: float, goal_radius: float, strip: float):
    """Whether a strip ``strip`` m wide from the origin to each goal's disc misses every pillar
    (a pillar counts as a disc of radius ``pillar_half``)."""
    distance = np.linalg.norm(goals, axis=1)
    unit = goals / distance[:, None]
    along = np.einsum("ekd,ed->ek", pillars, unit)
    aside = np.abs(pillars[..., 0] * unit[:, None, 1] - pillars[..., 1] * unit[:, None, 0])
    reach = (along > -pillar_half) & (along < (distance - goal_radius)[:, None] + pillar_half)
    return ~np.any(reach & (aside < strip / 2 + pillar_half), axis=1)


def breakdown(reasons, returns, bearings, clear) -> dict:
    """Episodes, success, collisions and mean return per bearing bin and by the line's
    clearance."""
    def tally(mask) -> dict:
        return {"episodes": int(mask.sum()), "success": int((goal & mask).sum()),
                "collisions": int((hit & mask).sum()),
                "return": round(float(returns[mask].mean()), 3) if mask.any() else None}

    goal, hit = reasons == Reason.GOAL, reasons == Reason.COLLISION
    out = {name: tally(in_bin(bearings, low, high)) for name, low, high in BINS}
    return {**out, "line clear": tally(clear), "line blocked": tally(~clear)}


ENDS = (("goal", Reason.GOAL), ("collision", Reason.COLLISION),
        ("time limit", Reason.TIME_LIMIT), ("fell", Reason.FELL))


def walked_marks(path: np.ndarray) -> np.ndarray:
    """The rows of one episode's (blocks, 4) trace up to its end (NaN after it)."""
    return path[~np.isnan(path[:, 0])]


def walked_xy(path: np.ndarray) -> np.ndarray:
    """The (x, y) of one episode's (blocks, 4) trace up to its end."""
    return walked_marks(path)[:, :2]


def last_walk(xy: np.ndarray, window: int) -> np.ndarray:
    """The displacement over the last ``window`` blocks of a walk."""
    return xy[-1] - xy[max(0, len(xy) - 1 - window)]


def path_end(path: np.ndarray, goal: np.ndarray, window: int) -> tuple[float, float, float]:
    """(m walked, m left to the goal, degrees between the walk of the last ``window`` blocks
    and the goal) of one episode's (blocks, 4) trace, NaN after its end."""
    xy = walked_xy(path)
    walked = float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)))
    to_goal = goal - xy[-1]
    angle = degrees_between(direction(last_walk(xy, window)), direction(to_goal))
    return walked, float(np.linalg.norm(to_goal)), float(angle)


def ends(reasons, seconds, paths, goals, window: int) -> dict:
    """Per way of ending: episodes, and the 10th, 50th and 90th percentiles of its seconds, m
    walked, m left to the goal and the angle between the last walk and the goal."""
    shapes = np.array([path_end(path, goal, window) for path, goal in zip(paths, goals)])
    columns = {"seconds": seconds, "walked": shapes[:, 0], "left": shapes[:, 1],
               "angle": shapes[:, 2]}
    out = {}
    for name, reason in ENDS:
        mask = reasons == reason
        out[name] = {"episodes": int(mask.sum()), **{
            key: percentiles(values[mask]) for key, values in columns.items() if mask.any()}}
    return out


def facing_seconds(path: np.ndarray, goal: np.ndarray, window: int, block_s: float,
                   within: float = 30.0) -> float:
    """When (s) one episode's walk over the last ``window`` blocks first heads within
    ``within`` degrees of the goal; NaN if it never does."""
    xy = walked_xy(path)
    move, to_goal = xy[window:] - xy[:-window], goal - xy[window:]
    walking = np.linalg.norm(move, axis=1) > 1e-3
    angle = degrees_between(direction(move), direction(to_goal))
    hits = np.flatnonzero(walking & (angle < within))
    return float((hits[0] + window) * block_s) if hits.size else math.nan


def facing(bearings, seconds) -> dict:
    """Per bearing bin: episodes, how many came to face the goal, and the percentiles of when."""
    out = {}
    for name, low, high in BINS:
        times = seconds[in_bin(bearings, low, high)]
        faced = times[~np.isnan(times)]
        out[name] = {"episodes": int(times.size), "faced": int(faced.size),
                     **({"seconds": percentiles(faced)} if faced.size else {})}
    return out


def nearest_pillar(path: np.ndarray, pillars: np.ndarray, pillar_half: float,
                   arena_half: float) -> int | None:
    """The index of the pillar nearest one episode's end; None where a wall is nearer than
    every pillar's face."""
    end = walked_xy(path)[-1]
    distance = np.linalg.norm(pillars - end, axis=1)
    if arena_half - np.max(np.abs(end)) < distance.min() - pillar_half:
        return None
    return int(np.argmin(distance))


def pillar_bearings(path: np.ndarray, pillar: np.ndarray) -> np.ndarray:
    """Degrees between the trunk's heading and ``pillar`` at each block start of one episode's
    trace, up to its end."""
    marks = walked_marks(path)
    return degrees_between(direction(pillar - marks[:, :2]), marks[:, 3])


def last_seen(path: np.ndarray, pillar: np.ndarray, view_half: float, reach: float,
              block_s: float, lens_ahead: float = 0.0) -> float:
    """Seconds between the last block start at which ``pillar``'s centre lay in view (within
    ``view_half`` degrees of the heading and ``reach`` m of the lens, ``lens_ahead`` m in front
    of the trunk's centre) and the end of one episode's trace; NaN if it never did."""
    marks = walked_marks(path)
    lens = marks[:, :2] + lens_ahead * np.stack([np.cos(marks[:, 3]), np.sin(marks[:, 3])], 1)
    near = np.linalg.norm(pillar - lens, axis=1) <= reach
    off = degrees_between(direction(pillar - lens), marks[:, 3])
    seen = np.flatnonzero(near & (off <= view_half))
    return float((len(marks) - 1 - seen[-1]) * block_s) if seen.size else math.nan


def hits(degrees, seen_s, view_half: float) -> dict:
    """Collisions at a wall (``degrees`` NaN), and at a pillar ahead (within ``view_half``
    degrees of the heading at the last block start), beside (up to 90 degrees) or behind; for
    those beside, how many were never in view and how long before the end they last were."""
    pillar = ~np.isnan(degrees)
    beside = pillar & (degrees > view_half) & (degrees <= 90)
    seen = beside & ~np.isnan(seen_s)
    return {"wall": int((~pillar).sum()), "ahead": int((pillar & (degrees <= view_half)).sum()),
            "beside": int(beside.sum()), "behind": int((pillar & (degrees > 90)).sum()),
            **({"degrees": percentiles(degrees[pillar], 1)} if pillar.any() else {}),
            "beside never seen": int((beside & ~seen).sum()),
            **({"beside last seen s": percentiles(seen_s[seen])} if seen.any() else {})}


def collision_hits(paths, pillars, reasons, task, block_s: float) -> dict:
    """``hits`` of every collision: its nearest pillar's bearing from the heading at the last
    block start, and when it was last in the camera's view."""
    camera, half = task.config.camera, task.config.pillar_size / 2
    lens_ahead = float(task.model.site_pos[world.head_site(task.model)][0])
    rows = []  # (degrees off the heading, seconds since in view) of each collision
    for path, pillar_xy in zip(paths[reasons == Reason.COLLISION],
                               pillars[reasons == Reason.COLLISION]):
        index = nearest_pillar(path, pillar_xy, half, task.config.arena / 2)
        rows.append((math.nan, math.nan) if index is None else (
            float(pillar_bearings(path, pillar_xy[index])[-1]),
            last_seen(path, pillar_xy[index], camera.fov_deg / 2, camera.max_range, block_s,
                      lens_ahead)))
    degrees, seen_s = np.array(rows, float).reshape(-1, 2).T
    return hits(degrees, seen_s, camera.fov_deg / 2)


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", help="a goal-finding checkpoint or shipped policy")
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--pillars", type=int, default=40)
    parser.add_argument("--strip", type=float, default=0.4, help="m, the robot's width")
    parser.add_argument("--goal-reward", choices=maze.GOAL_REWARDS, default="paper",
                        help="the reward the returns are counted in")
    parser.add_argument("--turn-first", type=float, default=None, metavar="RAD",
                        help="turn on the spot first while the goal is more than RAD off")
    parser.add_argument("--flank-reflex", type=float, default=None, metavar="M",
                        help="turn away from a pillar within M m beside the trunk (out of view)")
    parser.add_argument("--camera-fov", type=float, default=None, metavar="DEG",
                        help="show the trained HL a camera of this field of view instead")
    return parser.parse_args(argv)


def scored_policy(args) -> tuple[Evaluation, dict]:
    """The checkpoint's evaluation on goal finding (its camera replaced with ``--camera-fov``,
    its HL overruled with ``--turn-first`` and ``--flank-reflex``), and what was changed."""
    scored = Evaluation(args.checkpoint).on("goal", pillars=args.pillars,
                                            goal_reward=args.goal_reward)
    changed = {}
    if args.camera_fov is not None:
        scored = oracle_hl.with_camera(scored, args.camera_fov)
        changed["camera_fov_deg"] = args.camera_fov
    if args.turn_first is not None:
        scored, right, left = oracle_hl.with_turn_first(scored, args.turn_first)
        changed["turn_first"] = {"off_rad": args.turn_first, "right": right, "left": left}
    if args.flank_reflex is not None:
        scored, right, left = oracle_hl.with_flank_reflex(scored, args.flank_reflex)
        changed["flank_reflex"] = {"reach_m": args.flank_reflex, "right": right, "left": left}
    return scored, changed


def main(argv=None) -> None:
    args = parse_args(argv)
    task, worlds, yaws = goal_paths.evaluation_worlds(args.pillars, args.episodes)
    goals = np.asarray(worlds.goal)[:, :2]
    pillars = np.asarray(worlds.geom_pos[:, task.pillars, :2])
    half = task.config.pillar_size / 2
    clear = line_clear(goals, pillars, half, task.config.goal_radius, args.strip)
    scored, changed = scored_policy(args)
    episodes = scored.run(args.episodes, EVALUATION_SEED)
    reasons = np.asarray(episodes.reason).reshape(-1)
    returns = np.asarray(episodes.returns).reshape(-1)
    hierarchy = scored.trainer.hierarchy
    seconds = np.asarray(episodes.length).reshape(-1) * hierarchy.dt
    block_s = hierarchy.schedule.block * hierarchy.dt
    window = max(1, round(0.5 / block_s))  # the last 0.5 s
    paths, bearings = np.asarray(episodes.path)[0], start_bearings(goals, yaws)
    faced = np.array([facing_seconds(path, goal, window, block_s)
                      for path, goal in zip(paths, goals)])
    print(json.dumps({"checkpoint": args.checkpoint, "pillars": args.pillars,
                      "goal_reward": args.goal_reward, "episodes": args.episodes, **changed,
                      **breakdown(reasons, returns, bearings, clear),
                      "ends": ends(reasons, seconds, paths, goals, window),
                      "facing": facing(bearings, faced),
                      "hits": collision_hits(paths, pillars, reasons, hierarchy.task,
                                             block_s)}))


if __name__ == "__main__":
    main()
