"""The grasp posture: arm joint angles that put both palms on the box's ±y faces.

Solved once, offline, by damped least squares on the robot's own Pinocchio model (legs and
chest at half sitting, base fixed): for each arm, ``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with the 6D pose
error ``e = [p_des − p; log(R_des Rᵀ)]`` of its grasp frame {H} (Nakamura and Hanafusa 1986,
Wampler 1986), clipped to the joint ranges.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from coop_envs.robot import names as C
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import robot_spec

__all__ = ["PostureError", "grasp_frame_targets", "grasp_posture"]

_HOAP2 = robot_spec("hoap2_like")  # §6.5 runs on the HOAP-2-scale humanoid


class PostureError(RuntimeError):
    """The arm IK did not reach the palm poses (object out of reach or beyond joint ranges)."""


def grasp_frame_targets(object_position, half_width: float) -> dict[str, tuple]:
    """Desired {H} poses in {W}: palm centres on the box faces y = ±half_width, palm normals
    (z of {H}) into the box, fingers (y of {H}) forward along +x.

    Returns ``{side: (position (3,), rotation (3, 3))}``.
    """
    centre = np.asarray(object_position, dtype=float)
    fingers = np.array([1.0, 0.0, 0.0])
    targets = {}
    for side, sign in (("right", 1.0), ("left", -1.0)):
        z = np.array([0.0, sign, 0.0])  # right palm at −y pushes along +y
        targets[side] = (
            centre + np.array([0.0, -sign * half_width, 0.0]),
            np.column_stack([np.cross(fingers, z), fingers, z]),
        )
    return targets


def grasp_posture(
    model: HumanoidModel, object_position, half_width: float, iterations: int = 200
) -> np.ndarray:
    """Pinocchio q (35,) at half sitting with the arms on the box (object at ``object_position``
    in {W}, base at its half-sitting pose).

    Raises:
        PostureError: a palm stays more than 0.1 mm or 1 mrad from its target.
    """
    q = model.q_half_sitting.copy()
    lower, upper = model.model.lowerPositionLimit, model.model.upperPositionLimit
    targets = grasp_frame_targets(object_position, half_width)
    columns = {
        side: [6 + _HOAP2.actuated_joints.index(j) for j in arm]
        for side, arm in zip(C.SIDES, _HOAP2.arm_joints, strict=True)
    }
    for _ in range(iterations):
        model.forward(q)
        for side in C.SIDES:
            position, rotation = model.frame_pose(C.GRASP_SITES[side])
            p_des, r_des = targets[side]
            error = np.concatenate([p_des - position, pin.log3(r_des @ rotation.T)])
            jac = model.frame_jacobian(C.GRASP_SITES[side])[:, columns[side]]  # (6, 7)
            step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), error)
            rows = [c + 1 for c in columns[side]]  # q has one more coordinate (quaternion)
            q[rows] = np.clip(q[rows] + step, lower[rows], upper[rows])
    model.forward(q)
    for side in C.SIDES:
        position, rotation = model.frame_pose(C.GRASP_SITES[side])
        p_des, r_des = targets[side]
        dp = float(np.linalg.norm(p_des - position))
        dr = float(np.linalg.norm(pin.log3(r_des @ rotation.T)))
        if dp > 1e-4 or dr > 1e-3:
            raise PostureError(
                f"{side} palm misses its target by {dp * 1e3:.2f} mm and {dr * 1e3:.2f} mrad; "
                "move the object closer to the shoulders"
            )
    return q
