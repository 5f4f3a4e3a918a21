"""Joint and body names of the generated humanoids (``hrp2_like``, ``hoap2_like``).

The model generator (:mod:`coop_envs.robot.mjcf`), the parameter sets and this family's
:class:`~coop_envs.robot.spec.RobotSpec` use them; code outside ``coop_envs/robot/`` takes joint
and body names from a robot's spec, so that it runs on any robot. The names every robot shares
(sites, sensors, actuators) are in :mod:`coop_envs.robot.names` and re-exported here, for the
generator. In a scene every name is prefixed with the robot's prefix
(:func:`coop_envs.sim.scene.robot_prefix`).

Frames: every body frame is parallel to {W} in the zero configuration (x forward, y left, z up);
the right side is at −y. Joint axes are the body's x (roll), y (pitch) or z (yaw) axis.
"""

from __future__ import annotations

from coop_envs.robot.names import (
    ANKLE_FT_SITES,
    FT_SITES,
    GRASP_SITES,
    IMU_ACC_SENSOR,
    IMU_GYRO_SENSOR,
    IMU_QUAT_SENSOR,
    IMU_SITE,
    SIDES,
    SOLE_GEOMS,
    SOLE_SITES,
    WRIST_FT_SITES,
    encoder_position_sensor,
    encoder_velocity_sensor,
    force_sensor,
    position_actuator,
    torque_actuator,
    torque_sensor,
    velocity_actuator,
)

__all__ = [
    "ACTUATED_JOINTS",
    "ANKLE_FT_SITES",
    "ARM_JOINTS",
    "CHEST_JOINTS",
    "FOOT_BODIES",
    "FT_SITES",
    "GRASP_SITES",
    "HAND_BODIES",
    "IMU_ACC_SENSOR",
    "IMU_GYRO_SENSOR",
    "IMU_QUAT_SENSOR",
    "IMU_SITE",
    "LEG_JOINTS",
    "NUM_ACTUATED",
    "ROOT_BODY",
    "ROOT_JOINT",
    "SIDES",
    "SOLE_GEOMS",
    "SOLE_SITES",
    "WRIST_FT_SITES",
    "encoder_position_sensor",
    "encoder_velocity_sensor",
    "force_sensor",
    "position_actuator",
    "torque_actuator",
    "torque_sensor",
    "velocity_actuator",
]

ROOT_BODY = "waist"
ROOT_JOINT = "root"

_LEG = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
_ARM = (
    "shoulder_pitch",
    "shoulder_roll",
    "shoulder_yaw",
    "elbow",
    "wrist_yaw",
    "wrist_pitch",
    "wrist_roll",
)

LEG_JOINTS = {side: tuple(f"{side}_{j}" for j in _LEG) for side in SIDES}
CHEST_JOINTS = ("chest_yaw", "chest_pitch")
ARM_JOINTS = {side: tuple(f"{side}_{j}" for j in _ARM) for side in SIDES}

# The order of qpos[7:], qvel[6:], of each actuator group and of the encoder sensors (HRP-2's
# order: right leg, left leg, chest, right arm, left arm).
ACTUATED_JOINTS = (
    *LEG_JOINTS["right"],
    *LEG_JOINTS["left"],
    *CHEST_JOINTS,
    *ARM_JOINTS["right"],
    *ARM_JOINTS["left"],
)
NUM_ACTUATED = len(ACTUATED_JOINTS)  # 28

FOOT_BODIES = {side: f"{side}_foot" for side in SIDES}
HAND_BODIES = {side: f"{side}_hand" for side in SIDES}
