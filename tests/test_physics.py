"""The Laikago stands, trots and turns in MJX, and MJX agrees with MuJoCo C."""

import mujoco
import numpy as np

from conftest import open_loop_rollout

from pixels2legs.envs import pmtg, robot

TROT_MIN_FORWARD_M = 0.8  # in 1500 steps (3 s); MJX on a CPU gives about 1.2 m


def test_default_pose_targets_keep_the_trunk_at_its_nominal_height(model, stand_rollout):
    targets, trajectory = stand_rollout
    np.testing.assert_allclose(targets, np.broadcast_to(robot.DEFAULT_POSE, targets.shape),
                               atol=1e-6)
    height = trajectory.trunk_position[:1000, 2]
    assert np.all(np.isfinite(trajectory.trunk_position))
    assert np.max(np.abs(height - robot.nominal_height(model))) < 0.03


def test_open_loop_trot_walks_forward_without_falling(trot_rollout):
    _, trajectory = trot_rollout
    position = trajectory.trunk_position
    assert np.all(np.isfinite(position))
    assert np.max(np.abs(trajectory.roll_pitch)) < 0.3
    assert np.min(position[:, 2]) > 0.3
    assert position[-1, 0] - position[0, 0] > TROT_MIN_FORWARD_M


def test_mjx_and_mujoco_c_agree_on_a_200_step_trot(model, trot_rollout):
    targets, trajectory = trot_rollout
    data = mujoco.MjData(model)
    data.qpos[:] = robot.standing_qpos(model)
    mujoco.mj_forward(model, data)
    c_positions = []
    for target in targets[:200]:
        data.ctrl[:] = target
        mujoco.mj_step(model, data)
        c_positions.append(data.qpos[0:3].copy())
    gap = np.linalg.norm(np.array(c_positions) - trajectory.trunk_position[:200], axis=1)
    assert gap.max() < 0.01, f"trunk positions differ by up to {gap.max():.4f} m"


def test_the_tgs_turning_swing_turns_the_trunk_nearly_in_place_both_ways(model, mx):
    for turn in (1.0, -1.0):  # not the paper's TG parameter: pmtg's turn
        params = pmtg.make_params(frequency=2.5, intensity=0.2, height=-0.1, turn=turn)
        _, trajectory = open_loop_rollout(model, mx, params)
        yaw = np.unwrap(trajectory.yaw)
        position = trajectory.trunk_position
        assert turn * (yaw[-1] - yaw[0]) > 1.5  # about 3 rad in 3 s; plain trot: about 0
        assert np.linalg.norm(position[-1, :2] - position[0, :2]) < 1.0
        assert np.min(position[:, 2]) > 0.3
