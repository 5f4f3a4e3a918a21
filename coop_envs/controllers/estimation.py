"""Step 1 of the walking loop, the state estimate, for every robot of every team at once.

A robot knows its encoders, its IMU and its ankle F/T sensors, and nothing of the simulator
(:mod:`coop_envs.controllers.walking`, step 1). Each control period its estimate is two phases
of the controller (docs/design.md, "Phases"):

1. :func:`measure_kinematics` (:class:`KinematicsRequest`): one kinematics pass per robot at
   the measured configuration: the base orientation from the IMU, the joints from the encoders,
   the base translation 0. Pinocchio (no batched API) runs a tight loop of compiled calls per
   robot (joint Jacobians, frame placements, the CoM and its velocity) that fills (R, …)
   arrays (:class:`MeasuredKinematics`). The team law reads the hands from it
   (:func:`hand_poses`, anchored on the support of the last estimate: the pose that (6.83)
   reads "from the forward kinematics of the arms"), and the estimate of phase 2 reads the
   rest: one kinematics pass per robot per period serves both.
2. :func:`estimate` (:class:`EstimateRequest`): the base translation fixed by the assumption that
   the support feet stand flat where they were planned, weighted by the planned load shares
   α_k (:func:`~coop_envs.walking.balance.load_shares` of the planned ZMP):
   ``Σ_k α_k (p_k^plan − p_k^FK)``; the base linear velocity that makes ``Σ_k α_k v_k = 0``;
   the CoM and its (filtered) velocity, the F/T frames' poses and the ZMP the ankle F/T
   measure (:func:`~coop_envs.walking.zmp.zmp_from_ankle_ft`). One pass over (R, …) arrays.

A single robot is a batch of one. The batched arithmetic is that of one robot, operation by
operation (stacked ``matmul`` rounds as one robot's ``@``): a batch equals its robots run
alone bit for bit (``tests/test_controllers_estimation.py``).
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coop_envs.walking.balance import load_shares
from coop_envs.walking.zmp import ZmpEstimate, zmp_from_ankle_ft

__all__ = [
    "Anchored",
    "AnchoredHands",
    "Estimate",
    "EstimateRequest",
    "KinematicsAnswer",
    "KinematicsRequest",
    "MeasuredKinematics",
    "RobotEstimator",
    "anchor",
    "anchored",
    "estimate",
    "grasp_poses",
    "hand_poses",
    "measure_kinematics",
]


class MeasuredKinematics(NamedTuple):
    """The kinematics at the measured configuration (base translation 0), for R robots (leading
    axis R; one robot's row drops it). Frames' rows right, left; all in {W} axes [m]."""

    q: np.ndarray  # (R, nq) the configuration, base translation 0, unit quaternion
    soles: np.ndarray  # (R, 2, 3) sole frame origins
    sole_velocity: np.ndarray  # (R, 2, 3) sole origin velocity from the joints and the gyro
    waist_rotation: np.ndarray  # (R, 3, 3) the root joint's orientation (the IMU's)
    waist_position: np.ndarray  # (R, 3) the root joint's origin
    com: np.ndarray  # (R, 3) the CoM
    com_velocity: np.ndarray  # (R, 3) the CoM velocity with the base linear velocity 0
    ft_positions: np.ndarray  # (R, 2, 3) ankle F/T frame origins
    ft_rotations: np.ndarray  # (R, 2, 3, 3) ankle F/T frame orientations
    grasp_positions: np.ndarray  # (R, 2, 3) grasp frame origins
    grasp_rotations: np.ndarray  # (R, 2, 3, 3) grasp frame orientations


class RobotEstimator:
    """One robot's part of the batched estimate: its model, its own Pinocchio data, the frames it
    reads, its filter state and the support its last estimate was anchored on.

    Args:
        model: the robot's Pinocchio model (``pin.Model``, free-flyer root first).
        sole_frames, ft_frames, grasp_frames: (right, left) frame ids of the soles, the ankle
            F/T sensors and the grasp frames.
        ft_height: (2,) d, each ankle F/T frame's height above its sole [m].
        min_normal_force: a foot with less vertical F/T force [N] is in the air.
        blend: weight of the first-order filter on the CoM velocity, T / (T_f + T).
        feet: (2, 3) the soles' planar poses ``[x, y, ψ]`` at the start: the first anchor.

    Attributes:
        data: the Pinocchio data of the last :func:`measure_kinematics` (joint Jacobians and
            placements at the measured configuration, base translation 0).
        measured: this robot's :class:`KinematicsAnswer` of the last :func:`measure_kinematics`
            (None before).
        com_velocity: (3,) the filtered CoM velocity of the last :func:`estimate` [m/s].
        anchor_alpha, anchor_feet: the load shares (2,) and planned soles (2, 3) the last
            estimate was anchored on (both soles, half each, before the first).
        grasp_in_fk: None, or the grasp frames' poses in the anchored FK's grasp frames
            ``(offsets (2, 3), rotations (2, 3, 3))``, rows right, left, that its team
            calibrated (:func:`grasp_poses`).
    """

    def __init__(
        self, model, sole_frames, ft_frames, grasp_frames, ft_height, min_normal_force, blend, feet
    ) -> None:
        self.model = model
        self.data = model.createData()
        self.sole_frames = tuple(int(i) for i in sole_frames)
        # the frames read per robot, in the order of the batch's placement array
        self.frames = (*self.sole_frames, *ft_frames, *grasp_frames)
        self.ft_height = np.asarray(ft_height, dtype=float).copy()
        self.min_normal_force = float(min_normal_force)
        self.blend = float(blend)
        self.measured: KinematicsAnswer | None = None
        self.com_velocity = np.zeros(3)
        self.anchor_alpha = np.array([0.5, 0.5])
        self.anchor_feet = np.array(feet, dtype=float)
        self.grasp_in_fk: tuple[np.ndarray, np.ndarray] | None = None
        # per frame read (and the root joint) the velocity coordinates that move it: where its
        # LOCAL_WORLD_ALIGNED Jacobian is that of the joints (zero elsewhere)
        supported = np.zeros((len(self.sole_frames), model.nv), dtype=bool)
        for k, frame_id in enumerate(self.sole_frames):
            for joint in model.supports[model.frames[frame_id].parentJoint]:
                if joint > 0:
                    joint_model = model.joints[joint]
                    supported[k, joint_model.idx_v : joint_model.idx_v + joint_model.nv] = True
        self._sole_unsupported = ~supported
        self._views_of = None

    def views(self) -> tuple:
        """Numpy views of the fields of :attr:`data` that :func:`measure_kinematics` reads
        (each attribute access of Pinocchio builds a new array object; a view aliases the
        data's memory, which does not move for the data's life): the rotations and translations
        of :attr:`frames`' placements and of the root joint's, the joint Jacobians ``J``
        (6, nv, {W}), the CoM and its velocity. Bound again when :attr:`data` is another object
        (a copy given data of its own) and left out of copies and pickles."""
        if self._views_of is not self.data:
            data = self.data
            placements = [data.oMf[i] for i in self.frames] + [data.oMi[1]]
            self._views = (
                [placement.rotation for placement in placements],
                [placement.translation for placement in placements],
                data.J,
                data.com[0],
                data.vcom[0],
            )
            self._views_of = data
        return self._views

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("_views", None)
        state["_views_of"] = None
        return state

    @property
    def kinematics(self) -> MeasuredKinematics:
        """This robot's row of its last :func:`measure_kinematics` (views)."""
        if self.measured is None:
            raise RuntimeError("measure_kinematics has not run for this robot yet")
        return self.measured.row()


class KinematicsRequest(NamedTuple):
    """One robot's read-out for :func:`measure_kinematics` (trusted: the loop's own sensors)."""

    estimator: RobotEstimator
    joint_pos: np.ndarray  # (nq − 7,) encoders [rad]
    joint_vel: np.ndarray  # (nv − 6,) [rad/s]
    imu_quat: np.ndarray  # (4,) w-x-y-z, the root body's orientation in {W}
    imu_gyro: np.ndarray  # (3,) the root body's angular velocity, its own axes [rad/s]


class AnchoredHands(NamedTuple):
    """The grasp frames of a :func:`measure_kinematics` batch anchored on the support of each
    robot's last estimate (:func:`hand_poses`), and the anchors used (rows of the batch)."""

    positions: np.ndarray  # (R, 2, 3) in {W} [m]
    rotations: np.ndarray  # (R, 2, 3, 3)
    alpha: list  # each robot's anchor_alpha object at the pass
    feet: list  # each robot's anchor_feet object at the pass
    # with every robot's grasp_in_fk set, the grasp frames calibrated (:func:`grasp_poses`):
    grasp_positions: np.ndarray | None  # (R·2, 3)
    grasp_rotations: np.ndarray | None  # (R·2, 3, 3)


class KinematicsAnswer(NamedTuple):
    """What :func:`measure_kinematics` answers one robot: its row of the batch."""

    batch: MeasuredKinematics
    index: int
    seconds: float  # this robot's share of the pass's wall time [s]
    hands: AnchoredHands | None = None  # the batch's anchored grasp frames

    def row(self) -> MeasuredKinematics:
        """The robot's row (views into the batch)."""
        return MeasuredKinematics(*(field[self.index] for field in self.batch))


def measure_kinematics(requests: list[KinematicsRequest]) -> list[KinematicsAnswer]:
    """Phase 1 (module docstring) of R robots: their kinematics at the measured configuration
    into (R, …) arrays. The configurations and the sole velocities' products are array
    operations; Pinocchio's kinematics, frame placements and CoM run per robot, and their
    fields are gathered through each estimator's views (:meth:`RobotEstimator.views`); the
    soles' Jacobians are computed from the joint Jacobians for all robots.
    Each robot's estimator keeps its answer (its row, its share of the wall time) and its
    Pinocchio data; returns the answers in order."""
    t0 = time.perf_counter()
    count = len(requests)
    if not count:
        return []
    nq, nv = requests[0].estimator.model.nq, requests[0].estimator.model.nv
    for r, request in enumerate(requests):
        model = request.estimator.model
        if (model.nq, model.nv) != (nq, nv) or len(request.estimator.frames) != 6:
            raise ValueError(
                f"measure_kinematics stacks robots of one size: request {r} has (nq, nv) "
                f"({model.nq}, {model.nv}), the first ({nq}, {nv})"
            )
    quat = np.array([r.imu_quat for r in requests])
    q = np.empty((count, nq))
    q[:, :3] = 0.0
    q[:, 3:6] = quat[:, 1:]
    q[:, 6] = quat[:, 0]
    orientation = q[:, 3:7]
    orientation /= np.sqrt(np.matmul(orientation[:, None, :], orientation[:, :, None]))[:, 0]
    q[:, 7:] = [r.joint_pos for r in requests]
    v = np.empty((count, nv))
    v[:, :3] = 0.0
    v[:, 3:6] = [r.imu_gyro for r in requests]  # the IMU frame is the root frame
    v[:, 6:] = [r.joint_vel for r in requests]
    placements = np.empty((count, 6, 4, 4))  # soles, ankle F/T, grasp frames; right, left
    root = np.empty((count, 4, 4))
    sole_jacobians = np.empty((count, 2, 3, nv - 3))  # linear rows, all but the base's
    rotations, translations, joint_jacobians, coms, com_velocities = [], [], [], [], []
    joint_jacobians_of, frame_placements, center_of_mass = (
        pin.computeJointJacobians,
        pin.updateFramePlacements,
        pin.centerOfMass,
    )
    for r, request in enumerate(requests):
        est = request.estimator
        model, data = est.model, est.data
        q_r = q[r]
        joint_jacobians_of(model, data, q_r)
        frame_placements(model, data)
        center_of_mass(model, data, q_r, v[r], False)
        views = est.views()
        rotations += views[0]
        translations += views[1]
        joint_jacobians.append(views[2])
        coms.append(views[3])
        com_velocities.append(views[4])
    rotations = np.array(rotations).reshape(count, 7, 3, 3)  # the frames', then the root's
    translations = np.array(translations).reshape(count, 7, 3)
    placements[:, :, :3, :3] = rotations[:, :6]
    placements[:, :, :3, 3] = translations[:, :6]
    root[:, :3, :3] = rotations[:, 6]
    root[:, :3, 3] = translations[:, 6]
    com = np.empty((count, 2, 3))  # the CoM, its velocity
    com[:, 0] = coms
    com[:, 1] = com_velocities
    # the soles' pin.getFrameJacobian(…, LOCAL_WORLD_ALIGNED) for all robots: on the frame's
    # supporting columns of J, the linear rows J_v − p × J_ω (Pinocchio's
    # translateJointJacobian, the same products in the same order), zero elsewhere
    joint = np.array(joint_jacobians)[:, None]  # (R, 1, 6, nv)
    p = placements[:, 0:2, :3, 3, None]  # (R, 2, 3, 1) sole origins
    w = joint[:, :, 3:]
    linear = np.empty((count, 2, 3, nv))
    linear[:, :, 0] = joint[:, :, 0] - (p[:, :, 1] * w[:, :, 2] - p[:, :, 2] * w[:, :, 1])
    linear[:, :, 1] = joint[:, :, 1] - (p[:, :, 2] * w[:, :, 0] - p[:, :, 0] * w[:, :, 2])
    linear[:, :, 2] = joint[:, :, 2] - (p[:, :, 0] * w[:, :, 1] - p[:, :, 1] * w[:, :, 0])
    np.copyto(
        linear,
        0.0,
        where=np.array([r.estimator._sole_unsupported for r in requests])[:, :, None, :],
    )
    sole_jacobians[:] = linear[..., 3:]
    sole_velocity = np.matmul(sole_jacobians, v[:, None, 3:, None])[..., 0]
    batch = MeasuredKinematics(
        q,
        placements[:, 0:2, :3, 3],
        sole_velocity,
        root[:, :3, :3],
        root[:, :3, 3],
        com[:, 0],
        com[:, 1],
        placements[:, 2:4, :3, 3],
        placements[:, 2:4, :3, :3],
        placements[:, 4:6, :3, 3],
        placements[:, 4:6, :3, :3],
    )
    hands = _anchored_hands(batch, [r.estimator for r in requests])
    share = (time.perf_counter() - t0) / count
    answers = [KinematicsAnswer(batch, r, share, hands) for r in range(count)]
    for request, answer in zip(requests, answers, strict=True):
        request.estimator.measured = answer
    return answers


def _anchored_hands(kin: MeasuredKinematics, estimators) -> AnchoredHands:
    """:func:`hand_poses` of a whole batch (and, where every robot has its ``grasp_in_fk``,
    :func:`grasp_poses`), each row's operations those of its robot alone."""
    alpha = [e.anchor_alpha for e in estimators]
    feet = [e.anchor_feet for e in estimators]
    shift = anchor(kin.soles, np.array(alpha), np.array(feet))
    positions = kin.grasp_positions + shift[:, None, :]
    rotations = kin.grasp_rotations
    grasp = [e.grasp_in_fk for e in estimators]
    if any(g is None for g in grasp):
        return AnchoredHands(positions, rotations, alpha, feet, None, None)
    offsets = np.concatenate([g[0] for g in grasp])
    turns = np.concatenate([g[1] for g in grasp])
    flat = rotations.reshape(-1, 3, 3)
    return AnchoredHands(
        positions,
        rotations,
        alpha,
        feet,
        positions.reshape(-1, 3) + np.einsum("pij,pj->pi", flat, offsets),
        flat @ turns,
    )


def _batch_rows(estimators):
    """``(hands, rows)``: the :class:`AnchoredHands` of the estimators' last
    :func:`measure_kinematics` and their rows in it (a slice where contiguous), when they all
    come from one batch and none has been anchored anew since; else None."""
    answers = [e.measured for e in estimators]
    if any(a is None for a in answers):
        return None
    hands = answers[0].hands
    if hands is None or any(a.hands is not hands for a in answers):
        return None
    rows = [a.index for a in answers]
    for e, r in zip(estimators, rows, strict=True):
        if e.anchor_alpha is not hands.alpha[r] or e.anchor_feet is not hands.feet[r]:
            return None
    first = rows[0]
    if rows == list(range(first, first + len(rows))):
        return hands, slice(first, first + len(rows))
    return hands, rows


def _stacked(estimators: list[RobotEstimator]) -> MeasuredKinematics:
    """The estimators' last kinematics as (R, …) arrays in their order: the batch itself when
    they are its rows in order, else the rows gathered."""
    answers = [e.measured for e in estimators]
    if any(a is None for a in answers):
        raise RuntimeError("measure_kinematics must run before the estimate of this period")
    batch = answers[0].batch
    if all(a.batch is batch for a in answers):
        first = answers[0].index
        rows = [a.index for a in answers]
        if rows == list(range(first, first + len(rows))):  # contiguous: views
            if first == 0 and len(rows) == len(batch.q):
                return batch
            return MeasuredKinematics(*(field[first : first + len(rows)] for field in batch))
        return MeasuredKinematics(*(field[rows] for field in batch))
    rows_of = zip(*(a.row() for a in answers), strict=True)
    return MeasuredKinematics(*(np.stack(fields) for fields in rows_of))


def anchor(soles, alpha, feet_plan) -> np.ndarray:
    """(R, 3) base translations in {W} that put the soles' FK origins (R, 2, 3) where they were
    planned (``feet_plan`` (R, 2, 3) planar ``[x, y, ψ]``), weighted by the load shares α
    (R, 2): ``Σ_k α_k (p_k^plan − p_k^FK)``."""
    target = np.zeros((len(feet_plan), 2, 3))
    target[:, :, :2] = feet_plan[:, :, :2]
    return np.matmul(alpha[:, None, :], target - soles)[:, 0]


def hand_poses(estimators: list[RobotEstimator]) -> tuple[np.ndarray, np.ndarray]:
    """The grasp frames' poses in {W} of R robots from their last :func:`measure_kinematics`,
    anchored on the support of each one's last estimate (its ``anchor_alpha`` and
    ``anchor_feet``): ``(positions (R, 2, 3) [m], rotations (R, 2, 3, 3))``, rows right,
    left. No simulator state: the pose the hybrid law (6.83) reads, "from the forward
    kinematics of the arms"."""
    found = _batch_rows(estimators)
    if found is not None:  # anchored in the pass already
        hands, rows = found
        return hands.positions[rows].copy(), hands.rotations[rows].copy()
    kin = _stacked(estimators)
    alpha = np.array([e.anchor_alpha for e in estimators])
    feet = np.array([e.anchor_feet for e in estimators])
    shift = anchor(kin.soles, alpha, feet)
    return kin.grasp_positions + shift[:, None, :], kin.grasp_rotations.copy()


def grasp_poses(estimators: list[RobotEstimator]) -> tuple[np.ndarray, np.ndarray] | None:
    """The calibrated grasp frames' poses of R robots, ``(positions (2R, 3), rotations
    (2R, 3, 3))`` in {W}, rows robot by robot, right then left: each robot's :func:`hand_poses`
    composed with its ``grasp_in_fk``, ``r + R o`` and ``R R_o``, as :func:`measure_kinematics`
    computed them for the whole batch; None where it could not (a robot without
    ``grasp_in_fk``, rows of different passes, an anchor changed since): the caller composes
    :func:`hand_poses` itself then (the same operations)."""
    found = _batch_rows(estimators)
    if found is None or found[0].grasp_positions is None:
        return None
    hands, rows = found
    if isinstance(rows, slice):
        rows = slice(2 * rows.start, 2 * rows.stop)
    else:
        rows = [2 * r + k for r in rows for k in range(2)]
    return hands.grasp_positions[rows].copy(), hands.grasp_rotations[rows].copy()


class Anchored(NamedTuple):
    """The kinematics anchored on a support (:func:`anchored`), R robots."""

    base_position: np.ndarray  # (R, 3) the root joint's origin in {W}
    com: np.ndarray  # (R, 3)
    com_velocity: np.ndarray  # (R, 3) unfiltered
    ft_positions: np.ndarray  # (R, 2, 3)


def anchored(kin: MeasuredKinematics, alpha, feet_plan) -> Anchored:
    """The base translation of :func:`anchor` applied to ``kin`` (R robots), and the base linear
    velocity (in {W}) that cancels the anchor's: ``v = −Σ_k α_k v_k`` over the loaded feet."""
    shift = anchor(kin.soles, alpha, feet_plan)
    anchor_velocity = np.zeros((len(alpha), 3))
    for k in range(2):
        loaded = alpha[:, k] > 0.0
        anchor_velocity[loaded] += alpha[loaded, k, None] * kin.sole_velocity[loaded, k]
    base_velocity = -anchor_velocity
    return Anchored(
        shift + kin.waist_position,
        kin.com + shift,
        kin.com_velocity + base_velocity,
        kin.ft_positions + shift[:, None, :],
    )


class EstimateRequest(NamedTuple):
    """One robot's period for :func:`estimate` (trusted: the controller's own plan and sensors)."""

    estimator: RobotEstimator
    zmp_planned: np.ndarray  # (2,) the pattern's ZMP reference [m]
    feet_plan: np.ndarray  # (2, 3) planned soles [x, y, ψ]
    stance: int  # 0 right, 1 left in single support; walking.balance.DOUBLE_SUPPORT
    ground_wrench: np.ndarray  # (2, 6) ground on foot at the ankle F/T frames [N, N·m]


class Estimate(NamedTuple):
    """One robot's state estimate (:func:`estimate`); rows right, left."""

    base_position: np.ndarray  # (3,) the root joint's origin in {W} [m]
    waist_rotation: np.ndarray  # (3, 3) its orientation (the IMU's)
    com: np.ndarray  # (3,) [m]
    com_velocity: np.ndarray  # (3,) filtered [m/s] (the estimator's state: a copy)
    ft_positions: np.ndarray  # (2, 3) ankle F/T frame origins [m]
    ft_rotations: np.ndarray  # (2, 3, 3)
    zmp: ZmpEstimate  # measured by the ankle F/T
    seconds: float  # this robot's share of the phase's wall time [s]


def estimate(requests: list[EstimateRequest]) -> list[Estimate]:
    """Phase 2 (module docstring) of R robots, one pass over (R, …) arrays on the kinematics of
    this period's :func:`measure_kinematics`. Updates each estimator's CoM velocity filter and
    its anchor (for the next :func:`hand_poses`)."""
    t0 = time.perf_counter()
    estimators = [r.estimator for r in requests]
    kin = _stacked(estimators)
    feet = np.array([r.feet_plan for r in requests])
    alpha, _ = load_shares(
        np.array([r.zmp_planned for r in requests]),
        feet[:, :, :2],
        np.array([r.stance for r in requests]),
    )
    at = anchored(kin, alpha, feet)
    filtered = np.array([e.com_velocity for e in estimators])
    blend = np.array([e.blend for e in estimators])
    filtered += blend[:, None] * (at.com_velocity - filtered)
    wrench = np.array([r.ground_wrench for r in requests])
    heights = np.array([e.ft_height for e in estimators])
    forces = {e.min_normal_force for e in estimators}
    if len(forces) == 1:
        zmp = zmp_from_ankle_ft(wrench, at.ft_positions, kin.ft_rotations, heights, forces.pop())
        rows = [ZmpEstimate(*(field[r] for field in zmp)) for r in range(len(requests))]
    else:  # robots of different weights: one call per robot
        rows = [
            zmp_from_ankle_ft(wrench[r], at.ft_positions[r], kin.ft_rotations[r], heights[r], f)
            for r, f in enumerate(e.min_normal_force for e in estimators)
        ]
    share = (time.perf_counter() - t0) / max(1, len(requests))
    out = []
    for r, (request, est) in enumerate(zip(requests, estimators, strict=True)):
        est.com_velocity = filtered[r]
        est.anchor_alpha = alpha[r]
        est.anchor_feet = request.feet_plan
        out.append(
            Estimate(
                at.base_position[r],
                kin.waist_rotation[r],
                at.com[r],
                filtered[r].copy(),
                at.ft_positions[r],
                kin.ft_rotations[r],
                rows[r],
                share,
            )
        )
    return out
