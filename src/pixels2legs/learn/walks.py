"""What an LL does with commands held fixed, or switched on a schedule: trunk paths from the
standing pose on flat ground, with the LL, PMTG and physics exactly as in training. The latent
figure (``pixels2legs.latent``) draws them; the free-space rule (``hl_rule``) calibrates on them.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from pixels2legs.envs import pmtg, robot, sim
from pixels2legs.envs._quiet_mjx import mjx
from pixels2legs.precision import precise


@struct.dataclass
class LatentWalks:
    commands: jax.Array  # (K, latent_dim)
    xy: jax.Array  # (K, T + 1, 2) trunk position from the start, starting frame (x forward)
    yaw: jax.Array  # (K, T + 1) heading change (rad)
    height: jax.Array  # (K, T + 1) trunk height (m); a fall shows as a drop


def command_grid(size: int, latent_dim: int) -> np.ndarray:
    """(size * size, latent_dim) commands: a uniform grid over dimensions 0 and 1 in [-1, 1]."""
    if latent_dim < 2:
        raise ValueError(f"the latent grid needs at least 2 latent dimensions; this policy "
                         f"has {latent_dim}")
    if size < 2:
        raise ValueError(f"--grid {size} must be at least 2")
    axis = np.linspace(-1.0, 1.0, size)
    first, second = np.meshgrid(axis, axis, indexing="ij")
    commands = np.zeros((size * size, latent_dim), np.float32)
    commands[:, 0], commands[:, 1] = first.ravel(), second.ravel()
    return commands


def hold_commands(hierarchy, params, normalizer, commands: np.ndarray,
                  seconds: float, phase: float = 0.0) -> LatentWalks:
    """Every command held for ``seconds`` by ``params``' LL, from standing, on flat ground, the
    TG starting at ``phase`` (rad; an episode's start is 0)."""
    steps = max(1, round(seconds / hierarchy.dt))
    schedules = np.repeat(np.asarray(commands, np.float32)[:, None], steps, axis=1)
    walked = follow_schedules(hierarchy, params, normalizer, schedules, phase)
    return walked.replace(commands=np.asarray(commands))


def follow_schedules(hierarchy, params, normalizer, schedules: np.ndarray,
                     phase: float = 0.0) -> LatentWalks:
    """``params``' LL following each schedule of ``schedules`` (K, T, latent_dim), one command
    per LL step, from standing, on flat ground, the TG from ``phase``; ``commands`` holds each
    schedule's first."""
    model = robot.load()
    mx = mjx.put_model(model)
    position, yaw = _walks(hierarchy, jnp.asarray(schedules), params, normalizer, mx,
                           sim.standing_data(model, mx), pmtg.init(phase))
    position, yaw = np.asarray(position), np.asarray(yaw)
    return LatentWalks(commands=np.asarray(schedules[:, 0]),
                       xy=in_start_frame(position[..., :2] - position[:, :1, :2], yaw[:, 0]),
                       yaw=yaw - yaw[:, :1], height=position[..., 2])


@functools.partial(jax.jit, static_argnums=(0,))
@precise
def _walks(hierarchy, schedules, params, normalizer, mx, start, tg_start):
    """(trunk positions (K, T + 1, 3), headings (K, T + 1)) of every schedule."""
    def one(schedule):
        def step(carry, command):
            data, tg = carry
            ctrl, tg = hierarchy.low_level(params, normalizer, data, tg, command)
            data = sim.physics_step(mx, data.replace(ctrl=ctrl))
            return (data, tg), (robot.trunk_position(data), robot.trunk_yaw(data))

        _, (position, yaw) = jax.lax.scan(step, (start, tg_start), schedule)
        return (jnp.concatenate([robot.trunk_position(start)[None], position]),
                jnp.concatenate([robot.trunk_yaw(start)[None], yaw]))

    return jax.vmap(one)(schedules)


def in_start_frame(xy: np.ndarray, yaw0: np.ndarray) -> np.ndarray:
    """World offsets (K, T, 2) rotated into each walk's starting heading (x forward, y left)."""
    c, s = np.cos(-yaw0)[:, None], np.sin(-yaw0)[:, None]
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], -1)
