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

from pixels2legs.envs import camera, robot, tasks, world
from pixels2legs.envs.world import Reason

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
        one = jax.tree.map(lambda x, i=i: np.asarray(x[i]), states)
        reference = camera.reference_depth(compiled.task.model, one.world.geom_pos,
                                           one.world.geom_quat, one.data.qpos,
                                           compiled.task.head, compiled.task.camera)
        np.testing.assert_allclose(images[i], reference, atol=1e-3)
    assert np.ptp(images) > 0.5  # the images see structure, not only empty space


def test_a_robot_past_the_cliff_edge_falls_and_the_episode_ends():
    c = _compiled("cliff")
    pos = np.asarray(c.states.world.geom_pos)
    segment = c.task.segments[5]
    beside = pos[:, segment, :2] + np.array([0.0, c.task.config.width / 2 + 0.6])
    xy = np.where(np.arange(BATCH)[:, None] % 2 == 0, beside, 0.0)  # even envs over the drop
    states = c.teleport(c.states, placed(c, xy))
    final, (_, done, reason) = c.stand(states)
    reason = np.asarray(final.metrics.reason)
    height = np.asarray(final.data.qpos[:, 2])
    assert np.all(reason[0::2] == Reason.OFF_CLIFF) and np.all(height[0::2] < 0.25)
    assert np.all(reason[1::2] == Reason.TIME_LIMIT)
    ended = np.argmax(np.asarray(done), axis=1)[0::2]
    assert np.all(ended < STEPS - 1)  # the episode ended while the scan went on ...
    np.testing.assert_array_equal(final.step[0::2], ended + 1)  # ... and then stayed frozen


def test_a_robot_tilted_past_the_limit_has_lost_its_balance():
    c = _compiled("cliff")
    states = c.teleport(c.states, placed(c, np.zeros((BATCH, 2)), roll=1.0))
    _, (_, done, reason) = c.stand(states)
    assert np.all(np.asarray(done)[:, 0])
    assert np.all(np.asarray(reason)[:, 0] == Reason.FELL)


@pytest.mark.parametrize("name", ["maze", "goal"])
def test_touching_a_pillar_or_a_wall_ends_the_episode(name):
    c = _compiled(name)
    config = c.task.config
    pillars = np.asarray(c.states.world.geom_pos)[:, c.task.pillars[0], :2]
    touching = pillars - np.array([config.pillar_size / 2 + config.footprint[0] - 0.02, 0.0])
    near_wall = np.tile([config.arena / 2 - config.footprint[0] + 0.02, 0.0], (BATCH, 1))
    xy = np.where(np.arange(BATCH)[:, None] < BATCH // 2, touching, near_wall)
    states = c.teleport(c.states, placed(c, xy))
    _, (_, done, reason) = c.stand(states)
    assert np.all(np.asarray(done)[:, 0])
    assert np.all(np.asarray(reason)[:, 0] == Reason.COLLISION)


def test_a_robot_at_the_goal_ends_with_success():
    c = _compiled("goal")
    goal = np.asarray(c.states.world.goal)
    states = c.teleport(c.states, placed(c, goal - 0.3 * np.sign(goal)))
    _, (_, done, reason) = c.stand(states)
    assert np.all(np.asarray(done)[:, 0])
    assert np.all(np.asarray(reason)[:, 0] == Reason.GOAL)


def test_the_robot_frame_puts_the_goal_ahead_or_to_the_side_as_the_robot_faces():
    c = _compiled("goal")
    robot_frame = tasks.make("goal", max_steps=STEPS, task_frame="robot")
    goal = np.asarray(c.states.world.goal)
    start = goal - 2.0 * goal / np.linalg.norm(goal, axis=-1, keepdims=True)  # 2 m short of it
    facing = np.arctan2(goal[:, 1], goal[:, 0])
    for turn, expected in ((0.0, [2.0, 0.0, 1.0, 0.0]), (math.pi / 2, [0.0, -2.0, 0.0, -1.0])):
        yaw = facing + turn
        qpos = np.asarray(placed(c, start)).copy()
        qpos[:, 3:7] = jax.vmap(world.heading_quat)(jnp.asarray(yaw))
        states = c.teleport(c.states, jnp.asarray(qpos))
        for i in range(BATCH):
            one = jax.tree.map(lambda x: x[i], states)
            seen = robot_frame.task_observation(one.data, one.world)
            np.testing.assert_allclose(seen, expected, atol=1e-4)
    with pytest.raises(ValueError, match="task frame 'robots' is not one of world, robot"):
        tasks.make("maze", task_frame="robots")


def test_maze_layouts_keep_the_documented_spacing_and_clearances():
    c = _compiled("maze")
    config = c.task.config
    centres = np.asarray(c.states.world.geom_pos)[:, c.task.pillars, :2]
    for layout in centres:
        gaps = np.linalg.norm(layout[:, None] - layout[None], axis=-1)
        assert np.min(gaps + 1e9 * np.eye(len(layout))) >= config.min_spacing - 1e-5
        keep_out = np.concatenate([np.zeros((1, 2)), config.corners])
        reach = config.clearance + config.pillar_size / math.sqrt(2)
        assert np.min(np.linalg.norm(layout[:, None] - keep_out[None], axis=-1)) >= reach - 1e-5
        assert np.max(np.abs(layout)) <= config.arena / 2 - config.pillar_size / 2


def test_a_maze_without_pillars_resets_and_ends_only_at_the_walls():
    open_arena = tasks.make("goal", num_pillars=0, max_steps=STEPS)
    state = jax.jit(open_arena.reset)(jax.random.key(0))
    assert open_arena.pillars.size == 0
    assert not bool(open_arena.collided(state.data, state.world))
    assert bool(open_arena.touches(jnp.array([6.3, 0.0]), 0.0, state.world))


def test_near_goals_lie_at_their_distance_all_around_and_only_in_an_open_arena():
    def goals(**settings):
        task = tasks.make("goal", num_pillars=0, max_steps=STEPS, **settings)
        worlds, _ = jax.jit(jax.vmap(task.sample_world))(jax.random.split(jax.random.key(3), 64))
        return np.asarray(worlds.goal)

    near = goals(goal_distance=2.0)
    np.testing.assert_allclose(np.linalg.norm(near, axis=1), 2.0, rtol=1e-5)
    quadrants = {(bool(x > 0), bool(y > 0)) for x, y in near}
    assert len(quadrants) == 4 and len({tuple(g) for g in near.round(3)}) > 32
    corners = goals()
    np.testing.assert_allclose(np.abs(corners), 5.5)  # the default: a corner, 1 m in
    with pytest.raises(ValueError, match="not kept clear of pillars; use an open arena"):
        tasks.make("goal", goal_distance=2.0)


@pytest.mark.parametrize("blow_up", ["nan_position", "exploding_speed"])
def test_an_unstable_episode_ends_with_a_finite_return_and_a_reason(blow_up):
    c = _compiled("cliff")
    data = c.states.data
    if blow_up == "nan_position":
        data = data.replace(qpos=data.qpos.at[0, 7].set(jnp.nan))
    else:
        data = data.replace(qvel=data.qvel.at[0, 0].set(1e4))
    final, (reward, done, reason) = c.stand(c.states.replace(data=data))
    reward, done, reason = (np.asarray(x) for x in (reward, done, reason))
    assert np.all(np.isfinite(reward)) and np.all(reward[0] == 0.0)
    assert done[0, 0] and reason[0, -1] == Reason.UNSTABLE and int(final.step[0]) == 1
    assert not np.any(reason[1:] == Reason.UNSTABLE)  # the other envs are untouched
