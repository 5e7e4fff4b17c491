"""The Laikago model: mass, actuator order, the XML agrees with pixels2legs.envs.robot, sensors."""

import mujoco
import numpy as np
import pytest

from pixels2legs.envs import assets, robot


def test_total_mass_within_two_percent_of_the_chosen_figure(model):
    assert abs(model.body_mass.sum() - robot.TOTAL_MASS) < 0.02 * robot.TOTAL_MASS
    assert 25.4 * 0.98 < robot.TOTAL_MASS < 25.6 * 1.02  # published: 25.4 to 25.6 kg


def test_twelve_actuators_in_the_documented_order(model):
    assert model.nu == 12
    names = [model.actuator(i).name for i in range(model.nu)]
    assert names == ["FR_abduction", "FR_hip", "FR_knee", "FL_abduction", "FL_hip", "FL_knee",
                     "RR_abduction", "RR_hip", "RR_knee", "RL_abduction", "RL_hip", "RL_knee"]
    joints = [model.joint(model.actuator_trnid[i, 0]).name for i in range(model.nu)]
    assert joints == names


def test_xml_gains_limits_and_damping_match_the_robot_module(model):
    joint_ids = model.actuator_trnid[:, 0]
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], robot.KP)
    np.testing.assert_allclose(model.actuator_biasprm[:, 1], -robot.KP)
    np.testing.assert_allclose(model.dof_damping[model.jnt_dofadr[joint_ids]], robot.KD)
    np.testing.assert_allclose(model.actuator_forcerange[:, 1], robot.TORQUE_LIMIT)
    np.testing.assert_allclose(model.jnt_range[joint_ids], robot.JOINT_LIMITS, atol=1e-6)
    np.testing.assert_allclose(model.actuator_ctrlrange, robot.JOINT_LIMITS, atol=1e-6)
    assert model.opt.timestep == pytest.approx(0.002)


def test_only_the_feet_collide(model):
    colliding = {model.geom(i).name for i in range(model.ngeom)
                 if model.geom_contype[i] or model.geom_conaffinity[i]}
    assert colliding == {f"{leg}_foot" for leg in robot.LEGS} | {"ground"}
    assert model.nmat >= 1  # mjx.ray needs a material


def test_default_pose_is_inside_the_joint_limits():
    low, high = robot.JOINT_LIMITS.T
    assert np.all((low < robot.DEFAULT_POSE) & (robot.DEFAULT_POSE < high))


def test_imu_getters_read_a_known_tilt(model):
    data = mujoco.MjData(model)
    roll, pitch = 0.2, -0.1
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, [roll, pitch, 0.0], "XYZ")
    data.qpos[:] = robot.standing_qpos(model)
    data.qpos[3:7] = quat
    data.qvel[3:6] = [0.5, -0.3, 0.1]  # body-frame angular velocity of the free joint
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(robot.roll_pitch(data), [roll, pitch], atol=1e-6)
    np.testing.assert_allclose(robot.roll_pitch_rate(data), [0.5, -0.3], atol=1e-6)
    observation = np.asarray(robot.ll_observation(data))
    assert observation.shape == (16,)
    np.testing.assert_allclose(observation[4:], robot.DEFAULT_POSE, atol=1e-6)


def test_standing_qpos_puts_the_feet_on_the_ground(model):
    data = mujoco.MjData(model)
    data.qpos[:] = robot.standing_qpos(model)
    mujoco.mj_kinematics(model, data)
    feet = [model.geom(f"{leg}_foot").id for leg in robot.LEGS]
    np.testing.assert_allclose(data.geom_xpos[feet, 2], robot.FOOT_RADIUS, atol=1e-3)
    assert 0.40 < robot.nominal_height(model) < 0.50


def test_missing_mjcf_path_gives_a_one_line_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist") as info:
        robot.load(tmp_path / "nowhere.xml")
    assert "\n" not in str(info.value)


def test_malformed_mjcf_gives_a_one_line_error(tmp_path):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(ValueError, match="malformed") as info:
        assets.load_model(broken)
    assert "\n" not in str(info.value)


def test_a_model_without_the_laikago_is_refused(tmp_path):
    other = tmp_path / "other.xml"
    other.write_text("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body>"
                     "</worldbody></mujoco>")
    with pytest.raises(ValueError, match="12"):
        robot.load(other)


def test_trunk_heading_and_position_getters(model):
    data = mujoco.MjData(model)
    data.qpos[:] = robot.standing_qpos(model)
    data.qpos[0:2] = [1.5, -2.0]
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, [0.1, -0.05, 2.5], "XYZ")
    data.qpos[3:7] = quat
    assert float(robot.trunk_yaw(data)) == pytest.approx(2.5, abs=0.02)
    np.testing.assert_allclose(robot.trunk_xy(data), [1.5, -2.0])
