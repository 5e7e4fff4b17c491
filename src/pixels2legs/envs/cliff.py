"""The curved cliff: a raised walkway whose edges follow a curve drawn anew every episode.

The robot starts at the origin facing +x on the top surface (z = 0) of a walkway ``width`` wide
whose centre line is y = c(x); beyond both edges the ground drops ``drop`` metres. The walkway is
a chain of overlapping boxes along chords of ``segment_length`` of arc length of the curve:
the feet collide with these boxes, the depth rays see them, and the "on the walkway" test reads
them, so a robot that steps off really falls.

Curves: c(x) = s * sum_k a_k (1 - cos(omega_k (x - x0))) for x > x0 = ``straight_start`` and
0 before, so the walkway starts straight and level with the robot; ``num_waves`` terms, |a_k|
uniform in ``amplitude`` with a random sign, 2 pi / omega_k uniform in ``wavelength``. The scale
s <= 1 shrinks a draw whose |c''| (which bounds the curvature) would pass ``max_curvature``:
curvature lies in [0, max_curvature] 1/m.

Reward: f(x(t) - x(t-1)), f capping at v_cap = 0.002 m per step. The episode ends when the robot
loses balance (trunk below 0.25 m or |roll|, |pitch| above 0.8 rad: ``world``), reported as
OFF_CLIFF where a foot is below the top surface or the trunk is past the edge, and after
``max_steps``.
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from pixels2legs.envs import camera, robot, task, world
from pixels2legs.envs.world import Reason, World


@dataclasses.dataclass(frozen=True)
class CliffConfig:
    width: float = 1.2  # m, walkway width
    drop: float = 2.0  # m from the top surface to the ground below
    segment_length: float = 1.0  # m of arc length per box
    x_range: tuple[float, float] = (-1.5, 15.5)  # m of x the walkway covers
    num_waves: int = 2
    amplitude: tuple[float, float] = (0.25, 1.0)  # m
    wavelength: tuple[float, float] = (8.0, 20.0)  # m
    straight_start: float = 1.0  # m: the curve bends only beyond this x
    max_curvature: float = 0.5  # 1/m (turn radius at least 2 m)
    contact_pairs: int = 8  # foot-box pairs MJX keeps per step, nearest first (max_geom_pairs)
    max_steps: int = world.MAX_STEPS
    camera: camera.CameraConfig = camera.CameraConfig(pitch_deg=35.0)

    def __post_init__(self):
        if self.width <= 0.4:
            raise ValueError(f"cliff width {self.width} m is too narrow for the robot (> 0.4)")
        if self.contact_pairs < 1:
            raise ValueError(f"cliff contact_pairs {self.contact_pairs} must be at least 1")
        if self.x_range[0] > -0.5 or self.x_range[1] <= self.x_range[0] + self.segment_length:
            raise ValueError(f"cliff x_range {self.x_range} must start behind the robot (<= -0.5)")

    @property
    def segment_half_length(self) -> float:
        """Half length of a box: half a segment plus an overlap that closes the outside of a
        bend of the largest curvature."""
        return self.segment_length / 2 + 0.5 * self.width * self.max_curvature

    @property
    def max_slope(self) -> float:
        """An upper bound of |c'(x)| over the curve family."""
        return self.num_waves * self.amplitude[1] * 2 * math.pi / self.wavelength[0]

    @property
    def num_segments(self) -> int:
        """Boxes enough to cover x_range along the longest possible curve."""
        span = self.x_range[1] - self.x_range[0]
        return int(math.ceil(span * math.sqrt(1 + self.max_slope ** 2) / self.segment_length))


def build_model(config: CliffConfig) -> mujoco.MjModel:
    spec = task.robot_spec()
    task.add_world_materials(spec)
    half = (config.segment_half_length, config.width / 2, 0.25)
    for i in range(config.num_segments):
        task.add_box(spec, f"cliff_segment_{i:02d}", half, (i, 0.0, -0.25), collides=True)
    spec.worldbody.add_geom(name="cliff_floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=[0, 0, 0.1], pos=[0, 0, -config.drop], material="floor",
                            group=0, contype=0, conaffinity=0)
    # Each foot touches at most two boxes; cull the 4 x segments foot-box pairs to the
    # ``contact_pairs`` nearest (by bounding sphere) before the collision functions run.
    spec.add_numeric(name="max_geom_pairs", data=[config.contact_pairs])
    return task.compile_world(spec)


def curve(params, x):
    """Centre line c(x) of the walkway for curve parameters (amplitude, omega, scale, start)."""
    amplitude, omega, scale, start = params
    bent = jnp.maximum(x - start, 0.0)
    return scale * jnp.sum(amplitude * (1.0 - jnp.cos(omega * bent)))


