"""What every task shares: the episode state, termination reasons, the capped reward, and the
step that advances one robot in its own world.

A task is an object with two pure functions, ``reset(rng) -> EnvState`` and
``step(EnvState, action) -> EnvState``; ``action`` is the 12 motor position targets (rad, the
documented joint order). Per-episode geometry lives in ``EnvState.world`` (the positions and
orientations of every geom) and replaces those fields of the shared ``mjx.Model`` inside the
step, so one batch holds thousands of different worlds: the physics, the depth rays and the
termination tests all read the same geometry.
"""

from __future__ import annotations

import enum

import jax
import jax.numpy as jnp
import mujoco
from flax import struct

from pixels2legs.envs import camera, robot, sim
from pixels2legs.envs._quiet_mjx import mjx

V_CAP = 0.002  # m per step: 1 m/s at 500 Hz
MAX_STEPS = 6000
MIN_TRUNK_HEIGHT = 0.25  # m above the ground under the robot; lower is a loss of balance
MAX_TILT = 0.8  # rad of roll or pitch; more is a loss of balance
MAX_SPEED = 100.0  # |qvel| entries (m/s, rad/s) beyond which the physics has blown up


class Reason(enum.IntEnum):
    """Why an episode ended (``Metrics.reason``); RUNNING while it goes on."""

    RUNNING = 0
    FELL = 1
    OFF_CLIFF = 2
    COLLISION = 3
    GOAL = 4
    TIME_LIMIT = 5
    UNSTABLE = 6  # the physics produced a non-finite or exploding state


@struct.dataclass
class World:
    geom_pos: jax.Array  # (ngeom, 3) this episode's geom positions
    geom_quat: jax.Array  # (ngeom, 4)
    goal: jax.Array  # (2,) goal position (zeros where the task has none)


@struct.dataclass
class Metrics:
    progress: jax.Array  # cliff: x of the trunk; maze tasks: distance from the origin
    distance_to_goal: jax.Array  # goal task; 0 elsewhere
    reason: jax.Array  # int32 Reason


@struct.dataclass
class EnvState:
    data: mjx.Data
    world: World
    task_obs: jax.Array  # the HL's task input (empty for the cliff)
    reward: jax.Array
    done: jax.Array
    step: jax.Array
    metrics: Metrics


def capped(delta):
    """The paper's f(r) = clip(r, -v_cap, v_cap)."""
    return jnp.clip(delta, -V_CAP, V_CAP)


def lost_balance(data, ground_height=0.0):
    tilt = jnp.max(jnp.abs(robot.roll_pitch(data)), axis=-1)
    return (data.qpos[..., 2] - ground_height < MIN_TRUNK_HEIGHT) | (tilt > MAX_TILT)


def unstable(data: mjx.Data) -> jax.Array:
    """Whether the physics blew up: a non-finite position or velocity, or an absurd speed."""
    finite = jnp.all(jnp.isfinite(data.qpos)) & jnp.all(jnp.isfinite(data.qvel))
    return ~finite | (jnp.max(jnp.abs(data.qvel)) > MAX_SPEED)


def stop_unstable(old: EnvState, new: EnvState) -> EnvState:
    """An episode whose physics blew up ends at the state before, earning nothing for the step
    (so its return is what it earned until then: finite, and never poisoning an update)."""
    stopped = old.replace(reward=jnp.zeros_like(old.reward), done=jnp.bool_(True), step=new.step,
                          metrics=old.metrics.replace(reason=jnp.int32(Reason.UNSTABLE)))
    blown = unstable(new.data)
    return jax.tree.map(lambda a, b: jnp.where(blown, a, b), stopped, new)


def first_reason(*conditions):
    """The first true (condition, reason) pair's reason, else RUNNING."""
    reason = jnp.int32(Reason.RUNNING)
    for condition, code in reversed(conditions):
        reason = jnp.where(condition, jnp.int32(code), reason)
    return reason


def env_model(mx: mjx.Model, world: World) -> mjx.Model:
    """The shared model with this episode's geometry in place."""
    return mx.tree_replace({"geom_pos": world.geom_pos, "geom_quat": world.geom_quat})


def start_data(mx: mjx.Model, world: World, qpos) -> mjx.Data:
    """Data of a robot at rest at ``qpos`` in ``world``, kinematics computed with its geometry."""
    data = mjx.make_data(mx).replace(qpos=qpos, ctrl=jnp.asarray(robot.DEFAULT_POSE))
    return sim.forward(env_model(mx, world), data)


def heading_quat(yaw):
    return jnp.array([jnp.cos(yaw / 2), 0.0, 0.0, jnp.sin(yaw / 2)])


def freeze_finished(old: EnvState, new: EnvState) -> EnvState:
    """A finished episode stays as it ended and earns nothing."""
    frozen = old.replace(reward=jnp.zeros_like(old.reward))
    return jax.tree.map(lambda a, b: jnp.where(old.done, a, b), frozen, new)


def head_site(model: mujoco.MjModel) -> int:
    return model.site(camera.HEAD_SITE).id


def world_geom_ids(model: mujoco.MjModel, prefix: str):
    return [i for i in range(model.ngeom) if model.geom(i).name.startswith(prefix)]
