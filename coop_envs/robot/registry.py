"""The robots by name: their :class:`~coop_envs.robot.spec.RobotSpec`, models and postures.

Every robot the package knows is in :data:`ROBOTS`:

* ``hrp2_like``, ``hoap2_like``: generated from a parameter set
  (:mod:`coop_envs.robot.params`, :mod:`coop_envs.robot.mjcf`); MuJoCo and Pinocchio load the
  same shipped MJCF file;
* ``g1``: the Unitree G1 (:mod:`coop_envs.robot.g1`), from the URDF of the optional
  ``example-robot-data`` (``pip install 'coop-envs[g1]'``); MuJoCo gets the spec composed
  from it, Pinocchio the URDF itself.

The scene, the Pinocchio wrapper and the controllers ask this module for a robot by name, so
that a new robot is a folder under ``coop_envs/robot/`` and one entry here (docs/design.md,
"Robots").
"""

from __future__ import annotations

import copy
import functools

import mujoco
import numpy as np
import pinocchio as pin

from coop_envs.robot import constants as family
from coop_envs.robot.g1 import constants as g1
from coop_envs.robot.names import SIDES
from coop_envs.robot.spec import RobotSpec

__all__ = [
    "ROBOTS",
    "UnknownRobotError",
    "carry_posture",
    "half_sitting_posture",
    "half_sitting_qpos",
    "mujoco_spec",
    "pinocchio_model",
    "robot_spec",
    "team_gait_phase",
    "team_law_parameters",
    "walking_parameters",
]

ROBOTS = ("hrp2_like", "hoap2_like", "g1")
_GENERATED = ("hrp2_like", "hoap2_like")


class UnknownRobotError(ValueError):
    """A robot name that is not one of :data:`ROBOTS`."""


def _check(name: str) -> str:
    if name not in ROBOTS:
        raise UnknownRobotError(f"robot must be one of {list(ROBOTS)}, got {name!r}")
    return name


def _spec(name: str, joints, torso_joints: tuple[str, ...]) -> RobotSpec:
    """The spec of a robot folder's name module ``joints`` (its ``ACTUATED_JOINTS``,
    ``LEG_JOINTS``, ``ARM_JOINTS``, ``ROOT_BODY``, ``ROOT_JOINT``, ``FOOT_BODIES``,
    ``HAND_BODIES``); both folders order a leg hip → knee → ankle pitch → ankle roll."""
    return RobotSpec(
        name=name,
        actuated_joints=joints.ACTUATED_JOINTS,
        leg_joints=tuple(joints.LEG_JOINTS[s] for s in SIDES),
        ankle_joints=tuple(joints.LEG_JOINTS[s][4:6] for s in SIDES),
        arm_joints=tuple(joints.ARM_JOINTS[s] for s in SIDES),
        torso_joints=torso_joints,
        root_body=joints.ROOT_BODY,
        root_joint=joints.ROOT_JOINT,
        foot_bodies=tuple(joints.FOOT_BODIES[s] for s in SIDES),
        hand_bodies=tuple(joints.HAND_BODIES[s] for s in SIDES),
    )


_SPECS = {
    **{name: _spec(name, family, family.CHEST_JOINTS) for name in _GENERATED},
    "g1": _spec("g1", g1, g1.WAIST_JOINTS),
}


def robot_spec(name: str) -> RobotSpec:
    """The :class:`RobotSpec` of robot ``name`` (needs no model file, no optional extra)."""
    return _SPECS[_check(name)]


def mujoco_spec(name: str, visual_meshes: bool = True) -> mujoco.MjSpec:
    """The MuJoCo model of robot ``name`` alone (no floor), as a fresh :class:`mujoco.MjSpec`
    with its ``half_sitting`` keyframe.

    Args:
        visual_meshes: for the G1, whether to load its STL meshes as visual geoms (the
            generated robots' links are boxes, always present).

    Raises:
        G1NotInstalledError: ``name`` is ``"g1"`` and its extra is not installed.
    """
    if _check(name) in _GENERATED:
        from coop_envs.robot.mjcf import asset_path

        return mujoco.MjSpec.from_file(str(asset_path(name)))
    from coop_envs.robot.g1.mjcf import build_spec

    return build_spec(visual_meshes)


