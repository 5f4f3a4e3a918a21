"""The names every robot model gives its sites, sensors and actuators.

These names are the same on every robot (``hrp2_like``, ``hoap2_like``, ``g1``), so the scene,
the sensor read-out and the controllers address any robot with them; in a scene each is
prefixed with the robot's prefix (:func:`coop_envs.sim.scene.robot_prefix`). What differs
between robots (joint and body names, the joint order) is in the robot's
:class:`~coop_envs.robot.spec.RobotSpec`.

Frames: the sole site is the middle of the sole's bottom face (axes parallel to the foot, z up);
the grasp frame {H} has z along the palm normal (into a grasped object) and y along the
fingers; the F/T sites sit at their body's origin with the body's axes. Sides are ordered
right, left wherever an array has a side axis.
"""

from __future__ import annotations

__all__ = [
    "ANKLE_FT_SITES",
    "FT_SITES",
    "GRASP_SITES",
    "IMU_ACC_SENSOR",
    "IMU_GYRO_SENSOR",
    "IMU_QUAT_SENSOR",
    "IMU_SITE",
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

# Sole centre: on the bottom face of the sole box, axes parallel to the foot (z up).
SOLE_SITES = {side: f"sole_{side}" for side in SIDES}
SOLE_GEOMS = {side: f"sole_{side}_box" for side in SIDES}
# Grasp frame {H}: z = palm normal (into a grasped object), y = along the fingers.
GRASP_SITES = {side: f"grasp_{side}" for side in SIDES}
# F/T sensor frames: on the foot (hand) body at its junction with the ankle (wrist) link.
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
