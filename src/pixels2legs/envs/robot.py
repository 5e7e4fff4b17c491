"""The Laikago's facts in one place: joint order, default pose, gains, limits, sensors.

Motor-angle convention (the same as Unitree's and as ``mjcf/laikago.xml``): a motor angle is the
MuJoCo joint angle, in radians.

- abduction: rotation about the trunk's +x axis; positive moves the foot to the robot's left.
- hip: rotation about +y; positive swings the leg backwards (the foot towards -x).
- knee: rotation about +y; always negative, 0 would be a straight leg.

Order everywhere (actions, observations, PMTG targets): legs FR, FL, RR, RL, and per leg
abduction, hip, knee. The XML must agree with the numbers below; ``check_model`` says where not.
"""

from __future__ import annotations

from pathlib import Path

import jax.numpy as jnp
import mujoco
import numpy as np

from pixels2legs.envs import assets

LEGS = ("FR", "FL", "RR", "RL")
LEG_JOINTS = ("abduction", "hip", "knee")
JOINT_NAMES = tuple(f"{leg}_{joint}" for leg in LEGS for joint in LEG_JOINTS)
NUM_MOTORS = len(JOINT_NAMES)

DEFAULT_POSE = np.tile([0.0, 0.67, -1.25], len(LEGS))
KP = np.full(NUM_MOTORS, 220.0)
KD = np.tile([0.3, 2.0, 2.0], len(LEGS))
TORQUE_LIMIT = np.tile([20.0, 55.0, 55.0], len(LEGS))

_DEG = np.pi / 180.0
_RIGHT_LEG_LIMITS = [(-60, 50), (-30, 225), (-159, -35)]
_LEFT_LEG_LIMITS = [(-50, 60), (-30, 225), (-159, -35)]
JOINT_LIMITS = _DEG * np.array(
    [lim for leg in LEGS for lim in (_RIGHT_LEG_LIMITS if leg[1] == "R" else _LEFT_LEG_LIMITS)]
)  # (12, 2): low, high

TOTAL_MASS = 25.39  # kg: trunk 13.7 + 4 x (hip motor 1.095 + thigh 1.527 + shank 0.241 + foot 0.06)
FOOT_RADIUS = 0.0265

# Layout of the freejoint robot in qpos / qvel and of the IMU in sensordata (checked at load).
QPOS_JOINTS = slice(7, 7 + NUM_MOTORS)
QVEL_JOINTS = slice(6, 6 + NUM_MOTORS)
SENSOR_GYRO = slice(0, 3)
SENSOR_ACCELEROMETER = slice(3, 6)
SENSOR_ORIENTATION = slice(6, 10)


def check_model(model: mujoco.MjModel) -> None:
    """Raise a one-line ValueError if ``model`` does not hold the Laikago as this module assumes."""
    if model.nu != NUM_MOTORS:
        raise ValueError(f"model has {model.nu} actuators; the Laikago needs {NUM_MOTORS}")
    names = tuple(model.actuator(i).name for i in range(model.nu))
    if names != JOINT_NAMES:
        raise ValueError(f"actuators are {names}; expected the order {JOINT_NAMES}")
    if model.jnt_type[0] != mujoco.mjtJoint.mjJNT_FREE:
        raise ValueError("the first joint of the model must be the Laikago's free joint")
    for name, part in (("imu_gyro", SENSOR_GYRO), ("imu_accelerometer", SENSOR_ACCELEROMETER),
                       ("imu_orientation", SENSOR_ORIENTATION)):
        sensor = model.sensor(name)
        if (sensor.adr[0], sensor.adr[0] + sensor.dim[0]) != (part.start, part.stop):
            raise ValueError(f"sensor {name} is not at sensordata[{part.start}:{part.stop}]")


def load(path: str | Path = assets.FLAT_SCENE) -> mujoco.MjModel:
    """Load a scene holding the Laikago and check that it matches this module."""
    model = assets.load_model(path)
    check_model(model)
    return model


def standing_qpos(model: mujoco.MjModel, height: float | None = None) -> np.ndarray:
    """qpos of the robot at the origin, level, in the default pose; by default feet touch z=0."""
    qpos = model.qpos0.copy()
    qpos[0:7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    qpos[QPOS_JOINTS] = DEFAULT_POSE
    if height is None:
        data = mujoco.MjData(model)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        feet = [model.geom(f"{leg}_foot").id for leg in LEGS]
        height = float(-np.min(data.geom_xpos[feet, 2]) + FOOT_RADIUS)
    qpos[2] = height
    return qpos


def nominal_height(model: mujoco.MjModel) -> float:
    """Trunk height at which the default pose's feet touch flat ground at z = 0."""
    return float(standing_qpos(model)[2])


def trunk_position(data):
    return data.qpos[..., 0:3]


def trunk_xy(data):
    return data.qpos[..., 0:2]


def trunk_yaw(data):
    """Heading (rad) of the trunk about world z, from the free joint's quaternion."""
    w, x, y, z = jnp.moveaxis(data.qpos[..., 3:7], -1, 0)
    return jnp.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def roll_pitch(data):
    """Roll and pitch (rad) of the trunk from the IMU's orientation sensor."""
    w, x, y, z = jnp.moveaxis(data.sensordata[..., SENSOR_ORIENTATION], -1, 0)
    roll = jnp.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = jnp.arcsin(jnp.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return jnp.stack([roll, pitch], axis=-1)


def roll_pitch_rate(data):
    """Roll and pitch rates (rad/s): the gyro's x and y, in the trunk frame."""
    return data.sensordata[..., SENSOR_GYRO][..., 0:2]


def motor_angles(data):
    """The 12 motor angles in the documented order."""
    return data.qpos[..., QPOS_JOINTS]


def ll_observation(data):
    """The low level's robot observation: roll, pitch, roll rate, pitch rate, 12 motor angles."""
    return jnp.concatenate([roll_pitch(data), roll_pitch_rate(data), motor_angles(data)], axis=-1)
