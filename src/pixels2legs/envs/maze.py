"""The pillar maze (traversal) and the goal-finding task in the same maze.

A walled ``arena`` x ``arena`` m square (walls ``wall_thickness`` thick) holds ``num_pillars``
square box pillars of side ``pillar_size``, drawn uniformly inside the walls with centres at
least ``min_spacing`` apart, none within ``clearance`` m of the start (the origin) or of any of
the four corner goals. Pillars are placed by dart throwing: a candidate that breaks a rule is
dropped and another drawn until all are placed, so no two ever overlap. The robot starts at the
origin with a heading drawn uniformly.

Pillars and walls do not collide in the physics: touching one ends the episode, tested on the
geometry (the robot's footprint, a ``footprint`` rectangle around the trunk, against every
pillar box and the walls). The rays see the same boxes.

Maze traversal reward: f(|x(t)| - |x(t-1)|), moving away from the origin.
Goal finding: the goal is one of the corners (``goal_inset`` m in from the walls), drawn per
episode; reward w f(|x(t-1) - g| - |x(t) - g|) + (1 - w) f(|x(t)| - |x(t-1)|) with
w = |x(t)| / |g| clipped to [0, 1] (past |g| the paper's formula would make the traversal term
negative). ``goal_reward="progress"`` (an option, not the paper's) holds w at 1, so the
reward is the progress towards the goal from the first step: the paper's w pays for walking away
from the start in any direction while near it, where a goal behind asks for a turn.
The episode ends with success within ``goal_radius`` m of the goal. With
``goal_distance`` (an option for the open arena, not the paper's) the goal lies that far from the
start in a uniformly drawn direction instead: near goals all around ask the LL to turn both ways.
HL task input (``task_frame``): "world", the default, is (x, y, cos yaw, sin yaw) with x, y the
robot's position relative to the origin (traversal) or the goal, in world axes. "robot" (an
option, not the paper's reading) gives the target as the robot sees it: how far it lies ahead and
to the left, and the cos and sin of its bearing. The HL's last layer is linear in its task input,
so only the robot frame lets it turn towards a goal in any corner: in world axes the bearing is
a product of position and heading.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from flax import struct

from pixels2legs.envs import camera, robot, task, world
from pixels2legs.envs.world import Reason, World


TASK_FRAMES = ("world", "robot")
GOAL_REWARDS = ("paper", "progress")  # goal finding's weight w: |x(t)| / |g|, or 1


@dataclasses.dataclass(frozen=True)
class MazeConfig:
    arena: float = 13.0  # m, inside of the walls
    wall_thickness: float = 0.1
    wall_height: float = 1.0
    num_pillars: int = 40
    pillar_size: float = 0.4  # m, side of the square pillar
    pillar_height: float = 1.0
    min_spacing: float = 1.2  # m between pillar centres
    clearance: float = 1.0  # m kept free around the start and the corner goals
    goal_inset: float = 1.0  # m from each wall to a corner goal
    goal_radius: float = 0.5
    footprint: tuple[float, float] = (0.34, 0.2)  # half length, half width of the robot (m)
    goal_distance: float | None = None  # m from the start, any direction (None: a corner)
    max_steps: int = world.MAX_STEPS
    camera: camera.CameraConfig = camera.CameraConfig(pitch_deg=0.0)
    task_frame: str = "world"  # axes of the HL's task input: "world" or "robot"
    goal_reward: str = "paper"  # goal finding's weight on the goal term: one of GOAL_REWARDS

    def __post_init__(self):
        for name, value, choices in (("task frame", self.task_frame, TASK_FRAMES),
                                     ("goal reward", self.goal_reward, GOAL_REWARDS)):
            if value not in choices:
                raise ValueError(f"{name} {value!r} is not one of {', '.join(choices)}")
        area = (self.arena - self.pillar_size) ** 2
        packed = self.num_pillars * math.pi * (self.min_spacing / 2) ** 2
        if packed > 0.4 * area:  # dart throwing stalls near a packing fraction of 0.55
            raise ValueError(f"{self.num_pillars} pillars {self.min_spacing} m apart do not fit "
                             f"the {self.arena} m arena; use fewer pillars or a smaller spacing")
        if self.num_pillars < 0:
            raise ValueError("num_pillars must not be negative")
        self._check_goal_distance()

    def _check_goal_distance(self) -> None:
        if self.goal_distance is None:
            return
        farthest = self.arena / 2 - self.goal_inset
        if not 0 < self.goal_distance <= farthest:
            raise ValueError(f"goal distance {self.goal_distance} m must lie in (0, {farthest}] "
                             f"to keep the goal {self.goal_inset} m inside the walls")
        if self.num_pillars:
            raise ValueError(f"goal distance {self.goal_distance} m: such goals are not kept "
                             f"clear of pillars; use an open arena (0 pillars, not "
                             f"{self.num_pillars})")

    @property
    def corners(self) -> np.ndarray:
        c = self.arena / 2 - self.goal_inset
        return np.array([[c, c], [-c, c], [-c, -c], [c, -c]])


def build_model(config: MazeConfig) -> mujoco.MjModel:
    spec = task.robot_spec()
    task.add_world_materials(spec)
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.1],
                            material="floor", group=0, friction=[0.8, 0.02, 0.01])
    half, t, h = config.arena / 2, config.wall_thickness / 2, config.wall_height / 2
    walls = [(half + t, 0, t, half + 2 * t), (-half - t, 0, t, half + 2 * t),
             (0, half + t, half, t), (0, -half - t, half, t)]
    for i, (x, y, sx, sy) in enumerate(walls):
        task.add_box(spec, f"maze_wall_{i}", (sx, sy, h), (x, y, h), collides=False)
    side = config.pillar_size / 2
    for i in range(config.num_pillars):
        task.add_box(spec, f"maze_pillar_{i:02d}", (side, side, config.pillar_height / 2),
                      (0, 0, config.pillar_height / 2), collides=False)
    return task.compile_world(spec)


@struct.dataclass
class _Darts:
    rng: jax.Array
    centres: jax.Array  # (N, 2)
    count: jax.Array


def place_pillars(config: MazeConfig, rng) -> jax.Array:
    """Pillar centres (N, 2) obeying the spacing and clearance rules (dart throwing)."""
    n = config.num_pillars
    if n == 0:
        return jnp.zeros((0, 2))
    limit = config.arena / 2 - config.pillar_size / 2
    keep_out = np.concatenate([np.zeros((1, 2)), config.corners])
    keep_out_radius = config.clearance + config.pillar_size / math.sqrt(2)

    def throw(darts: _Darts) -> _Darts:
        rng, key = jax.random.split(darts.rng)
        candidates = jax.random.uniform(key, (4 * n, 2), minval=-limit, maxval=limit)

        def consider(state, p):
            centres, count = state
            clear = jnp.min(jnp.linalg.norm(keep_out - p, axis=-1)) >= keep_out_radius
            gaps = jnp.linalg.norm(centres - p, axis=-1)
            spaced = jnp.all((gaps >= config.min_spacing) | (jnp.arange(n) >= count))
            accept = clear & spaced & (count < n)
            centres = jnp.where(accept, centres.at[jnp.minimum(count, n - 1)].set(p), centres)
            return (centres, count + accept), None

        (centres, count), _ = jax.lax.scan(consider, (darts.centres, darts.count), candidates)
        return _Darts(rng, centres, count)

    start = _Darts(rng, jnp.zeros((n, 2)), jnp.int32(0))
    return jax.lax.while_loop(lambda d: d.count < n, throw, start).centres


def footprint_radius(yaw, half_extents, axes):
    """Half width of the robot's rectangle projected on each of ``axes`` (K, 2)."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    return (half_extents[0] * jnp.abs(axes @ jnp.array([c, s]))
            + half_extents[1] * jnp.abs(axes @ jnp.array([-s, c])))


