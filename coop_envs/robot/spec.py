"""What the controllers, the scene and the read-out need to know about one robot model.

A :class:`RobotSpec` names the robot's joints by role and its bodies; every site, sensor and
actuator name is common to all robots (:mod:`coop_envs.robot.names`). Each robot folder under
``coop_envs/robot/`` provides one (:mod:`coop_envs.robot.registry` builds them by name), and
nothing outside ``coop_envs/robot/`` names a robot's joints: it reads them from the spec.

Rows right, left wherever a field has a side axis (:data:`~coop_envs.robot.names.SIDES`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop_envs.robot.names import SIDES

__all__ = ["RobotSpec"]


@dataclass(frozen=True)
class RobotSpec:
    """The names of one robot model and the joint roles the controller uses.

    Attributes:
        name: the robot's name (``"hrp2_like"``, ``"hoap2_like"``, ``"g1"``).
        actuated_joints: the order of ``qpos[7:]``, ``qvel[6:]``, of each actuator group and of
            the encoder sensors (the same in the MuJoCo and the Pinocchio model).
        leg_joints: the six joints of each leg, rows right, left, from the hip to the ankle in
            the robot's own order (the swing levelling solves for them through the leg's
            Jacobian, so any order of the six works).
        ankle_joints: (pitch, roll) of each ankle, rows right, left: the joints the foot
            damping control moves (pitch about the foot's y axis, roll about its x axis).
        arm_joints: the seven joints of each arm, rows right, left, shoulder to wrist.
        torso_joints: the joints between the base and the shoulders (HRP-2's chest yaw and
            pitch, the G1's waist yaw, roll and pitch).
        root_body: the floating base (its free joint is ``root_joint``).
        root_joint: the base's free joint (MuJoCo) and free flyer (Pinocchio).
        foot_bodies, hand_bodies: rows right, left: the bodies carrying the sole and ankle F/T
            sites and the grasp and wrist F/T sites.
    """

    name: str
    actuated_joints: tuple[str, ...]
    leg_joints: tuple[tuple[str, ...], tuple[str, ...]]
    ankle_joints: tuple[tuple[str, str], tuple[str, str]]
    arm_joints: tuple[tuple[str, ...], tuple[str, ...]]
    torso_joints: tuple[str, ...]
    root_body: str
    foot_bodies: tuple[str, str]
    hand_bodies: tuple[str, str]
    root_joint: str = "root"

    def __post_init__(self) -> None:
        joints = self.actuated_joints
        if len(set(joints)) != len(joints):
            raise ValueError(f"{self.name}: actuated_joints has duplicates: {joints}")
        for field, rows, width in (
            ("leg_joints", self.leg_joints, 6),
            ("ankle_joints", self.ankle_joints, 2),
            ("arm_joints", self.arm_joints, 7),
        ):
            if len(rows) != len(SIDES) or any(len(row) != width for row in rows):
                raise ValueError(
                    f"{self.name}: {field} needs {len(SIDES)} rows (right, left) of {width} "
                    f"joints, got {rows}"
                )
            unknown = [j for row in rows for j in row if j not in joints]
            if unknown:
                raise ValueError(f"{self.name}: {field} names joints not actuated: {unknown}")
        for side, (ankle, leg) in enumerate(zip(self.ankle_joints, self.leg_joints, strict=True)):
            if not set(ankle) <= set(leg):
                raise ValueError(
                    f"{self.name}: the {SIDES[side]} ankle joints {ankle} are not in its leg {leg}"
                )
        unknown = [j for j in self.torso_joints if j not in joints]
        if unknown:
            raise ValueError(f"{self.name}: torso_joints names joints not actuated: {unknown}")
        for field in ("foot_bodies", "hand_bodies"):
            if len(getattr(self, field)) != len(SIDES):
                raise ValueError(f"{self.name}: {field} needs one body per side (right, left)")

    @property
    def num_actuated(self) -> int:
        """Number of actuated joints (28 on the generated humanoids, 29 on the G1)."""
        return len(self.actuated_joints)

    @property
    def nq(self) -> int:
        """Configuration size: the free joint's 7 and one per actuated joint."""
        return 7 + self.num_actuated

    @property
    def nv(self) -> int:
        """Velocity size: the free joint's 6 and one per actuated joint."""
        return 6 + self.num_actuated

    def joint_indices(self, rows) -> np.ndarray:
        """Indices into :attr:`actuated_joints` of a nested sequence of joint names."""
        return np.array(
            [[self.actuated_joints.index(j) for j in row] for row in rows], dtype=np.intp
        )

    @property
    def leg_joint_indices(self) -> np.ndarray:
        """(2, 6) indices of :attr:`leg_joints` in the actuated order, rows right, left."""
        return self.joint_indices(self.leg_joints)

    @property
    def ankle_joint_indices(self) -> np.ndarray:
        """(2, 2) indices of :attr:`ankle_joints` (pitch, roll), rows right, left."""
        return self.joint_indices(self.ankle_joints)
