"""The head-mounted depth camera: column tangents and ray directions, one depth image per robot,
normalization.

The camera sits at the ``head`` site of the trunk and looks along the trunk's +x axis, tilted
down by ``pitch_deg``. Pixel (row, col) looks through a pinhole grid spanning ``fov_deg`` both
horizontally and vertically: row 0 is the top of the image, column 0 its left. A pixel's value
is planar depth (the distance along the camera's optical axis, as a RealSense reports it), cut
at ``max_range``; a ray that hits nothing reads ``max_range``. The policy gets depth divided by
``max_range``: 0 at the lens, 1 at or beyond the range.

Rays see only the world's geoms (geom group 0), never the robot itself.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from pixels2legs.envs._quiet_mjx import mjx
from pixels2legs.precision import precise

MIN_RESOLUTION, MAX_RESOLUTION = 4, 128
WORLD_GEOMGROUP = (1, 0, 0, 0, 0, 0)  # rays hit group 0 (the world) only
HEAD_SITE = "head"


@dataclasses.dataclass(frozen=True)
class CameraConfig:
    resolution: int = 16  # pixels per side (square image)
    fov_deg: float = 60.0  # field of view, horizontal and vertical
    pitch_deg: float = 0.0  # optical axis below the trunk's x axis
    max_range: float = 4.0  # metres

    def __post_init__(self):
        if not MIN_RESOLUTION <= self.resolution <= MAX_RESOLUTION:
            raise ValueError(f"camera resolution {self.resolution} is outside "
                             f"[{MIN_RESOLUTION}, {MAX_RESOLUTION}] pixels")
        if not 0.0 < self.fov_deg < 170.0:
            raise ValueError(f"camera field of view {self.fov_deg} deg must lie in (0, 170)")
        if self.max_range <= 0.0:
            raise ValueError(f"camera max_range {self.max_range} m must be positive")


def column_tangents(config: CameraConfig) -> np.ndarray:
    """tan of the angle left of the optical axis at which each column's pixel centres look
    (resolution,), column 0 first, in the camera's own frame (before the pitch). The rows share
    them as upward tangents, row 0 first: the image is square, with one field of view."""
    n = config.resolution
    half = math.tan(math.radians(config.fov_deg) / 2.0)
    return -(2.0 * (np.arange(n) + 0.5) / n - 1.0) * half


def ray_directions(config: CameraConfig) -> np.ndarray:
    """Unit ray directions (resolution^2, 3) in the trunk frame, row-major from the top left."""
    tangents = column_tangents(config)
    up, left = np.meshgrid(tangents, tangents, indexing="ij")
    camera = np.stack([np.ones_like(up), left, up], axis=-1).reshape(-1, 3)
    pitch = math.radians(config.pitch_deg)
    tilt = np.array([[math.cos(pitch), 0.0, math.sin(pitch)],
                     [0.0, 1.0, 0.0],
                     [-math.sin(pitch), 0.0, math.cos(pitch)]])
    directions = camera @ tilt.T
    return directions / np.linalg.norm(directions, axis=-1, keepdims=True)


def optical_axis(config: CameraConfig) -> np.ndarray:
    pitch = math.radians(config.pitch_deg)
    return np.array([math.cos(pitch), 0.0, -math.sin(pitch)])


def ray_distances(mx: mjx.Model, data: mjx.Data, site_id: int, directions: np.ndarray):
    """Distance along each ray to the first world geom (-1 where none), world-frame rays."""
    origin = data.site_xpos[site_id]
    world_dirs = jnp.asarray(directions) @ data.site_xmat[site_id].reshape(3, 3).T

    def cast(direction):
        return mjx.ray(mx, data, origin, direction, geomgroup=WORLD_GEOMGROUP)[0]

    return jax.vmap(cast)(world_dirs)


@precise
def depth_image(mx: mjx.Model, data: mjx.Data, site_id: int, config: CameraConfig):
    """Normalized planar depth image (resolution, resolution) in [0, 1] for one robot."""
    directions = ray_directions(config)
    distance = ray_distances(mx, data, site_id, directions)
    return normalize(distance, config).reshape(config.resolution, config.resolution)


def normalize(distance, config: CameraConfig):
    """Ray distances (-1 where nothing was hit) as planar depth / max_range, in [0, 1]."""
    planar = distance * jnp.asarray(ray_directions(config) @ optical_axis(config))
    depth = jnp.where(distance < 0.0, config.max_range, jnp.minimum(planar, config.max_range))
    return jnp.clip(depth / config.max_range, 0.0, 1.0)


def reference_depth(model: mujoco.MjModel, geom_pos, geom_quat, qpos, site_id: int,
                    config: CameraConfig) -> np.ndarray:
    """The same planar depth image (metres, unnormalized) cast by MuJoCo C's ``mj_ray``, for
    checking: ``model`` is copied and given the world's geometry."""
    model = copy.copy(model)
    model.geom_pos[:], model.geom_quat[:] = geom_pos, geom_quat
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    directions = ray_directions(config)
    origin = data.site_xpos[site_id].copy()
    rotation = data.site_xmat[site_id].reshape(3, 3)
    group = np.array(WORLD_GEOMGROUP, dtype=np.uint8)
    hit = np.zeros(1, dtype=np.int32)
    distance = np.array([mujoco.mj_ray(model, data, origin, rotation @ v, group, 1, -1, hit)
                         for v in directions])
    planar = distance * (directions @ optical_axis(config))
    depth = np.where(distance < 0, config.max_range, np.minimum(planar, config.max_range))
    return depth.reshape(config.resolution, config.resolution)