def footprint_hits_box(centre, yaw, half_extents, box_centre, box_half):
    """Separating-axis test: the robot's rectangle against an axis-aligned square."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    axes = jnp.array([[1.0, 0.0], [0.0, 1.0], [c, s], [-s, c]])
    box_radius = box_half * (jnp.abs(axes[:, 0]) + jnp.abs(axes[:, 1]))
    gap = jnp.abs(axes @ (box_centre - centre))
    return jnp.all(gap <= footprint_radius(yaw, half_extents, axes) + box_radius)


def target_in_robot_frame(offset, yaw):
    """(ahead, left, cos bearing, sin bearing) of a target ``offset`` (world axes) away from a
    robot facing ``yaw``; the bearing's cos and sin are zero where the target is reached."""
    c, s = jnp.cos(yaw), jnp.sin(yaw)
    ahead_left = jnp.stack([c * offset[0] + s * offset[1], -s * offset[0] + c * offset[1]])
    distance = jnp.linalg.norm(ahead_left)
    bearing = ahead_left / jnp.maximum(distance, 1e-6)
    return jnp.concatenate([ahead_left, bearing])


class Maze(task.Task):
    name = "maze"
    task_obs_dim = 4
    rule_goal_gain = 0.0  # how hard the free-space HL start (learn.hl_rule) turns to the target

    def __init__(self, config: MazeConfig = MazeConfig()):
        super().__init__(config, build_model(config))
        self.footprint = config.footprint
        self.pillars = np.array(world.world_geom_ids(self.model, "maze_pillar_"), dtype=int)

    def sample_world(self, rng):
        k_pillars, k_heading, k_goal = jax.random.split(rng, 3)
        centres = place_pillars(self.config, k_pillars)
        pos = jnp.asarray(self.mx.geom_pos).at[self.pillars, :2].set(centres)
        goal = self.draw_goal(k_goal)
        qpos = jnp.asarray(robot.standing_qpos(self.model))
        yaw = jax.random.uniform(k_heading, (), maxval=2 * math.pi)
        qpos = qpos.at[3:7].set(world.heading_quat(yaw))
        return World(geom_pos=pos, geom_quat=jnp.asarray(self.mx.geom_quat), goal=goal), qpos

    def draw_goal(self, rng) -> jax.Array:
        """One of the four corner goals."""
        return jnp.asarray(self.config.corners)[jax.random.randint(rng, (), 0, 4)]

    def origin(self, w: World):
        return jnp.zeros(2)

    def task_observation(self, data, w):
        yaw = robot.trunk_yaw(data)
        relative = robot.trunk_xy(data) - self.origin(w)
        if self.config.task_frame == "robot":
            return target_in_robot_frame(-relative, yaw)
        return jnp.concatenate([relative, jnp.stack([jnp.cos(yaw), jnp.sin(yaw)])])

    def collided(self, data, w) -> jax.Array:
        return self.touches(robot.trunk_xy(data), robot.trunk_yaw(data), w)

    def touches(self, xy, yaw, w: World) -> jax.Array:
        """Whether the robot's footprint at ``xy`` facing ``yaw`` touches a pillar or a wall."""
        half = jnp.asarray(self.config.footprint)
        hits = jax.vmap(footprint_hits_box, (None, None, None, 0, None))(
            xy, yaw, half, w.geom_pos[self.pillars, :2], self.config.pillar_size / 2)
        reach = footprint_radius(yaw, half, jnp.eye(2))
        walls = jnp.any(jnp.abs(xy) + reach >= self.config.arena / 2)
        return jnp.any(hits) | walls

    def traversal_reward(self, before, after):
        r0 = jnp.linalg.norm(robot.trunk_xy(before))
        r1 = jnp.linalg.norm(robot.trunk_xy(after))
        return world.capped(r1 - r0)

    def reward(self, before, after, w):
        return self.traversal_reward(before, after)

    def termination(self, data, w):
        return world.first_reason((self.collided(data, w), Reason.COLLISION),
                                  (world.lost_balance(data), Reason.FELL))

    def metrics(self, data, w, reason):
        xy = robot.trunk_xy(data)
        return world.Metrics(progress=jnp.linalg.norm(xy),
                             distance_to_goal=jnp.linalg.norm(xy - w.goal), reason=reason)

    def view_limits(self, path=None):
        extent = self.config.arena / 2 + 0.3
        return (-extent, extent), (-extent, extent)