def pinocchio_model(name: str) -> pin.Model:
    """The Pinocchio model of robot ``name``, free flyer ``root`` first (nq = 7 + joints)."""
    if _check(name) in _GENERATED:
        from coop_envs.robot.mjcf import asset_path

        return pin.buildModelFromMJCF(str(asset_path(name)))
    from coop_envs.robot.g1.pinocchio_model import build_pinocchio_model

    return build_pinocchio_model()


def half_sitting_posture(name: str) -> np.ndarray:
    """The walking controller's nominal joint angles (joints,) [rad] of robot ``name``."""
    if _check(name) in _GENERATED:
        from coop_envs.robot.mjcf import PARAMS_BY_NAME

        return PARAMS_BY_NAME[name].half_sitting()
    return np.array([g1.HALF_SITTING_POSTURE[j] for j in g1.ACTUATED_JOINTS])


def carry_posture(name: str) -> np.ndarray:
    """The half-sitting legs with the arms in front, palms forward (joints,) [rad]: the
    posture of a scene's ``grasp`` keyframe."""
    if _check(name) in _GENERATED:
        from coop_envs.robot.mjcf import PARAMS_BY_NAME

        return PARAMS_BY_NAME[name].carry_posture()
    return np.array([g1.CARRY_POSTURE[j] for j in g1.ACTUATED_JOINTS])


def half_sitting_qpos(name: str) -> np.ndarray:
    """MuJoCo qpos (nq,) of :func:`half_sitting_posture`: the base above the origin, its axes
    those of {W}, the soles flat on z = 0."""
    if _check(name) in _GENERATED:
        from coop_envs.robot.mjcf import PARAMS_BY_NAME
        from coop_envs.robot.mjcf import half_sitting_qpos as generated

        return generated(PARAMS_BY_NAME[name])
    return _g1_half_sitting_qpos().copy()


@functools.lru_cache(maxsize=1)
def _g1_half_sitting_qpos() -> np.ndarray:
    """The G1's half-sitting qpos: compiling its model for it takes ≈ 0.1 s, and a scene asks
    twice."""
    from coop_envs.robot.g1.mjcf import build_model, stand_qpos

    return stand_qpos(build_model(visual_meshes=False), g1.HALF_SITTING_POSTURE)


def walking_parameters(name: str) -> dict[str, float]:
    """The walking controller's parameters that robot ``name`` sets, as
    ``WalkingControllerConfig`` field → value (:meth:`WalkingControllerConfig.for_robot
    <coop_envs.controllers.walking.WalkingControllerConfig.for_robot>`); the others keep their
    defaults, which are HRP-2's. Empty for the generated robots."""
    if _check(name) in _GENERATED:
        return {}
    return dict(g1.WALKING)


def team_gait_phase(name: str) -> str:
    """How teams of robot ``name`` pick each robot's first swing foot, one of
    :data:`~coop_envs.controllers.carry.GAIT_PHASES`
    (:meth:`CarryConfig.gait_phase_for <coop_envs.controllers.carry.CarryConfig.gait_phase_for>`):
    ``"planner"`` for the generated robots, the G1 folder's ``TEAM_GAIT_PHASE``."""
    if _check(name) in _GENERATED:
        return "planner"
    return g1.TEAM_GAIT_PHASE


def team_law_parameters(name: str) -> dict:
    """The symmetry-type law's parameters that robot ``name`` sets for its teams (of two and of
    four), as ``SymmetryConfig`` field → value, merged onto the team default
    (:meth:`CarryConfig.symmetry_for <coop_envs.controllers.carry.CarryConfig.symmetry_for>`);
    the others keep the team default, which was sized on HRP-2. Empty for the generated
    robots."""
    if _check(name) in _GENERATED:
        return {}
    return copy.deepcopy(g1.TEAM_LAW)  # its mappings are the caller's to keep, not shared
