"""The task interface: ``Task`` and the scene helpers every task builds its world with.

``Task`` holds what does not change between episodes (the compiled scene, its MJX model, the
camera) and implements the shared ``reset`` and ``step``; each task supplies how a world is
drawn, its reward, its terminations and the HL's task input, and says what success means and how
a top view of it is framed. The registry of tasks by name is ``pixels2legs.envs.tasks``.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco

from pixels2legs.envs import assets, camera, robot, sim, world
from pixels2legs.envs._quiet_mjx import mjx
from pixels2legs.envs.world import EnvState, Metrics, Reason, World
from pixels2legs.precision import precise


class Task:
    """Base class: subclasses set ``name``, ``config`` and implement the abstract hooks."""

    name: str = ""
    task_obs_dim: int = 0
    success_reason: Reason = Reason.TIME_LIMIT  # how a successful episode ends
    footprint: tuple[float, float] = (0.34, 0.2)  # half length, half width of the robot (m)
    top_view_background: str = "#eeeeee"  # the ground's colour in top views

    def __init__(self, config, model: mujoco.MjModel):
        self.config = config
        self.model = model
        self.mx = mjx.put_model(model, device=jax.local_devices()[0])  # this host's
        self.head = world.head_site(model)

    @property
    def camera(self) -> camera.CameraConfig:
        return self.config.camera

    @property
    def max_steps(self) -> int:
        return self.config.max_steps

    # hooks --------------------------------------------------------------------------------
    def sample_world(self, rng) -> tuple[World, jax.Array]:
        """A fresh world and the robot's starting qpos in it."""
        raise NotImplementedError

    def reward(self, before: mjx.Data, after: mjx.Data, w: World) -> jax.Array:
        raise NotImplementedError

    def termination(self, data: mjx.Data, w: World) -> jax.Array:
        """Reason (int32) the episode ends at ``data``, or RUNNING."""
        raise NotImplementedError

    def task_observation(self, data: mjx.Data, w: World) -> jax.Array:
        return jnp.zeros((0,))

    def metrics(self, data: mjx.Data, w: World, reason) -> Metrics:
        raise NotImplementedError

    def view_limits(self, path=None) -> tuple[tuple[float, float], tuple[float, float]]:
        """(x, y) limits of a top view of this task's worlds, holding ``path`` ((n, 2) xy)."""
        raise NotImplementedError

    def goal_marker(self, w: World) -> tuple[jax.Array, float] | None:
        """(goal position, radius) for pictures of world ``w``, or None where there is none."""
        return None

    # the interface ------------------------------------------------------------------------
    @precise
    def reset(self, rng) -> EnvState:
        w, qpos = self.sample_world(rng)
        data = world.start_data(self.mx, w, qpos)
        return EnvState(data=data, world=w, task_obs=self.task_observation(data, w),
                        reward=jnp.float32(0.0), done=jnp.bool_(False), step=jnp.int32(0),
                        metrics=self.metrics(data, w, jnp.int32(Reason.RUNNING)))

    @precise
    def step(self, state: EnvState, action: jax.Array) -> EnvState:
        model = world.env_model(self.mx, state.world)
        data = sim.physics_step(model, state.data.replace(ctrl=action))
        count = state.step + 1
        reason = self.termination(data, state.world)
        reason = jnp.where((reason == Reason.RUNNING) & (count >= self.max_steps),
                           jnp.int32(Reason.TIME_LIMIT), reason)
        new = EnvState(data=data, world=state.world,
                       task_obs=self.task_observation(data, state.world),
                       reward=self.reward(state.data, data, state.world),
                       done=reason != Reason.RUNNING, step=count,
                       metrics=self.metrics(data, state.world, reason))
        return world.freeze_finished(state, world.stop_unstable(state, new))

    @precise
    def teleport(self, state: EnvState, qpos: jax.Array) -> EnvState:
        """The same episode with the robot moved to ``qpos`` at rest (tests, pictures)."""
        data = world.start_data(self.mx, state.world, qpos)
        return state.replace(data=data, task_obs=self.task_observation(data, state.world))

    @precise
    def depth(self, state: EnvState) -> jax.Array:
        """The normalized depth image the HL sees in ``state``."""
        model = world.env_model(self.mx, state.world)
        return camera.depth_image(model, state.data, self.head, self.camera)


def robot_spec() -> mujoco.MjSpec:
    """A scene spec holding the Laikago, to which a task adds its world (geom group 0)."""
    return mujoco.MjSpec.from_file(str(assets.mjcf_dir() / assets.ROBOT_FILE))


def add_box(spec: mujoco.MjSpec, name: str, half_size, pos, collides: bool) -> None:
    spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=list(half_size),
                            pos=list(pos), material="world", group=0,
                            contype=int(collides), conaffinity=int(collides))


def add_world_materials(spec: mujoco.MjSpec) -> None:
    spec.add_material(name="world", rgba=[0.62, 0.58, 0.52, 1.0])
    spec.add_material(name="floor", rgba=[0.35, 0.4, 0.45, 1.0])
    spec.worldbody.add_light(pos=[0, 0, 6], dir=[0, 0, -1],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)


def compile_world(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """Compile a task's scene. World geoms (body 0) move per episode, so MuJoCo's same-frame
    shortcut, which would keep their compile-time orientation, is switched off for them."""
    model = spec.compile()
    model.geom_sameframe[model.geom_bodyid == 0] = 0
    robot.check_model(model)
    return model
