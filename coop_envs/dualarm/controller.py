"""Torque-level whole-body motion/force control of a humanoid that holds an object between its
palms (Figs. 6.30–6.32).

The chapter builds on the closed-chain controller of its §5.12.1, which is not in our
reference. This module derives it from the standard task-space inverse-dynamics literature:

**Robot model.** Floating base, v = [v_base; ω_base; q̇] (34,) (Pinocchio, base-frame axes):

    M(q) v̇ + h(q, v) + D q̇ = Sᵀ τ + J_feetᵀ λ − J_Hᵀ F_H^W                      (1)

with λ the ground wrenches on the soles and F_H^W the palm wrenches on the object (the
object pushes back with −F_H^W), all at the frame origins in {W} axes; J the
``LOCAL_WORLD_ALIGNED`` frame Jacobians (Featherstone, *Rigid Body Dynamics Algorithms*, 2008).

**Motion optimisation (Fig. 6.31), acceleration-level null-space prioritisation** (Nakamura,
Hanafusa and Yoshikawa 1987; Siciliano and Slotine 1991; at the acceleration level, Sentis and
Khatib 2005, de Lasa, Mordatch and Hertzmann 2010). Task k asks ``J_k v̇ = ẍ_k* − J̇_k v``;
with P_0 = E,

    v̇_k = v̇_{k−1} + (J_k P_{k−1})⁺ (ẍ_k* − J̇_k v − J_k v̇_{k−1}),
    P_k = P_{k−1} − (J_k P_{k−1})⁺ (J_k P_{k−1}).                                 (2)

Level 0 is the contact constraint of the standing feet, J_feet v̇ = −J̇_feet v. Then the four
levels of §6.5.2:

1. balance: CoM ``c̈* = K_pc (c_0 − c) − K_dc ċ`` and base orientation
   ``ω̇* = K_pb log(R_0 Rᵀ) − K_db ω``;
2. object motion with the closed loop: both palms move with the object's reference
   acceleration (6.93), ``a_Hj* = v̇_O^ref + ω̇_O^ref × r_j + ω_O × (ω_O × r_j)``,
   ``ω̇_Hj* = ω̇_O^ref`` (r_j = p_Hj − p_O: the loop hands–object is a rigid body), plus a
   tangential and rotational PD on each palm's drift relative to the object estimate (the
   loop closure) and a damping ``−kv_normal (n·(v_Hj − v_Hj*)) n`` of its normal velocity;
3. the mobility directions left: the chest joints toward their initial angles;
4. joint damping ``q̈* = −K_q q̇`` in what remains.

**Force optimisation (Fig. 6.32).** F_O from the object dynamics (6.91)–(6.92) (or their
reduced form) at V̇_O^ref; the squeeze by the force law (6.94) projected onto N(C_cO),

    F_int^ref = P_N [F_sq + K_fH (F_sq − F_H^meas)],                              (3)

with F_sq = s (e_z, e_z) (both palms push along their normals with s [N]) and F_H^meas the
palm wrenches (wrist F/T) in the contact frames; then the palm QP of
:mod:`~coop_envs.dualarm.wrench_qp` under the palm cones, and the foot QP that balances the
base rows of (1) under the sole cones. The chapter's (6.94) also has a velocity term
−K_vH V̄_H^c. Here the palms' velocity is damped at the motion level instead: level 2 damps
each palm's normal velocity relative to the rigid object (``kv_normal``), and its loop
closure damps the tangential and angular ones. As a force term, −K_vH P_N V_H (the palm
twists in their contact frames, their internal part), it measured worse with K_vH = 5 N·s/m
(seed 0, squeeze 10 N: slip 1.52 → 1.80 mm, turn about the normal 3.9 → 5.3 mrad; squeeze
0 N: slip 1.90 → 3.70 mm; docs/dualarm.md "(6.94): the velocity term"), so (3) leaves it out.

**Torques.** The joint rows of (1) with v̇ from (2): ``τ = [M v̇ + h − J_feetᵀ λ +
J_Hᵀ F_H^W]_joints + D q̇`` (the torque of a contact-consistent inverse dynamics, Mistry,
Buchli and Schaal 2010; Righetti et al. 2013).

**What it reads.** Encoders, the IMU, the wrist F/T sensors (:class:`~coop_envs.sim.sensors.
SensorReading`), its own Pinocchio model, and at the reset the base and object poses
(perception at the start, docs/design.md "Purpose and users"). The base position follows from
the feet standing where they stood at the reset, its velocity from J_feet v = 0; the object's
pose and twist from the palms' forward kinematics and the grasp at the reset, as §6.5.2 allows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coop_envs.dualarm.object_model import ObjectModel, contact_map
from coop_envs.dualarm.trajectory import ObjectReference
from coop_envs.dualarm.wrench_qp import ContactWrenchQP
from coop_envs.robot import names as C
from coop_envs.robot.mjcf import PARAMS_BY_NAME
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import robot_spec
from coop_envs.spatial import GRAVITY, cross3

__all__ = ["ControllerConfig", "ControllerOutput", "ShakeController"]

_HOAP2 = robot_spec("hoap2_like")  # §6.5 runs on the HOAP-2-scale humanoid

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_NOMINAL_OBJECT = ObjectModel(0.5, (1.92e-3, 0.833e-3, 1.92e-3))  # §6.5


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and models of :class:`ShakeController` (HOAP-2 scale; chosen, docs/dualarm.md).

    Attributes:
        squeeze: s of (3), the desired normal force of each palm [N].
        k_force: K_fH of (6.94) (dimensionless).
        kv_normal: level 2, damping of each palm's normal velocity relative to where the rigid
            object moves it [1/s]: the velocity damping of (6.94), at the motion level (3).
        kp_object, kv_object: K_pO = K_oO, K_vO = K_ωO of (6.93) [1/s², 1/s].
        kp_loop, kv_loop: the palms' tangential drift PD of level 2.
        kp_com, kv_com, kp_base, kv_base: level 1.
        kp_chest, kv_chest: level 3; k_damping: level 4 [1/s].
        mu_palm, mu_floor: friction the QPs assume; min_normal [N].
        palm_half_size: the palm contact rectangle [m] (square).
        object: the object model (full or reduced dynamics).
        mass_filter: time constant [s] of the reduced model's F/T mass estimate.
    """

    squeeze: float = 10.0
    k_force: float = 0.5
    kv_normal: float = 5.0
    kp_object: float = 400.0
    kv_object: float = 40.0
    kp_loop: float = 400.0
    kv_loop: float = 40.0
    kp_com: float = 100.0
    kv_com: float = 20.0
    kp_base: float = 100.0
    kv_base: float = 20.0
    kp_chest: float = 100.0
    kv_chest: float = 20.0
    k_damping: float = 10.0
    mu_palm: float = 0.5
    mu_floor: float = 1.0
    min_normal: float = 0.2
    palm_half_size: float = 0.025
    object: ObjectModel = _NOMINAL_OBJECT
    mass_filter: float = 0.1

    def __post_init__(self) -> None:
        for name in ("squeeze", "k_force", "kv_normal", "k_damping", "min_normal"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number ≥ 0, got {value}")


class ControllerOutput(NamedTuple):
    """One period's command and the quantities the plots and metrics show."""

    tau: np.ndarray  # (28,) joint torques [N·m]
    palm_wrench: np.ndarray  # (2, 6) commanded palm-on-object wrenches in {H_j}
    object_wrench: np.ndarray  # (6,) F_O the dynamics demanded, {W}
    object_position: np.ndarray  # (3,) estimate from the palms' FK
    object_rotation: np.ndarray  # (3, 3)
    object_twist: np.ndarray  # (6,)
    com: np.ndarray  # (3,) estimated CoM
    base_rotation: np.ndarray  # (3, 3) from the IMU
    mass_estimate: float  # M̂_O [kg] (reduced model)


def _pinv(mat: np.ndarray, tolerance: float = 1e-8) -> np.ndarray:
    """Moore–Penrose pseudo-inverse ``Jᵀ U Σ⁻² Uᵀ`` from the eigen-decomposition of the small
    ``J Jᵀ = U Σ² Uᵀ``, directions with σ² below ``tolerance`` · σ²_max dropped (so the null-space
    update of (2) stays an exact projector)."""
    gram = mat @ mat.T
    values, vectors = np.linalg.eigh(gram)
    keep = values > tolerance * max(values[-1], 1e-300)
    vectors = vectors[:, keep]
    return mat.T @ (vectors / values[keep]) @ vectors.T


class _Kinematics(NamedTuple):
    """What one period's forward kinematics gives (Pinocchio, {W} axes, ``LOCAL_WORLD_ALIGNED``)."""

    mass_matrix: np.ndarray  # (34, 34) M(q)
    nle: np.ndarray  # (34,) h(q, v)
    com: np.ndarray  # (3,)
    com_vel: np.ndarray  # (3,)
    com_drift: np.ndarray  # (3,) J̇_c v
    jac_com: np.ndarray  # (3, 34)
    feet_jac: np.ndarray  # (12, 34) right then left sole
    feet_drift: np.ndarray  # (12,) J̇_feet v
    feet_rot: np.ndarray  # (2, 3, 3)
    palm_jac: list  # 2 × (6, 34)
    palm_pos: np.ndarray  # (2, 3)
    palm_rot: np.ndarray  # (2, 3, 3)
    palm_twist: np.ndarray  # (2, 6) [v; ω] at the palm origins
    palm_drift: list  # 2 × (6,) J̇_H v
    base_rot: np.ndarray  # (3, 3) the waist


class _ObjectEstimate(NamedTuple):
    """The object's pose and twist from the palms' forward kinematics, {W}."""

    position: np.ndarray  # (3,)
    rotation: np.ndarray  # (3, 3)
    velocity: np.ndarray  # (3,)
    omega: np.ndarray  # (3,)


class _TaskHierarchy:
    """The acceleration-level null-space prioritisation (2): tasks added in priority order."""

    def __init__(self, nv: int) -> None:
        self.dv = np.zeros(nv)
        self._proj = np.eye(nv)

    def add(self, jac: np.ndarray, target: np.ndarray) -> None:
        """Task ``J v̇ = target`` in the null space of the tasks added before."""
        jp = jac @ self._proj
        pinv = _pinv(jp)
        self.dv = self.dv + pinv @ (target - jac @ self.dv)
        self._proj = self._proj - pinv @ jp


class ShakeController:
    """The controller of the module doc for one robot.

    Args:
        model: the robot's :class:`HumanoidModel` (``hoap2_like``).
        config: gains and models.
        dt: control period [s].
    """

    def __init__(self, model: HumanoidModel, config: ControllerConfig, dt: float) -> None:
        self.model = model
        self.config = config
        self.dt = dt
        pm = model.model
        self._pm, self._pd = pm, model.data
        self._feet = [model.frame_id(C.SOLE_SITES[s]) for s in C.SIDES]
        self._palms = [model.frame_id(C.GRASP_SITES[s]) for s in C.SIDES]
        self._chest = np.array([6 + _HOAP2.actuated_joints.index(j) for j in _HOAP2.torso_joints])
        self._damping = model.damping
        h = config.palm_half_size
        self._palm_qp = ContactWrenchQP(config.mu_palm, h, h, config.min_normal)
        params = PARAMS_BY_NAME["hoap2_like"]
        self._foot_qp = ContactWrenchQP(
            config.mu_floor, 0.5 * params.sole_length, 0.5 * params.sole_width, 0.5
        )
        squeeze = np.zeros(12)
        squeeze[[2, 8]] = config.squeeze
        self._squeeze = squeeze
        self._unit_squeeze = (
            squeeze / config.squeeze if config.squeeze > 0 else np.eye(12)[2] + np.eye(12)[8]
        )

    def reset(self, joint_pos, imu_quat, base_position, object_position, object_rotation) -> None:
        """Initialise from the first read-out and the perceived base and object poses."""
        q = np.concatenate([base_position, _xyzw(imu_quat), joint_pos])
        model, data = self._pm, self._pd
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        self._feet_anchor = np.array([data.oMf[f].translation for f in self._feet])  # (2, 3)
        self._feet_rot = np.array([data.oMf[f].rotation for f in self._feet])
        # the grasp: object pose in each palm frame (rigid until it slips)
        self._grasp = []
        for f in self._palms:
            oMh = data.oMf[f]
            self._grasp.append(
                (
                    oMh.rotation.T @ (object_position - oMh.translation),
                    oMh.rotation.T @ object_rotation,
                )
            )
        self._com0 = pin.centerOfMass(model, data, q).copy()
        self._base_rot0 = data.oMi[1].rotation.copy()
        self._chest0 = q[self._chest + 1].copy()
        self._mass = self.config.object.mass
        self._lambda = None
        self.last_estimate = None

    # ---- estimation ----
    def _estimate(self, reading_joint_pos, reading_joint_vel, imu_quat, gyro):
        model, data = self._pm, self._pd
        q = np.concatenate([np.zeros(3), _xyzw(imu_quat), reading_joint_pos])
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        offset = np.mean([data.oMf[f].translation for f in self._feet], axis=0)
        q[:3] = np.mean(self._feet_anchor, axis=0) - offset
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        v = np.concatenate([np.zeros(3), gyro, reading_joint_vel])
        jac = np.vstack([pin.getFrameJacobian(model, data, f, _LWA)[:3] for f in self._feet])
        v[:3] = np.linalg.lstsq(jac[:, :3], -jac[:, 3:] @ v[3:], rcond=None)[0]
        return q, v

    def step(
        self, reading, reference: ObjectReference, estimate_mass: bool, squeeze_offset: float = 0.0
    ) -> ControllerOutput:
        """One control period: torques from the read-out (one robot's rows) and the reference.

        Args:
            reading: :class:`~coop_envs.sim.sensors.SensorReading` of this robot (leading axis
                dropped: joint_pos (28,), imu_quat (4,), imu_gyro (3,), hand_wrench (2, 6)).
            reference: the desired object motion at this period.
            estimate_mass: update the reduced model's F/T mass estimate (object held still).
            squeeze_offset: added to the squeeze setpoint s [N] (a learning residual).
        """
        q, v = self._estimate(
            reading.joint_pos, reading.joint_vel, reading.imu_quat, reading.imu_gyro
        )
        kin = self._kinematics(q, v)
        obj = self._object_estimate(kin)
        acc_ref = self._object_acceleration(reference, obj)
        dv = self._motion(q, v, kin, obj, acc_ref)
        if estimate_mass and self.config.object.reduced:
            self._update_mass(reading.hand_wrench, kin.palm_rot)
        object_wrench, palm = self._palm_wrenches(
            reading.hand_wrench, kin, obj, acc_ref, squeeze_offset
        )
        tau = self._torques(v, kin, dv, palm)
        twist = np.concatenate([obj.velocity, obj.omega])
        self.last_estimate = (obj.position, obj.rotation, twist)
        return ControllerOutput(
            tau=tau,
            palm_wrench=palm.reshape(2, 6),
            object_wrench=object_wrench,
            object_position=obj.position,
            object_rotation=obj.rotation,
            object_twist=twist,
            com=kin.com,
            base_rotation=kin.base_rot.copy(),
            mass_estimate=self._mass,
        )

    # ---- one period, by concern ----
    def _kinematics(self, q: np.ndarray, v: np.ndarray) -> _Kinematics:
        """Dynamics, CoM, the feet's and palms' Jacobians, poses, twists and drifts at (q, v)."""
        model, data = self._pm, self._pd
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        mass_matrix = pin.crba(model, data, q)
        mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
        nle = pin.nonLinearEffects(model, data, q, v).copy()
        com = pin.centerOfMass(model, data, q, v, np.zeros(model.nv)).copy()
        com_vel = data.vcom[0].copy()
        com_drift = data.acom[0].copy()
        jac_com = pin.jacobianCenterOfMass(model, data, q, False).copy()
        palm_jac = [pin.getFrameJacobian(model, data, f, _LWA) for f in self._palms]
        return _Kinematics(
            mass_matrix=mass_matrix,
            nle=nle,
            com=com,
            com_vel=com_vel,
            com_drift=com_drift,
            jac_com=jac_com,
            feet_jac=np.vstack([pin.getFrameJacobian(model, data, f, _LWA) for f in self._feet]),
            feet_drift=np.concatenate([_classical(model, data, f) for f in self._feet]),
            feet_rot=np.array([data.oMf[f].rotation for f in self._feet]),
            palm_jac=palm_jac,
            palm_pos=np.array([data.oMf[f].translation for f in self._palms]),
            palm_rot=np.array([data.oMf[f].rotation for f in self._palms]),
            palm_twist=np.array([j @ v for j in palm_jac]),
            palm_drift=[_classical(model, data, f) for f in self._palms],
            base_rot=data.oMi[1].rotation,
        )

    def _object_estimate(self, kin: _Kinematics) -> _ObjectEstimate:
        """The object's pose and twist from the palms' FK and the grasp of the reset."""
        palm_pos, palm_twist = kin.palm_pos, kin.palm_twist
        estimates = [
            (p + r @ rel_p, r @ rel_r)
            for p, r, (rel_p, rel_r) in zip(palm_pos, kin.palm_rot, self._grasp, strict=True)
        ]
        position = 0.5 * (estimates[0][0] + estimates[1][0])
        half = pin.exp3(0.5 * pin.log3(estimates[0][1].T @ estimates[1][1]))
        velocity = 0.5 * sum(
            palm_twist[j, :3] + cross3(palm_twist[j, 3:], position - palm_pos[j]) for j in range(2)
        )
        return _ObjectEstimate(
            position=position,
            rotation=estimates[0][1] @ half,
            velocity=velocity,
            omega=0.5 * (palm_twist[0, 3:] + palm_twist[1, 3:]),
        )

    def _object_acceleration(self, reference: ObjectReference, obj: _ObjectEstimate):
        """V̇_O^ref (6,) of (6.93), {W}."""
        cfg = self.config
        acc_ref = reference.acceleration.copy()
        acc_ref[:3] += cfg.kv_object * (reference.twist[:3] - obj.velocity) + cfg.kp_object * (
            reference.position - obj.position
        )
        acc_ref[3:] += cfg.kv_object * (reference.twist[3:] - obj.omega) + cfg.kp_object * pin.log3(
            reference.rotation @ obj.rotation.T
        )
        return acc_ref

    def _motion(self, q, v, kin: _Kinematics, obj: _ObjectEstimate, acc_ref) -> np.ndarray:
        """v̇ (34,) of the prioritised levels (2): feet, balance, palms, chest, damping."""
        cfg = self.config
        nv = self._pm.nv
        tasks = _TaskHierarchy(nv)
        tasks.add(kin.feet_jac, -kin.feet_drift)
        tasks.add(*self._balance_task(v, kin))
        tasks.add(np.vstack(kin.palm_jac), self._palm_targets(kin, obj, acc_ref))
        chest_jac = np.zeros((2, nv))
        chest_jac[[0, 1], self._chest] = 1.0
        tasks.add(
            chest_jac,
            cfg.kp_chest * (self._chest0 - q[self._chest + 1]) - cfg.kv_chest * v[self._chest],
        )
        joints = np.zeros((nv - 6, nv))
        joints[:, 6:] = np.eye(nv - 6)
        tasks.add(joints, -cfg.k_damping * v[6:])
        return tasks.dv

    def _balance_task(self, v, kin: _Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """Level 1: the CoM and base-orientation rows (6, 34) and their target (6,)."""
        cfg = self.config
        base_rot = kin.base_rot
        jac_base = np.zeros((3, self._pm.nv))
        jac_base[:, 3:6] = base_rot
        omega_base = base_rot @ v[3:6]
        target = np.concatenate(
            [
                cfg.kp_com * (self._com0 - kin.com) - cfg.kv_com * kin.com_vel - kin.com_drift,
                cfg.kp_base * pin.log3(self._base_rot0 @ base_rot.T) - cfg.kv_base * omega_base,
            ]
        )
        return np.vstack([kin.jac_com, jac_base]), target

    def _palm_targets(self, kin: _Kinematics, obj: _ObjectEstimate, acc_ref) -> np.ndarray:
        """Level 2 (12,): each palm with the rigid object (6.93), plus the loop-closure PD."""
        cfg = self.config
        omega = obj.omega
        targets = []
        for j in range(2):
            palm_pos, palm_rot, palm_twist = kin.palm_pos[j], kin.palm_rot[j], kin.palm_twist[j]
            arm = palm_pos - obj.position
            lin = acc_ref[:3] + cross3(acc_ref[3:], arm) + cross3(omega, cross3(omega, arm))
            # loop closure: tangential drift of the palm from where the rigid object puts it
            p_star = obj.position + obj.rotation @ self._grasp_palm_offset(j)
            v_star = obj.velocity + cross3(omega, arm)
            normal = palm_rot[:, 2]
            tangential = np.eye(3) - np.outer(normal, normal)
            lin = lin + tangential @ (
                cfg.kp_loop * (p_star - palm_pos) + cfg.kv_loop * (v_star - palm_twist[:3])
            )
            lin = lin - cfg.kv_normal * np.outer(normal, normal) @ (palm_twist[:3] - v_star)
            rot_star = obj.rotation @ self._grasp[j][1].T  # where the rigid object puts palm j
            ang = (
                acc_ref[3:]
                + cfg.kp_loop * pin.log3(rot_star @ palm_rot.T)
                + cfg.kv_loop * (omega - palm_twist[3:])
            )
            targets.append(np.concatenate([lin, ang]) - kin.palm_drift[j])
        return np.concatenate(targets)

    def _update_mass(self, hand_wrench, palm_rot) -> None:
        """The reduced model's M̂_O: the F/T-measured lift through a first-order filter."""
        lifted = sum(palm_rot[j] @ hand_wrench[j, :3] for j in range(2))[2]
        alpha = self.dt / (self.config.mass_filter + self.dt)
        self._mass += alpha * (lifted / GRAVITY - self._mass)

    def _palm_wrenches(
        self, hand_wrench, kin: _Kinematics, obj: _ObjectEstimate, acc_ref, squeeze_offset
    ):
        """F_O (6,) of (6.91)–(6.92) and the palm wrenches (12,) of the palm QP, {H_j}."""
        cfg = self.config
        object_wrench = cfg.object.wrench(acc_ref, obj.omega, obj.rotation, self._mass)
        cmap = contact_map(obj.position, kin.palm_pos, kin.palm_rot)
        cmap_pinv = _pinv(cmap)
        p_null = np.eye(12) - cmap_pinv @ cmap  # onto N(C_cO)
        measured = hand_wrench.reshape(12)
        squeeze = (
            self._squeeze * (1.0 + squeeze_offset / cfg.squeeze)
            if cfg.squeeze > 0
            else (self._unit_squeeze * squeeze_offset)
        )
        internal = p_null @ (squeeze + cfg.k_force * (squeeze - measured))
        palm_ref = cmap_pinv @ object_wrench + internal
        weight = np.array([1e3, 1e3, 1e3, 1e5, 1e5, 1e5])
        palm = self._palm_qp.solve(cmap, object_wrench, weight, palm_ref, 1.0)
        return object_wrench, palm

    def _torques(self, v, kin: _Kinematics, dv, palm) -> np.ndarray:
        """τ (28,): the joint rows of (1) with the foot QP's sole wrenches."""
        palm_world = np.zeros(12)
        for j in range(2):
            palm_world[6 * j : 6 * j + 3] = kin.palm_rot[j] @ palm[6 * j : 6 * j + 3]
            palm_world[6 * j + 3 : 6 * j + 6] = kin.palm_rot[j] @ palm[6 * j + 3 : 6 * j + 6]
        palm_jac_all = np.vstack(kin.palm_jac)
        rhs = kin.mass_matrix @ dv + kin.nle + palm_jac_all.T @ palm_world
        feet_rot = np.zeros((12, 12))
        for k in range(2):
            r = kin.feet_rot[k]
            feet_rot[6 * k : 6 * k + 3, 6 * k : 6 * k + 3] = r
            feet_rot[6 * k + 3 : 6 * k + 6, 6 * k + 3 : 6 * k + 6] = r
        base_map = kin.feet_jac.T[:6] @ feet_rot  # (6, 12): local sole wrenches → base rows
        if self._lambda is None:
            self._lambda = np.zeros(12)
            self._lambda[[2, 8]] = 0.5 * (self.model.mass + self.config.object.mass) * GRAVITY
        lam = self._foot_qp.solve(base_map, rhs[:6], np.full(6, 1e3), self._lambda, 1e-3)
        self._lambda = lam
        return (rhs - kin.feet_jac.T @ (feet_rot @ lam))[6:] + self._damping * v[6:]

    @property
    def mass_estimate(self) -> float:
        """The object mass the controller uses [kg] (the F/T estimate with the reduced model)."""
        return self._mass

    def _grasp_palm_offset(self, j: int) -> np.ndarray:
        """Palm j's origin in the object frame, from the grasp of the reset."""
        rel_p, rel_r = self._grasp[j]
        return -rel_r.T @ rel_p


def _xyzw(quat_wxyz) -> np.ndarray:
    return np.array([quat_wxyz[1], quat_wxyz[2], quat_wxyz[3], quat_wxyz[0]])


def _classical(model, data, frame: int) -> np.ndarray:
    """J̇ v of a frame: its classical acceleration at zero v̇ (after forwardKinematics(q, v, 0))."""
    acc = pin.getFrameClassicalAcceleration(model, data, frame, _LWA)
    return np.concatenate([acc.linear, acc.angular])
