"""Names shared by the model generator, the Pinocchio wrapper, the scene and the controllers.

Everything that addresses the humanoid model by name goes through these constants, so the MJCF,
the Pinocchio model and the read-out never disagree on a spelling. In a scene every name below
is prefixed with the robot's prefix (:func:`coop_envs.sim.scene.robot_prefix`).

Frames: every body frame is parallel to {W} in the zero configuration (x forward, y left, z up);
the right side is at −y. Joint axes are the body's x (roll), y (pitch) or z (yaw) axis.
"""

from __future__ import annotations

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

SIDES = ("right", "left")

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

# Sole centre: on the bottom face of the sole box, axes parallel to the foot (z up).
SOLE_SITES = {side: f"sole_{side}" for side in SIDES}
SOLE_GEOMS = {side: f"sole_{side}_box" for side in SIDES}
# Grasp frame {H}: z = palm normal (into a grasped object), y = along the fingers.
GRASP_SITES = {side: f"grasp_{side}" for side in SIDES}
# F/T sensor frames: on the foot (hand) body at its junction with the ankle-roll (wrist-roll) link.
ANKLE_FT_SITES = {side: f"ankle_ft_{side}" for side in SIDES}
WRIST_FT_SITES = {side: f"wrist_ft_{side}" for side in SIDES}
FT_SITES = (*ANKLE_FT_SITES.values(), *WRIST_FT_SITES.values())
IMU_SITE = "imu"

IMU_QUAT_SENSOR = "imu_quat"
IMU_GYRO_SENSOR = "imu_gyro"
IMU_ACC_SENSOR = "imu_acc"


def encoder_position_sensor(joint: str) -> str:
    """Name of the joint-position (encoder) sensor of ``joint``."""
    return f"{joint}_pos"


def encoder_velocity_sensor(joint: str) -> str:
    """Name of the joint-velocity sensor of ``joint``."""
    return f"{joint}_vel"


def force_sensor(site: str) -> str:
    """Name of the 3-axis force sensor on F/T ``site``."""
    return f"{site}_force"


def torque_sensor(site: str) -> str:
    """Name of the 3-axis torque sensor on F/T ``site``."""
    return f"{site}_torque"


def position_actuator(joint: str) -> str:
    """Name of the position servo (gain kp, ctrl = q_des [rad]) of ``joint``."""
    return f"{joint}_kp"


def velocity_actuator(joint: str) -> str:
    """Name of the velocity servo (gain kv, ctrl = q̇_des [rad/s]) of ``joint``."""
    return f"{joint}_kv"


def torque_actuator(joint: str) -> str:
    """Name of the torque feed-forward motor (ctrl = τ_ff [N·m]) of ``joint``."""
    return f"{joint}_tau"
