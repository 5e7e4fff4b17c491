"""The three worlds: vmapped reset and steps, terminations, randomization, depth against C.

Per task, four compiled programs are shared by every test (batch 8): reset, teleport, a
200-step scan of ``step`` and the depth image.
"""

import math

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from pixels2legs import camera, robot, tasks
from pixels2legs.world import Reason

BATCH = 8
STEPS = 200


class Compiled:
    def __init__(self, name):
        self.task = tasks.make(name, max_steps=STEPS)
        self.reset = jax.jit(jax.vmap(self.task.reset))
        self.teleport = jax.jit(jax.vmap(self.task.teleport))
        self.depth = jax.jit(jax.vmap(self.task.depth))

        def run(state, actions):
            def one(state, action):
                state = self.task.step(state, action)
                return state, (state.reward, state.done, state.metrics.reason)
            return jax.lax.scan(one, state, actions)

        self.run = jax.jit(jax.vmap(run, (0, None)))
        self.states = self.reset(jax.random.split(jax.random.key(7), BATCH))

    def stand(self, states):
        """Hold the default pose for the whole scan."""
        actions = jnp.broadcast_to(jnp.asarray(robot.DEFAULT_POSE), (STEPS, 12))
        return self.run(states, actions)


@pytest.fixture(scope="session", params=["cliff", "maze", "goal"])
def compiled(request):
    return _compiled(request.param)


_CACHE = {}


def _compiled(name):
    if name not in _CACHE:
        _CACHE[name] = Compiled(name)
    return _CACHE[name]


def placed(c, xy, yaw=0.0, roll=0.0):
    """qpos (BATCH, nq) of the standing robot moved to ``xy`` (BATCH, 2) with a heading."""
    qpos = np.tile(robot.standing_qpos(c.task.model), (BATCH, 1))
    qpos[:, 0:2] = xy
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, [roll, 0.0, yaw], "XYZ")
    qpos[:, 3:7] = quat
    return jnp.asarray(qpos)


def test_reset_and_twenty_steps_of_eight_envs_in_eight_worlds(compiled):
    states = compiled.states
    pos = np.asarray(states.world.geom_pos)
    assert len({pos[i].tobytes() for i in range(BATCH)}) == BATCH  # 8 different worlds
    final, (reward, done, reason) = compiled.stand(states)
    assert reward.shape == (BATCH, STEPS)
    assert np.all(np.isfinite(np.asarray(final.data.qpos)))
    assert not np.any(np.asarray(done)[:, :20])  # standing at the start ends nothing
    assert np.all(np.asarray(final.step) == STEPS)
    assert np.all(np.asarray(final.metrics.reason) == Reason.TIME_LIMIT)


def test_one_seed_one_world_two_seeds_two_worlds(compiled):
    keys = jax.random.split(jax.random.key(7), BATCH)
    again = compiled.reset(keys)
    np.testing.assert_array_equal(again.world.geom_pos, compiled.states.world.geom_pos)
    other = compiled.reset(jax.random.split(jax.random.key(8), BATCH))
    assert not np.allclose(other.world.geom_pos, compiled.states.world.geom_pos)


def test_depth_agrees_with_mujoco_c_on_random_poses(compiled):
    rng = np.random.default_rng(3)
    xy = rng.uniform(-1.5, 1.5, size=(BATCH, 2))
    yaw = rng.uniform(-math.pi, math.pi)
    states = compiled.teleport(compiled.states, placed(compiled, xy, yaw=yaw, roll=0.1))
    images = np.asarray(compiled.depth(states)) * compiled.task.camera.max_range
    assert images.shape == (BATCH, 16, 16)
    for i in range(BATCH):
        one = jax.tree.map(lambda x: np.asarray(x[i]), states)
        reference = camera.reference_depth(compiled.task.model, one.world.geom_pos,
                                           one.world.geom_quat, one.data.qpos,
                                           compiled.task.head, compiled.task.camera)
        np.testing.assert_allclose(images[i], reference, atol=1e-3)
    assert np.ptp(images) > 0.5  # the images see structure, not only empty space
