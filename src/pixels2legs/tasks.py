"""The task interface and registry: ``make("cliff" | "maze" | "goal")``.

``Task`` holds what does not change between episodes (the compiled scene, its MJX model, the
camera) and implements the shared ``reset`` and ``step``; each task supplies how a world is
drawn, its reward, its terminations and the HL's task input.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import mujoco

from pixels2legs import assets, camera, robot, world
from pixels2legs._quiet_mjx import mjx
from pixels2legs.world import EnvState, Metrics, Reason, World


class Task:
    """Base class: subclasses set ``name``, ``config`` and implement the abstract hooks."""

    name: str = ""
    task_obs_dim: int = 0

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

    # the interface ------------------------------------------------------------------------
    def reset(self, rng) -> EnvState:
        w, qpos = self.sample_world(rng)
        data = world.start_data(self.mx, w, qpos)
        return EnvState(data=data, world=w, task_obs=self.task_observation(data, w),
                        reward=jnp.float32(0.0), done=jnp.bool_(False), step=jnp.int32(0),
                        metrics=self.metrics(data, w, jnp.int32(Reason.RUNNING)))

    def step(self, state: EnvState, action: jax.Array) -> EnvState:
        model = world.env_model(self.mx, state.world)
        data = mjx.step(model, state.data.replace(ctrl=action))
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

    def teleport(self, state: EnvState, qpos: jax.Array) -> EnvState:
        """The same episode with the robot moved to ``qpos`` at rest (tests, pictures)."""
        data = world.start_data(self.mx, state.world, qpos)
        return state.replace(data=data, task_obs=self.task_observation(data, state.world))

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


def names() -> tuple[str, ...]:
    return tuple(_registry())


def default_config(name: str):
    """The default config of the task called ``name`` (nothing is built)."""
    return _lookup(name)[1]()


def make(name: str, **overrides) -> Task:
    """The task called ``name``; keyword arguments override fields of its config."""
    task_class, config_class = _lookup(name)
    fields = {f.name for f in dataclasses.fields(config_class)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise ValueError(f"task {name!r} has no setting {', '.join(unknown)}; "
                         f"its settings are {', '.join(sorted(fields))}")
    return task_class(config_class(**overrides))


def _lookup(name: str):
    registry = _registry()
    if name not in registry:
        raise ValueError(f"unknown task {name!r}; choose one of {', '.join(registry)}")
    return registry[name]


def _registry():
    from pixels2legs import cliff, maze

    return {"cliff": (cliff.Cliff, cliff.CliffConfig),
            "maze": (maze.Maze, maze.MazeConfig),
            "goal": (maze.Goal, maze.MazeConfig)}
