"""Stepping the Laikago in MJX: the standing start and open-loop rollouts as one scan.

Open loop means the motor targets do not depend on the state, so a rollout takes the whole
target sequence up front; the same compiled program serves any targets of that length.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import mujoco
from flax import struct

from pixels2legs.envs import pmtg, robot
from pixels2legs.envs._quiet_mjx import mjx
from pixels2legs.precision import precise


@struct.dataclass
class Trajectory:
    """Per-step record of a rollout (leading axis: step)."""

    trunk_position: jax.Array  # (T, 3) world x, y, z of the trunk
    roll_pitch: jax.Array  # (T, 2) rad
    yaw: jax.Array  # (T,) rad, heading about world z
    motor_angles: jax.Array  # (T, 12) rad, documented order


def standing_data(model: mujoco.MjModel, mx: mjx.Model) -> mjx.Data:
    """MJX data of the robot standing still in the default pose, kinematics computed."""
    data = mjx.make_data(mx).replace(qpos=jnp.asarray(robot.standing_qpos(model)))
    return forward(mx, data)


# Jitted once, so every program of a process that resets or steps the robot reuses one trace of
# the physics (tracing MJX takes seconds); XLA inlines the call, the program is the same.
forward = jax.jit(precise(mjx.forward))
physics_step = jax.jit(precise(mjx.step))


@functools.partial(jax.jit, static_argnames=("num_steps", "dt"))
def pmtg_targets(params: pmtg.PMTGParams, num_steps: int, dt: float) -> jax.Array:
    """Open-loop motor targets (num_steps, 12) of the TG at fixed parameters, from phase 0."""

    def advance(state, _):
        targets, state = pmtg.step(state, params, dt)
        return state, targets

    _, targets = jax.lax.scan(advance, pmtg.init(), None, length=num_steps)
    return targets


def record(data: mjx.Data) -> Trajectory:
    return Trajectory(
        trunk_position=robot.trunk_position(data),
        roll_pitch=robot.roll_pitch(data),
        yaw=robot.trunk_yaw(data),
        motor_angles=robot.motor_angles(data),
    )


@precise
def rollout(mx: mjx.Model, data: mjx.Data, targets: jax.Array) -> tuple[mjx.Data, Trajectory]:
    """Apply ``targets`` (T, 12) one per physics step; return the last data and the record.

    The actuators' control ranges are the joint limits, so MuJoCo clamps targets beyond them.
    """

    def advance(data, target):
        data = mjx.step(mx, data.replace(ctrl=target))
        return data, record(data)

    return jax.lax.scan(advance, data, targets)


rollout_jit = jax.jit(rollout)
