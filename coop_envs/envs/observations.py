"""Per-agent observations of the carrying environment: layout, bounds and assembly.

Each agent (humanoid ``i``) observes a flat float32 vector whose slices are named in
:func:`observation_structure`. Planar quantities are expressed in the frame of the robot's
stance sole (the controller's current stance foot; the right one before the first step):
origin at the sole centre, x forward, z up, rotated by the sole's yaw ψ.

==========================  =========  ===============================================  ========
name                        size       meaning                                          unit
==========================  =========  ===============================================  ========
``imu_quat``                4          waist orientation in {W}, w-x-y-z                –
``imu_gyro``                3          waist angular velocity, IMU frame                rad/s
``joint_pos``               28         encoders, ``ACTUATED_JOINTS`` order              rad
``joint_vel``               28                                                          rad/s
``hand_wrench``             12         right, left hand on object, grasp frame          N, N·m
``zmp``                     2          measured ZMP (ankle F/T), stance frame; 0 if     m
                                       invalid
``zmp_valid``               1          1 when a foot carries load, else 0               –
``zmp_margin``              1          signed distance to the support polygon, + inside m
                                       (:mod:`coop_envs.walking.support`); 0 if invalid
``swing_sole``              3          the other sole's planar pose, stance frame       m, rad
``feet_contact``            2          right, left foot loaded (ankle F/T)              –
``com``                     3          CoM, stance frame                                m
``com_velocity``            3          CoM velocity, stance-frame axes                  m/s
``gait_phase``              3          one-hot: right support, left support, double     –
``object_position_error``   3          r_O − r_O^des, {W}                               m
``object_rotation_error``   3          log(R_O,desᵀ R_O), R_O,des the path's heading   rad
``object_velocity_error``   3          ṙ_O − ṙ_O^des, {W}                               m/s
``object_angular_velocity`` 3          ω_O (the reference is 0), {W}                    rad/s
``internal_error``          6(p−1)     team's F^I − F^I,des, basis label order          N, N·m
``nominal_hands``           6          analytic hand reference − measured hand          m
                                       position, right then left, {W}
``nominal_zmp``             2          the pattern's planned ZMP, stance frame          m
``nominal_feet``            6          planned right, left sole poses, stance frame     m, rad
==========================  =========  ===============================================  ========

Bounds are finite where the quantity is physically bounded (unit quaternion, flags, one-hots,
joint angles within ±2π, rotation errors within ±π) and infinite elsewhere.
"""

from __future__ import annotations

import numpy as np

from coop_envs.robot import constants as C
from coop_envs.spatial import so3_log
from coop_envs.walking.footsteps import SupportPhase

__all__ = ["observation_bounds", "observation_size", "observation_structure", "observe"]

_FIXED = (
    ("imu_quat", 4),
    ("imu_gyro", 3),
    ("joint_pos", C.NUM_ACTUATED),
    ("joint_vel", C.NUM_ACTUATED),
    ("hand_wrench", 12),
    ("zmp", 2),
    ("zmp_valid", 1),
    ("zmp_margin", 1),
    ("swing_sole", 3),
    ("feet_contact", 2),
    ("com", 3),
    ("com_velocity", 3),
    ("gait_phase", 3),
    ("object_position_error", 3),
    ("object_rotation_error", 3),
    ("object_velocity_error", 3),
    ("object_angular_velocity", 3),
)
_NOMINAL = (("nominal_hands", 6), ("nominal_zmp", 2), ("nominal_feet", 6))


def observation_structure(n_robots: int) -> dict[str, slice]:
    """Name → slice of one agent's observation vector (the table in the module docstring)."""
    layout = [*_FIXED, ("internal_error", 6 * (2 * n_robots - 1)), *_NOMINAL]
    structure, start = {}, 0
    for name, size in layout:
        structure[name] = slice(start, start + size)
        start += size
    return structure


def observation_size(n_robots: int) -> int:
    """Length of one agent's observation."""
    return max(s.stop for s in observation_structure(n_robots).values())