class Goal(Maze):
    name = "goal"
    success_reason = Reason.GOAL
    rule_goal_gain = 1.0

    def goal_marker(self, w: World):
        return w.goal, self.config.goal_radius

    def draw_goal(self, rng) -> jax.Array:
        """A corner goal, or with ``goal_distance`` one that far from the start in any
        direction."""
        if self.config.goal_distance is None:
            return super().draw_goal(rng)
        angle = jax.random.uniform(rng, (), maxval=2 * math.pi)
        return self.config.goal_distance * jnp.stack([jnp.cos(angle), jnp.sin(angle)])

    def origin(self, w: World):
        return w.goal

    def goal_weight(self, after, w: World) -> jax.Array:
        """w, the goal term's share of the reward: the paper's |x(t)| / |g| (clipped to [0, 1]),
        or 1 with ``goal_reward="progress"``."""
        if self.config.goal_reward == "progress":
            return jnp.ones(())
        return jnp.clip(jnp.linalg.norm(robot.trunk_xy(after)) / jnp.linalg.norm(w.goal), 0, 1)

    def reward(self, before, after, w):
        d0 = jnp.linalg.norm(robot.trunk_xy(before) - w.goal)
        d1 = jnp.linalg.norm(robot.trunk_xy(after) - w.goal)
        weight = self.goal_weight(after, w)
        return weight * world.capped(d0 - d1) + (1 - weight) * self.traversal_reward(before, after)

    def termination(self, data, w):
        reached = jnp.linalg.norm(robot.trunk_xy(data) - w.goal) < self.config.goal_radius
        return world.first_reason((reached, Reason.GOAL),
                                  (self.collided(data, w), Reason.COLLISION),
                                  (world.lost_balance(data), Reason.FELL))