def sample_curve(config: CliffConfig, rng):
    k_amplitude, k_sign, k_wavelength = jax.random.split(rng, 3)
    n = config.num_waves
    amplitude = jax.random.uniform(k_amplitude, (n,), minval=config.amplitude[0],
                                   maxval=config.amplitude[1])
    amplitude = amplitude * jax.random.rademacher(k_sign, (n,), dtype=jnp.float32)
    wavelength = jax.random.uniform(k_wavelength, (n,), minval=config.wavelength[0],
                                    maxval=config.wavelength[1])
    omega = 2 * math.pi / wavelength
    unscaled = (amplitude, omega, 1.0, config.straight_start)
    xs = jnp.linspace(config.straight_start, config.x_range[1], 400)
    bend = jax.vmap(jax.grad(jax.grad(lambda x: curve(unscaled, x))))(xs)
    scale = jnp.minimum(1.0, config.max_curvature / jnp.maximum(jnp.max(jnp.abs(bend)), 1e-9))
    return (amplitude, omega, scale, config.straight_start)


def segment_poses(config: CliffConfig, params):
    """Centres (S, 3) and yaws (S,) of the walkway boxes: chords of equal arc length along the
    curve from the start of x_range (the last ones pile up at its end)."""
    xs = jnp.linspace(*config.x_range, 4000)
    ys = jax.vmap(lambda x: curve(params, x))(xs)
    arc = jnp.concatenate([jnp.zeros(1), jnp.cumsum(jnp.hypot(jnp.diff(xs), jnp.diff(ys)))])
    marks = config.segment_length * jnp.arange(config.num_segments + 1)
    x = jnp.interp(marks, arc, xs)
    y = jnp.interp(marks, arc, ys)
    yaw = jnp.arctan2(y[1:] - y[:-1], x[1:] - x[:-1])
    centre = jnp.stack([(x[1:] + x[:-1]) / 2, (y[1:] + y[:-1]) / 2,
                        jnp.full(config.num_segments, -0.25)], axis=-1)
    return centre, yaw


class Cliff(task.Task):
    name = "cliff"
    task_obs_dim = 0
    top_view_background = "#20242a"  # the drop

    def __init__(self, config: CliffConfig = CliffConfig()):
        super().__init__(config, build_model(config))
        self.segments = np.array(world.world_geom_ids(self.model, "cliff_segment_"))
        self.feet = np.array([self.model.geom(f"{leg}_foot").id for leg in robot.LEGS])

    def sample_world(self, rng):
        params = sample_curve(self.config, rng)
        centre, yaw = segment_poses(self.config, params)
        pos = jnp.asarray(self.mx.geom_pos).at[self.segments].set(centre)
        headings = jax.vmap(world.heading_quat)(yaw)
        quat = jnp.asarray(self.mx.geom_quat).at[self.segments].set(headings)
        qpos = jnp.asarray(robot.standing_qpos(self.model))
        return World(geom_pos=pos, geom_quat=quat, goal=jnp.zeros(2)), qpos

    def walkway_boxes(self, w: World) -> tuple[jax.Array, jax.Array]:
        """Centres (S, 2) and yaws (S,) of the walkway's boxes in world ``w``."""
        q = w.geom_quat[self.segments]
        return w.geom_pos[self.segments, :2], 2.0 * jnp.arctan2(q[:, 3], q[:, 0])

    def on_walkway(self, w: World, xy) -> jax.Array:
        """Whether the point ``xy`` lies over the walkway's top surface."""
        centre, yaw = self.walkway_boxes(w)
        d = xy - centre
        along = d[:, 0] * jnp.cos(yaw) + d[:, 1] * jnp.sin(yaw)
        across = -d[:, 0] * jnp.sin(yaw) + d[:, 1] * jnp.cos(yaw)
        inside = ((jnp.abs(along) <= self.config.segment_half_length)
                  & (jnp.abs(across) <= self.config.width / 2))
        return jnp.any(inside)

    def reward(self, before, after, w):
        return world.capped(after.qpos[0] - before.qpos[0])

    def termination(self, data, w):
        foot_below = jnp.any(data.geom_xpos[self.feet, 2] < -0.05)
        off = foot_below | ~self.on_walkway(w, robot.trunk_xy(data))
        fell = world.lost_balance(data)
        return world.first_reason((fell & off, Reason.OFF_CLIFF), (fell, Reason.FELL))

    def metrics(self, data, w, reason):
        return world.Metrics(progress=data.qpos[0], distance_to_goal=jnp.float32(0.0),
                             reason=reason)

    def view_limits(self, path=None):
        """The walkway from its start to 2 m past the furthest point of ``path``."""
        start, end = self.config.x_range
        reach = end if path is None or not len(path) else max(4.0, float(path[:, 0].max()) + 2)
        return (start, min(reach, end)), (-4.5, 4.5)