def observation_bounds(n_robots: int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 bounds of one agent's observation."""
    structure = observation_structure(n_robots)
    size = observation_size(n_robots)
    low = np.full(size, -np.inf, dtype=np.float32)
    high = np.full(size, np.inf, dtype=np.float32)
    for name in ("imu_quat",):
        low[structure[name]], high[structure[name]] = -1.0, 1.0
    for name in ("zmp_valid", "feet_contact", "gait_phase"):
        low[structure[name]], high[structure[name]] = 0.0, 1.0
    low[structure["joint_pos"]], high[structure["joint_pos"]] = -2 * np.pi, 2 * np.pi
    low[structure["object_rotation_error"]] = -np.pi
    high[structure["object_rotation_error"]] = np.pi
    for name in ("swing_sole", "nominal_feet"):
        s = structure[name]
        yaw = slice(s.start + 2, s.stop, 3)
        low[yaw], high[yaw] = -np.pi, np.pi
    return low, high


def _wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _to_stance(stance: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(…, 2) points in {W} → the stance sole's frame ``[x, y, ψ]``."""
    c, s = np.cos(stance[2]), np.sin(stance[2])
    d = points - stance[:2]
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def _poses_to_stance(stance: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(…, 3) planar poses in {W} → the stance frame, yaw wrapped to [−π, π)."""
    xy = _to_stance(stance, poses[..., :2])
    return np.concatenate([xy, _wrap(poses[..., 2:3] - stance[2])], axis=-1)


def observe(core) -> np.ndarray:
    """(n, size) float32 observations of every agent from a reset or stepped :class:`CarryCore`.

    Right after a reset (no controller step yet) the controller-derived entries are the
    initial ones: double support, stance on the right sole, the nominal hands at the measured
    hands, the planned ZMP midway between the soles and the planned feet at the soles.
    Non-finite entries (only after the physics went unstable, which ends the episode) are 0.
    """
    n = core.n
    structure = observation_structure(n)
    out = np.zeros((n, observation_size(n)))
    reading = core.reading
    data = core.data
    record = core.record
    if record is not None and record.unstable:
        return np.zeros((n, observation_size(n)), dtype=np.float32)
    soles = core.sole_poses() if record is None else record.soles
    hands = data.site_xpos[core.grasp_sites]  # (n, 2, 3)
    if record is None:
        zmp = core.readout.zmp(data, reading)
        margins = np.zeros(n)
        internal_error = np.zeros(core.n_internal)
        stance_rows = np.zeros(n, dtype=int)
        phases = np.full(n, int(SupportPhase.DOUBLE))
        nominal_hands = np.zeros((n, 6))
        nominal_zmp = 0.5 * (soles[:, 0, :2] + soles[:, 1, :2])
        nominal_feet = soles
        reference = core.team.object_reference(0.0)
    else:
        zmp = record.zmp
        margins = np.nan_to_num(record.margins)
        internal_error = record.internal_error
        walking = record.diagnostics.walking
        stance_rows = np.array([int(w.stance_foot) for w in walking])
        phases = np.array([int(w.phase) for w in walking])
        ref = record.diagnostics.hand_positions_reference.reshape(n, 2, 3)
        nominal_hands = (ref - hands).reshape(n, 6)
        nominal_zmp = np.stack([w.zmp_planned for w in walking])
        nominal_feet = np.stack([w.feet_planned for w in walking])
        reference = record.object_reference
    stance = soles[np.arange(n), stance_rows]  # (n, 3)
    swing = soles[np.arange(n), 1 - stance_rows]
    obj = core.object_body
    position_error = data.xpos[obj] - reference
    rotation_reference = core.team.object_rotation_reference(0.0 if record is None else record.time)
    rotation_error = so3_log(rotation_reference.T @ data.xmat[obj].reshape(3, 3))
    velocity, angular = core.object_velocity()
    t = core.time
    ahead = core.team.object_reference(t + core.config.control_period)
    velocity_ref = (ahead - core.team.object_reference(t)) / core.config.control_period
    for i in range(n):
        row = out[i]
        row[structure["imu_quat"]] = reading.imu_quat[i]
        row[structure["imu_gyro"]] = reading.imu_gyro[i]
        row[structure["joint_pos"]] = reading.joint_pos[i]
        row[structure["joint_vel"]] = reading.joint_vel[i]
        row[structure["hand_wrench"]] = reading.hand_wrench[i].ravel()
        if zmp is not None and bool(zmp.valid[i]):
            row[structure["zmp"]] = _to_stance(stance[i], zmp.zmp[i, :2])
            row[structure["zmp_valid"]] = 1.0
            row[structure["zmp_margin"]] = margins[i]
        row[structure["swing_sole"]] = _poses_to_stance(stance[i], swing[i])
        if zmp is not None:
            row[structure["feet_contact"]] = zmp.in_contact[i]
        com = core.com[i]
        c, s = np.cos(stance[i, 2]), np.sin(stance[i, 2])
        row[structure["com"]] = [*_to_stance(stance[i], com[:2]), com[2]]
        v = core.com_velocity[i]
        row[structure["com_velocity"]] = [c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]]
        row[structure["gait_phase"].start + phases[i]] = 1.0
        row[structure["object_position_error"]] = position_error
        row[structure["object_rotation_error"]] = rotation_error
        row[structure["object_velocity_error"]] = velocity - velocity_ref
        row[structure["object_angular_velocity"]] = angular
        row[structure["internal_error"]] = internal_error
        row[structure["nominal_hands"]] = nominal_hands[i]
        row[structure["nominal_zmp"]] = _to_stance(stance[i], nominal_zmp[i])
        row[structure["nominal_feet"]] = _poses_to_stance(stance[i], nominal_feet[i]).ravel()
    return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)
