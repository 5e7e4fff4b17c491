"""Property tests on random inputs: PMTG, the reward functions and the depth normalization stay
finite and inside their documented ranges."""

import math
from types import SimpleNamespace

import jax
import jax.numpy as jnp
import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from pixels2legs.envs import camera, cliff, maze, pmtg, robot, world

FINITE = st.floats(-1e6, 1e6, allow_nan=False, width=32)
EXAMPLES = settings(max_examples=80, deadline=None)
PARAMS_FROM_ACTION = jax.jit(pmtg.params_from_action)
STEP = jax.jit(pmtg.step, static_argnums=2)


@EXAMPLES
@given(hnp.arrays(np.float32, st.sampled_from([pmtg.PAPER_PARAMS, pmtg.NUM_PARAMS]),
                  elements=FINITE))
def test_any_pmtg_action_maps_into_the_parameter_ranges(action):
    params = PARAMS_FROM_ACTION(jnp.asarray(action))
    for name, (low, high) in pmtg.RANGES.items():
        assert low <= float(getattr(params, name)) <= high, name


@EXAMPLES
@given(phase=FINITE, frequency=FINITE, intensity=FINITE, height=FINITE, turn=FINITE,
       dt=st.sampled_from([0.002, 0.01]))
@example(phase=-5.960464477539063e-08, frequency=0.0, intensity=0.0, height=0.0, turn=0.0,
         dt=0.002)
def test_pmtg_targets_stay_finite_and_near_the_default_pose(phase, frequency, intensity,
                                                            height, turn, dt):
    params = pmtg.PMTGParams(*(jnp.float32(v) for v in (frequency, intensity, height, turn)))
    targets, state = STEP(pmtg.PMTGState(phase=jnp.float32(phase)), params, dt)
    offset = np.abs(np.asarray(targets) - robot.DEFAULT_POSE).reshape(4, 3)
    swing, extension = pmtg.SWING_AMPLITUDE, 0.5 + pmtg.LIFT  # the largest |height| + lift
    assert np.all(np.isfinite(offset))
    assert np.all(offset[:, 0] <= pmtg.TURN_AMPLITUDE + 1e-6)
    assert np.all(offset[:, 1] <= swing + extension / 2 + 1e-5)
    assert np.all(offset[:, 2] <= extension + 1e-5)
    assert 0.0 <= float(state.phase) < 2 * math.pi


def at(xy):
    qpos = jnp.zeros(19).at[0:2].set(jnp.asarray(xy, jnp.float32)).at[3].set(1.0)
    return SimpleNamespace(qpos=qpos)


XY = st.tuples(st.floats(-50, 50, width=32), st.floats(-50, 50, width=32))
GOAL = st.tuples(st.floats(0.5, 20, width=32), st.floats(0.5, 20, width=32))


@EXAMPLES
@given(before=XY, after=XY, goal=GOAL)
def test_every_reward_is_finite_and_within_the_speed_cap(before, after, goal):
    w = world.World(geom_pos=jnp.zeros((1, 3)), geom_quat=jnp.zeros((1, 4)),
                    goal=jnp.asarray(goal, jnp.float32))
    goal_task = maze.Goal.__new__(maze.Goal)  # its reward reads only the config
    goal_task.config = maze.MazeConfig()
    rewards = [cliff.Cliff.reward(None, at(before), at(after), w),
               maze.Maze.traversal_reward(None, at(before), at(after)),
               goal_task.reward(at(before), at(after), w)]
    for reward in rewards:
        assert math.isfinite(float(reward)) and abs(float(reward)) <= world.V_CAP + 1e-9


CAMERA = camera.CameraConfig()
NORMALIZE = jax.jit(lambda d: camera.normalize(d, CAMERA))


@EXAMPLES
@given(hnp.arrays(np.float32, CAMERA.resolution ** 2,
                  elements=st.one_of(st.just(-1.0), st.floats(0.0, 1e6, width=32))))
def test_depth_normalization_maps_any_ray_distance_into_zero_to_one(distance):
    image = np.asarray(NORMALIZE(jnp.asarray(distance)))
    assert np.all(np.isfinite(image)) and np.all((image >= 0.0) & (image <= 1.0))
    assert np.all(image[distance < 0] == 1.0)  # nothing hit reads as the range
