"""Names and numbers of the Unitree G1 (29 DoF, rev 1.0), each with where it comes from.

Sources, by the symbol that holds them:

* the URDF ``g1_description/urdf/g1_29dof_rev_1_0.urdf`` of ``example-robot-data`` ≥ 5.0.0
  (BSD-3, Unitree's ``unitree_ros/robots/g1_description``; :mod:`~coop_envs.robot.g1.source`):
  joint names and order, :data:`JOINT_RANGES`, :data:`EFFORT_LIMITS`, :data:`VELOCITY_LIMITS`,
  every link's mass and inertia, the IMU mounting links. :mod:`~coop_envs.robot.g1.mjcf`
  refuses a URDF whose ranges or effort limits differ from the tables here, so an update of the
  package cannot change the robot silently;
* Unitree's deployment config ``unitree_rl_gym/deploy/deploy_real/configs/g1.yaml`` (``kps``,
  ``kds``, ``arm_waist_kps``, ``arm_waist_kds``): :data:`KP`, :data:`KD`, the gains of the
  motors' own PD loop on the real robot. :data:`STAND_POSTURE` is that file's
  ``default_angles`` (legs) and ``arm_waist_target`` (zeros);
* the motor data (rotor inertias and planetary gear ratios of the 5020, 7520-14, 7520-22 and
  4010 motors) that mjlab's ``asset_zoo/robots/unitree_g1/g1_constants.py`` attributes to
  Unitree: :data:`ARMATURE`, the rotor inertia reflected through the gears,
  :func:`reflected_inertia`. The ankles and the waist roll/pitch are driven by two 5020 motors
  through a parallel linkage; as mjlab does, their armature is that of two 5020s at a nominal
  1:1 linkage ratio (the true ratio depends on the configuration);
* measured here from the meshes of the same package (``tests/test_robot_g1.py`` measures them
  again): the sole box :data:`SOLE_CENTER`, :data:`SOLE_SIZE` (the bounding box of
  ``*_ankle_roll_link.STL``: x −0.0658…0.1424 m, y ±0.0378 m, bottom z −0.0354 m in the
  ankle-roll frame; the URDF's four contact spheres reach z −0.035 m) and the grasp site
  :data:`GRASP_POS` on the palm face of ``*_rubber_hand.STL`` (the palm block spans x 0…0.06 m,
  its palm face lies at y ∓0.013 m, its z range is −0.037…0.036 m).

Frames (URDF): x forward, y left, z up at the zero configuration, where the legs are straight,
the upper arms hang and the forearms point forward with the palms facing each other; every
link frame is then parallel to the pelvis frame. The right side is at −y.

Joint order: the URDF's and Unitree's motor index order, the same in MuJoCo and Pinocchio
(left leg, right leg, waist, left arm, right arm; :data:`ACTUATED_JOINTS`). It differs from
``hrp2_like``'s (right side first, HRP-2's joint sequence); :data:`LEG_JOINTS`,
:data:`WAIST_JOINTS` and :data:`ARM_JOINTS` name the joints by role.

Site, sensor and actuator names are those of ``hrp2_like`` (:mod:`coop_envs.robot.constants`),
so that the same read-out addresses both robots; the body and joint names are the URDF's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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
)

__all__ = [
    "ACTUATED_JOINTS",
    "ANKLE_FT_SITES",
    "ARMATURE",
    "ARM_JOINTS",
    "CARRY_POSTURE",
    "EFFORT_LIMITS",
    "FOOT_BODIES",
    "FT_SITES",
    "GRASP_POS",
    "GRASP_QUAT",
    "GRASP_SITES",
    "HALF_SITTING_POSTURE",
    "HAND_BODIES",
    "IMU_ACC_SENSOR",
    "IMU_GYRO_SENSOR",
    "IMU_LINK",
    "IMU_QUAT_SENSOR",
    "IMU_SITE",
    "JOINT_RANGES",
    "KD",
    "KP",
    "LEG_JOINTS",
    "NUM_ACTUATED",
    "ROOT_BODY",
    "ROOT_JOINT",
    "SERVO_SCALE",
    "SIDES",
    "SITES",
    "SOLE_CENTER",
    "SOLE_GEOMS",
    "SOLE_SITES",
    "SOLE_SIZE",
    "STAND_POSTURE",
    "TEAM_GAIT_PHASE",
    "TEAM_LAW",
    "URDF_SUBPATH",
    "VELOCITY_LIMITS",
    "WAIST_JOINTS",
    "WALKING",
    "WRIST_FT_SITES",
    "SiteSpec",
    "reflected_inertia",
]

URDF_SUBPATH = "g1_description/urdf/g1_29dof_rev_1_0.urdf"  # under the package's robots/

ROOT_BODY = "pelvis"
ROOT_JOINT = "root"  # the free joint we add (MuJoCo) and the free flyer's name (Pinocchio)

_LEG = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")
_ARM = (
    "shoulder_pitch",
    "shoulder_roll",
    "shoulder_yaw",
    "elbow",
    "wrist_roll",
    "wrist_pitch",
    "wrist_yaw",
)
LEG_JOINTS = {side: tuple(f"{side}_{j}_joint" for j in _LEG) for side in SIDES}
WAIST_JOINTS = ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint")
ARM_JOINTS = {side: tuple(f"{side}_{j}_joint" for j in _ARM) for side in SIDES}

# The order of qpos[7:], qvel[6:], of each actuator group and of the encoder sensors; entry k
# is Unitree's motor index k.
ACTUATED_JOINTS = (
    *LEG_JOINTS["left"],
    *LEG_JOINTS["right"],
    *WAIST_JOINTS,
    *ARM_JOINTS["left"],
    *ARM_JOINTS["right"],
)
NUM_ACTUATED = len(ACTUATED_JOINTS)  # 29


def _per_joint(leg, waist, arm) -> dict[str, float]:
    """Joint → value from per-role tuples (leg: 6, waist: 3, arm: 7), both sides alike."""
    values = {}
    for side in SIDES:
        values.update(zip(LEG_JOINTS[side], leg, strict=True))
        values.update(zip(ARM_JOINTS[side], arm, strict=True))
    values.update(zip(WAIST_JOINTS, waist, strict=True))
    return {j: float(values[j]) for j in ACTUATED_JOINTS}


# (lower, upper) [rad] from the URDF's <limit>; the left/right roll and yaw ranges are mirrored.
JOINT_RANGES = {
    "left_hip_pitch_joint": (-2.5307, 2.8798),
    "left_hip_roll_joint": (-0.5236, 2.9671),
    "left_hip_yaw_joint": (-2.7576, 2.7576),
    "left_knee_joint": (-0.087267, 2.8798),
    "left_ankle_pitch_joint": (-0.87267, 0.5236),
    "left_ankle_roll_joint": (-0.2618, 0.2618),
    "right_hip_pitch_joint": (-2.5307, 2.8798),
    "right_hip_roll_joint": (-2.9671, 0.5236),
    "right_hip_yaw_joint": (-2.7576, 2.7576),
    "right_knee_joint": (-0.087267, 2.8798),
    "right_ankle_pitch_joint": (-0.87267, 0.5236),
    "right_ankle_roll_joint": (-0.2618, 0.2618),
    "waist_yaw_joint": (-2.618, 2.618),
    "waist_roll_joint": (-0.52, 0.52),
    "waist_pitch_joint": (-0.52, 0.52),
    "left_shoulder_pitch_joint": (-3.0892, 2.6704),
    "left_shoulder_roll_joint": (-1.5882, 2.2515),
    "left_shoulder_yaw_joint": (-2.618, 2.618),
    "left_elbow_joint": (-1.0472, 2.0944),
    "left_wrist_roll_joint": (-1.972222054, 1.972222054),
    "left_wrist_pitch_joint": (-1.614429558, 1.614429558),
    "left_wrist_yaw_joint": (-1.614429558, 1.614429558),
    "right_shoulder_pitch_joint": (-3.0892, 2.6704),
    "right_shoulder_roll_joint": (-2.2515, 1.5882),
    "right_shoulder_yaw_joint": (-2.618, 2.618),
    "right_elbow_joint": (-1.0472, 2.0944),
    "right_wrist_roll_joint": (-1.972222054, 1.972222054),
    "right_wrist_pitch_joint": (-1.614429558, 1.614429558),
    "right_wrist_yaw_joint": (-1.614429558, 1.614429558),
}
# Peak joint torque [N·m] (URDF <limit effort>): 7520-14 motors 88, 7520-22 139, 5020 25,
# 4010 5; the linkage-driven ankles and waist roll/pitch 35.
EFFORT_LIMITS = _per_joint(
    leg=(88.0, 139.0, 88.0, 139.0, 35.0, 35.0),
    waist=(88.0, 35.0, 35.0),
    arm=(25.0, 25.0, 25.0, 25.0, 25.0, 5.0, 5.0),
)
# Joint speed limit [rad/s] (URDF <limit velocity>); recorded, not enforced by the simulation.
VELOCITY_LIMITS = _per_joint(
    leg=(32.0, 20.0, 32.0, 20.0, 30.0, 30.0),
    waist=(32.0, 30.0, 30.0),
    arm=(37.0, 37.0, 37.0, 37.0, 37.0, 22.0, 22.0),
)

# Unitree's PD gains (deploy_real/configs/g1.yaml): kp [N·m/rad], kd [N·m·s/rad].
KP = _per_joint(
    leg=(100.0, 100.0, 100.0, 150.0, 40.0, 40.0),
    waist=(300.0, 300.0, 300.0),
    arm=(100.0, 100.0, 50.0, 50.0, 20.0, 20.0, 20.0),
)
KD = _per_joint(
    leg=(2.0, 2.0, 2.0, 4.0, 2.0, 2.0),
    waist=(3.0, 3.0, 3.0),
    arm=(2.0, 2.0, 2.0, 2.0, 1.0, 1.0, 1.0),
)

# The simulated servos' gains relative to Unitree's: kp = SERVO_SCALE·KP, kd = √SERVO_SCALE·KD
# (the same damping ratio). Chosen: Unitree's gains are those of the motors' inner loop under an
# RL balancing policy and do not hold the standing G1 (docs/g1.md, "Standing"); the ZMP walking
# controller tracks joint positions as HRP-2's stiff servos do. Measured with one G1 walking
# 8 s at 0.1 m/s and the 40 N push (seed 0): 1× falls at 5.4 s, 3× falls at 6.0 s, 5× stands
# with a 0.5 mm minimum ZMP margin, 10× stands with 11 mm. Carrying, 10× let both G1s' steps
# land longer than planned (their base estimates drifted 15 and 52 mm behind in 12 s, the same
# way), so the box ran 74–83 mm ahead of its reference; 30× keeps the drifts opposite and small
# (+15.6, −9.6 mm) and the box within 6.7 mm (docs/g1.md). The torques stay bounded by the
# motors' peak (EFFORT_LIMITS, the joints' actuator-force range).
SERVO_SCALE = 30.0


def reflected_inertia(rotor_inertias, stage_ratios) -> float:
    """Rotor inertia [kg·m²] seen at the output of a geared motor.

    ``I = Σ_k I_k (Π_{j>k} n_j)²``: the inertia ``I_k`` of stage ``k`` (the rotor first) is
    reflected through the ratios ``n_j`` of the stages after it; ``stage_ratios[0]`` is the
    rotor's own (1).
    """
    if len(rotor_inertias) != len(stage_ratios):
        raise ValueError(
            f"one ratio per inertia: got {len(rotor_inertias)} inertias and "
            f"{len(stage_ratios)} ratios"
        )
    total = 0.0
    for k, inertia in enumerate(rotor_inertias):
        total += inertia * math.prod(stage_ratios[k + 1 :]) ** 2
    return total


# Motor data (rotor, planet, output stage) as mjlab gives it from Unitree [kg·m²], ratios.
_ARMATURE_5020 = reflected_inertia((0.139e-4, 0.017e-4, 0.169e-4), (1.0, 1 + 46 / 18, 1 + 56 / 16))
_ARMATURE_7520_14 = reflected_inertia((0.489e-4, 0.098e-4, 0.533e-4), (1.0, 4.5, 1 + 48 / 22))
_ARMATURE_7520_22 = reflected_inertia((0.489e-4, 0.109e-4, 0.738e-4), (1.0, 4.5, 5.0))
_ARMATURE_4010 = reflected_inertia((0.068e-4, 0.0, 0.0), (1.0, 5.0, 5.0))
# Reflected rotor inertia per joint [kg·m²]: MuJoCo's dof armature and Pinocchio's armature.
ARMATURE = _per_joint(
    leg=(
        _ARMATURE_7520_14,
        _ARMATURE_7520_22,
        _ARMATURE_7520_14,
        _ARMATURE_7520_22,
        2 * _ARMATURE_5020,
        2 * _ARMATURE_5020,
    ),
    waist=(_ARMATURE_7520_14, 2 * _ARMATURE_5020, 2 * _ARMATURE_5020),
    arm=(
        _ARMATURE_5020,
        _ARMATURE_5020,
        _ARMATURE_5020,
        _ARMATURE_5020,
        _ARMATURE_5020,
        _ARMATURE_4010,
        _ARMATURE_4010,
    ),
)

# Nominal standing posture [rad]: Unitree's default_angles (legs), zeros for waist and arms.
STAND_POSTURE = _per_joint(
    leg=(-0.1, 0.0, 0.0, 0.3, -0.2, 0.0), waist=(0.0, 0.0, 0.0), arm=(0.0,) * 7
)

# The walking posture (chosen here, as HRP-2's half-sitting): knees bent so that the ZMP
# walker keeps its CoM at a constant height below the straight-leg height (hip pitch + knee +
# ankle pitch = 0 keeps the soles flat). The pelvis is 4.2 cm lower than in STAND_POSTURE
# (0.742 against 0.785 m) and the CoM at 0.665 m; HRP-2's half-sitting bends its knee 0.87 rad
# for a 5.7 cm drop. The arms hang as in STAND_POSTURE.
HALF_SITTING_POSTURE = _per_joint(
    leg=(-0.4, 0.0, 0.0, 0.8, -0.4, 0.0), waist=(0.0, 0.0, 0.0), arm=(0.0,) * 7
)


def _mirrored(posture: dict[str, float], arm) -> dict[str, float]:
    """``posture`` with the arms of ``arm`` (the left arm's values; roll and yaw mirrored on
    the right, as the URDF's ranges are)."""
    values = dict(posture)
    for side in SIDES:
        sign = -1.0 if side == "right" else 1.0
        for joint, q in zip(ARM_JOINTS[side], arm, strict=True):
            values[joint] = sign * q if ("roll" in joint or "yaw" in joint) else q
    return values


# The carry posture (chosen): HALF_SITTING_POSTURE's legs with the upper arms raised 0.3 rad
# forward, the elbows bent 0.3 rad so that the forearms stay level, and the wrists turned
# 1.45 rad (of their ±1.61) so that the palms face forward: the grasp frames' z axes point
# 11.6° inward of +x, the grasp sites at x 0.28 m, y ±0.22 m, z 0.85 m from the pelvis's
# ground point (measured, tests/test_robot_g1.py); the CoM at 0.667 m, 5.4 cm ahead of it.
CARRY_POSTURE = _mirrored(HALF_SITTING_POSTURE, (-0.3, 0.0, 0.0, 0.3, 0.0, 0.0, 1.45))

FOOT_BODIES = {side: f"{side}_ankle_roll_link" for side in SIDES}
# The rubber hand stays its own body in MuJoCo (its wrist F/T site is referenced by sensors,
# so the compiler does not fuse it into the wrist-yaw link) and is a frame in Pinocchio.
HAND_BODIES = {side: f"{side}_rubber_hand" for side in SIDES}
IMU_LINK = "imu_in_pelvis"  # the pelvis IMU that Unitree's deploy config reads (imu_type)


# Sole box in the ankle-roll frame [m]: centre and full edge lengths (x, y, z). Its bottom face
# is the mesh's bottom (z −0.0354); the 10 mm thickness is chosen.
SOLE_SIZE = (0.2082, 0.0756, 0.010)
SOLE_CENTER = (0.0383, 0.0, -0.0354 + 0.5 * SOLE_SIZE[2])
_SOLE_BOTTOM = (SOLE_CENTER[0], 0.0, -0.0354)

# Grasp frame {H} in the rubber-hand frame, as for hrp2_like: z = palm normal (into a grasped
# object; the palms face each other at the zero configuration, −y for the left hand), y = along
# the fingers (+x), x = y × z.
GRASP_POS = {"right": (0.05, 0.013, 0.0), "left": (0.05, -0.013, 0.0)}
GRASP_QUAT = {  # w-x-y-z
    "right": (0.5, -0.5, -0.5, -0.5),  # columns x_H = +z, y_H = +x, z_H = +y
    "left": (0.5, 0.5, 0.5, -0.5),  # columns x_H = −z, y_H = +x, z_H = −y
}


@dataclass(frozen=True)
class SiteSpec:
    """A site we add: ``name`` on URDF link ``link`` at ``pos`` [m] with ``quat`` (w-x-y-z).

    The same placement becomes a MuJoCo site (:mod:`~coop_envs.robot.g1.mjcf`) and a Pinocchio
    operational frame (:mod:`~coop_envs.robot.g1.pinocchio_model`).
    """

    name: str
    link: str
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if len(self.pos) != 3 or len(self.quat) != 4:
            raise ValueError(
                f"site {self.name!r}: pos needs 3 values and quat 4, got {self.pos}, {self.quat}"
            )
        if abs(math.fsum(q * q for q in self.quat) - 1.0) > 1e-12:
            raise ValueError(f"site {self.name!r}: quat must be a unit quaternion, got {self.quat}")


# Every site, in the order the model lists them. F/T sites: the ankle one at the ankle-roll
# axes (origin of the foot link), the wrist one where the hand mounts on the wrist-yaw link.
SITES = (
    SiteSpec(IMU_SITE, IMU_LINK),
    *(SiteSpec(SOLE_SITES[s], FOOT_BODIES[s], _SOLE_BOTTOM) for s in SIDES),
    *(SiteSpec(GRASP_SITES[s], HAND_BODIES[s], GRASP_POS[s], GRASP_QUAT[s]) for s in SIDES),
    *(SiteSpec(ANKLE_FT_SITES[s], FOOT_BODIES[s]) for s in SIDES),
    *(SiteSpec(WRIST_FT_SITES[s], HAND_BODIES[s]) for s in SIDES),
)


# The walking controller's parameters for the G1 (WalkingControllerConfig fields; the others
# keep HRP-2's values, timing, DCM gain and ZMP margin included). ankle_damping D: the foot
# damping corrects an ankle-torque error with the time constant D/kp; HRP-2's 400 N·m·s/rad
# against its 10⁴ N·m/rad ankle servos is 40 ms, and the G1's ankles (kp 30 × 40 N·m/rad) get
# the same 40 ms with D = 48. Measured at 10× (8–10 s at 0.1 m/s, the 40 N push, seeds 0 and
# 1): D = 400 (HRP-2's) 6.9 and 18.0 mm minimum ZMP margin, 100: 6.9 / 18.0, 40: 9.1 / 18.3,
# and 16 (the 40 ms of 10×): 11.5 / 18.8 mm. docs/g1.md has the full runs.
WALKING = {"ankle_damping": 48.0}


# The symmetry-type law's parameters for G1 teams of two and four (SymmetryConfig fields,
# merged onto the team default; CarryConfig.symmetry_for). HRP-2's (3e-6, 3e-6, 1e-7) m/N on
# the raw F/T remove only the internal force below ≈ 0.5 Hz on the G1, and ten times those x, y
# gains oscillate on the raw reading (two G1s, seed 0: peak 268 N) but not behind a 50 ms
# low-pass; z three times HRP-2's. Four G1s take the same, without the four-HRP-2 team's ×3/×4
# lateral raise, which puts their peak above position-only's (27.5 against 18.4 N, seed 0).
# Two G1s straight, seeds 0-9, path started by a 1 s ramp: F^I peak 10.6 N mean against
# position-only's 16.5 N (HRP-2's gains: 13.7 N on seeds 0 and 1). docs/g1.md, "The team law's
# gains", has the sweep (run, where it set gains, at HRP-2's foot damping D = 400: 8.2 / 7.6 N).
TEAM_LAW = {
    "force_gain": (3e-5, 3e-5, 3e-7),
    "wrench_filter": 0.05,
    "label_gain_scale": {},
}

# How G1 teams pick each robot's first swing foot (CarryConfig.gait_phase): every first stance
# foot on the object's +y side, so that the robots sway sideways together. With the planner's
# own choice four G1s start in a mixed pattern (two robots on each side) whose sway squeezes the
# object between the pairs: seeds 0-4, straight, 20 s, 1 s ramp, the symmetry type's F^I peak
# 18.9, 18.5, 17.5, 16.9, 19.8 N with the planner's choice against 15.7, 15.4, 14.6, 15.6,
# 16.7 N in phase (docs/g1.md, "The team's gait phase").
TEAM_GAIT_PHASE = "in_phase"
