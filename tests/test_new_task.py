"""A fourth task is one class and one registry line: a tiny "field" task (flat ground with one
box ahead, the reward for walking forward) defined here runs through the registry, the shared
``reset`` and ``step``, the depth camera, the evaluation summary and the top-view pictures, with
no edit anywhere else."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from matplotlib.figure import Figure

from pixels2legs.envs import robot, task, tasks, world
from pixels2legs.envs.camera import CameraConfig
from pixels2legs.envs.world import Reason, World
from pixels2legs.learn.evaluation import summarize
from pixels2legs.plots import worlds


@dataclasses.dataclass(frozen=True)
class FieldConfig:
    max_steps: int = 20
    camera: CameraConfig = CameraConfig(resolution=4)


class Field(task.Task):
    name = "field"
    success_reason = Reason.GOAL  # this task counts a walk past x = 0.01 m as a success

    def __init__(self, config: FieldConfig = FieldConfig()):
        spec = task.robot_spec()
        task.add_world_materials(spec)
        task.add_box(spec, "field_box", (0.2, 1.0, 0.3), (2.0, 0.0, 0.3), collides=False)
        super().__init__(config, task.compile_world(spec))

    def sample_world(self, rng):
        qpos = jnp.asarray(robot.standing_qpos(self.model))
        return World(geom_pos=jnp.asarray(self.mx.geom_pos),
                     geom_quat=jnp.asarray(self.mx.geom_quat), goal=jnp.zeros(2)), qpos

    def reward(self, before, after, w):
        return world.capped(after.qpos[0] - before.qpos[0])

    def termination(self, data, w):
        return world.first_reason((data.qpos[0] > 0.01, Reason.GOAL),
                                  (world.lost_balance(data), Reason.FELL))

    def metrics(self, data, w, reason):
        return world.Metrics(progress=data.qpos[0], distance_to_goal=jnp.float32(0.0),
                             reason=reason)

    def view_limits(self, path=None):
        return (-1.0, 3.0), (-2.0, 2.0)


@pytest.fixture(scope="module")
def field():
    tasks.register("field", Field, FieldConfig)
    yield tasks.make("field", max_steps=20)
    del tasks.REGISTRY["field"]


def test_a_registered_task_runs_the_shared_reset_step_and_camera(field):
    assert "field" in tasks.names() and tasks.task_class("field") is Field
    states = jax.jit(jax.vmap(field.reset))(jax.random.split(jax.random.key(0), 2))
    actions = jnp.tile(jnp.asarray(robot.DEFAULT_POSE), (2, 1))
    stepped = jax.jit(jax.vmap(field.step))(states, actions)
    assert stepped.step.tolist() == [1, 1] and np.all(np.isfinite(stepped.data.qpos))
    images = jax.jit(jax.vmap(field.depth))(stepped)
    assert images.shape == (2, 4, 4) and np.all((images >= 0) & (images <= 1))
    assert np.min(images) < 1  # the box ahead is seen


def test_its_success_and_pictures_come_from_the_task(field, tmp_path):
    episodes = dataclasses.make_dataclass("E", ["returns", "reason", "length", "decisions"])(
        np.array([[1.0, 0.5]]), np.array([[Reason.GOAL, Reason.FELL]]), np.array([[5, 9]]),
        np.array([[1, 1]]))
    result = summarize("field", episodes)
    assert result["success_rate"] == 0.5 and result["fall_rate"] == 0.5
    state = jax.jit(field.reset)(jax.random.key(1))
    axis = Figure().subplots()
    worlds.draw_world(axis, field, state.world)
    worlds.draw_robot(axis, field, state)
    worlds.frame(axis, field)
    assert axis.get_xlim() == (-1.0, 3.0) and len(axis.patches) >= 2  # the box and the robot
