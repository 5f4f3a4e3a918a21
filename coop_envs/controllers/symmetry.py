"""The symmetry-type hybrid position/force law on the team's hand references (§6.3.6, §6.4.5).

One central law for the whole team (Fig. 6.16). Every control period:

1. the measured hand wrenches F_Hj (hand on object, in {H_j}; optionally low-passed,
   ``wrench_filter``) are mapped to the object's CoM O in {W} with the measured hand poses,
   (6.38), and split with the team's basis into the applied wrench F^A and the internal
   wrenches F^I, (6.65);
2. the position part (6.83)–(6.84): each virtual-stick tip of the *reference* hand poses is
   compared with the desired object pose; ``δX^AI_X = Uᵀ δX_O`` (6.82) gives the object
   displacement δX^A (the load-sharing-weighted mean of the tip errors) and the relative
   displacements δX^I of the tips, zero while the reference sticks agree. The object pose
   *measured* through the arms' forward kinematics enters as an integral: (6.83) on the measured
   stick tips, ``δX^A_meas = E^#ᵀ δX_O,meas``, accumulates into a correction ``c`` of the desired
   object pose, ``c ← c + k_O δX^A_meas`` per period (``object_feedback_gain`` k_O), so the
   object settles where it is wanted despite the servos' sag under the load. With
   ``stick_tips="measured"`` (6.83) compares the *measured* stick tips instead, as the chapter
   prints it, and the object rows integrate the measured error at ``position_gain`` per period
   (docs/experiments/stick_tips_6_83.md: both forms measured side by side);
3. the force part (6.85): ``δX^AI_F = K_F ((F^AI)^des − F^AI)``;
4. the hybrid law (6.86) with the selection S: by default the object's motion (the first six
   rows) under position control and every internal wrench under force control; ``S = 0`` is the
   position-only ablation of Fig. 6.25;
5. the virtual-stick references (6.87) ``δX_Oj^ref = (Uᵀ)^{-1} δX^AI_hybrid`` move the
   reference stick tips, and each reference hand pose follows its stick rigidly.

The hand references are the law's own state: they are integrated from one period to the next
rather than re-based on the measured hand poses each period, because under stiff joint-position
servos the servo error *is* the force; re-basing on the measured pose, as (6.88) literally reads
with q measured, would discard it every period. The force part therefore acts as an integral
force controller of gain K_F per control period: with a grasp stiffness k [N/m] it converges
when ``0 < k K_F < 2`` (well damped below 1). In the object rows, (6.88) re-based on the measured
q gives ``q^des = q + J⁺(r^des − r(q))``, whose forward kinematics is r^des to first order: the
same command as the integrated reference, which is why the measured pose adds information only
through the integral ``c`` (docs/design.md, "The object pose in the loop").

The law also returns the hand wrenches to feed forward, ``F_O^des = E^# F^A,des + V F^I,des``
with E^# the load-sharing inverse (6.48) and F^A,des the object's weight (plus M a_des when
given), each mapped back to its hand frame; the walking controllers use them in their inverse
dynamics.

Frames: all poses in {W}. Arms are ordered robot by robot, right then left (docs/design.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.cooperation import InternalWrenchBasis, load_sharing_inverse
from coop_envs.spatial import (
    GRAVITY,
    check_rotation,
    cross3,
    so3_exp_many,
    so3_log_many,
    wrenches_to_point,
)

__all__ = [
    "STICK_TIPS",
    "LawRequest",
    "SymmetryConfig",
    "SymmetryLaw",
    "SymmetryOutput",
    "grasp_sticks",
    "step_batch",
]

STICK_TIPS = ("reference", "measured")
"""The sources of the stick tips compared with the desired object pose in (6.83)."""


@dataclass(frozen=True)
class SymmetryConfig:
    """Gains, selection and setpoints of the symmetry-type law.

    Attributes:
        force_gain: K_F for the internal *force* rows of (6.85) [m/N per control period]. The
            integral law is stable while k K_F < 2 for the grasp stiffness k, which differs by
            axis: vertically, through the stiff arm servos and the welds, it is of the order of
            1e6 N/m (measured at a 5 ms period: two HRP-2-class robots oscillate at the Nyquist
            rate with 2e-6 m/N along z, four already with 4e-7 m/N), horizontally it is far
            lower (x and y stay stable up to 3e-6 m/N and oscillate at 1e-5 m/N with two
            robots). The default (3e-6, 3e-6, 1e-7) m/N is stable for both teams.
            One number, or three for the x, y, z rows in {W}.
        moment_gain: K_F for the internal *moment* rows [rad/(N·m) per control period]; one or
            three numbers.
        position_gain: the fraction of the object pose error of the stick tips corrected per
            control period, in (0, 1]; 1 is (6.83) as printed (dead-beat on the reference with
            ``stick_tips="reference"``).
        stick_tips: where the stick tips of (6.83) come from, one of :data:`STICK_TIPS`:
            ``"reference"`` (default): the law's own reference hand poses, so that (6.83)
            compares the reference object pose with the desired one and the measured pose
            enters only through ``object_feedback_gain``; ``"measured"``: the hand poses
            measured through the arms' forward kinematics, (6.83) with r_O, R_O measured as
            the chapter prints it. The displacement (6.87) still moves the reference sticks, so
            with ``"measured"`` the object rows integrate the measured error, ``position_gain``
            per period (docs/experiments/stick_tips_6_83.md measures both).
        object_feedback_gain: k_O, the fraction of the object pose error *measured* through
            the hands' forward kinematics ((6.83) on the measured stick tips) added per control
            period to the correction c of the desired object pose, in [0, 1); 0 leaves the
            measured pose out of the position loop.
        max_object_correction: bounds on |c| [m] and on its rotation [rad] (documented clip,
            an anti-windup: a grasp that slips or a fall must not wind c up without end).
        force_control: False selects S = 0 (position only, the ablation of Fig. 6.25).
        internal_setpoint: F^I,des per internal-wrench label, e.g. ``{"AB": (0, -20, 0, 0, 0, 0)}``
            [N, N·m] for a squeeze; labels not named are 0.
        load_sharing: λ_j of (6.48) per arm (≥ 0, summing to 1); None shares equally.
        max_step_translation: bound on each reference stick tip's translation per control
            period [m]; larger force-driven corrections are scaled down to it (documented clip,
            against a single bad F/T sample throwing the arms).
        max_step_rotation: the same for the rotation [rad].
        wrench_filter: time constant τ [s] of a first-order low-pass on the measured hand
            wrenches before (6.38), ``F̂ ← F̂ + (1 − e^{−T/τ}) (F − F̂)``; 0 filters nothing
            (the chapter reads the raw F/T). It damps the integral law's Nyquist-rate mode,
            which lets ``label_gain_scale`` raise gains that are unstable on the raw reading.
        label_gain_scale: per internal-wrench label, a factor on K_F of its rows: one number,
            or six (force x, y, z; moment x, y, z in {W}); labels not named keep 1. (6.85)
            asks for "a diagonal gain matrix" without a rule for its entries; each label's
            grasp stiffness differs (docs/design.md, "Four humanoids: the levers measured").
        period: the control period T [s] of the wrench filter; the team controller sets it to
            its own period.
    """

    force_gain: float | tuple[float, float, float] = (3e-6, 3e-6, 1e-7)
    moment_gain: float | tuple[float, float, float] = 2.5e-6
    position_gain: float = 1.0
    stick_tips: str = "reference"
    object_feedback_gain: float = 0.0
    max_object_correction: tuple[float, float] = (0.05, 0.1)
    force_control: bool = True
    internal_setpoint: Mapping[str, Sequence[float]] = field(default_factory=dict)
    load_sharing: Sequence[float] | None = None
    max_step_translation: float = 2e-3
    max_step_rotation: float = 1e-2
    wrench_filter: float = 0.0
    label_gain_scale: Mapping[str, float | Sequence[float]] = field(default_factory=dict)
    period: float = 0.005

    def __post_init__(self) -> None:
        for name in ("force_gain", "moment_gain"):
            value = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (3,))
            if not (np.all(np.isfinite(value)) and np.all(value >= 0.0)):
                raise ValueError(
                    f"SymmetryConfig.{name} must be one or three finite numbers ≥ 0 (x, y, z in "
                    f"{{W}}), got {getattr(self, name)}"
                )
        for name in ("max_step_translation", "max_step_rotation", "wrench_filter"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"SymmetryConfig.{name} must be finite and ≥ 0, got {value}")
        gain = self.object_feedback_gain
        if not (math.isfinite(gain) and 0.0 <= gain < 1.0):
            raise ValueError(
                "SymmetryConfig.object_feedback_gain must lie in [0, 1) (a fraction per control "
                f"period), got {self.object_feedback_gain}"
            )
        bounds = np.asarray(self.max_object_correction, dtype=float)
        if bounds.shape != (2,) or not (np.all(np.isfinite(bounds)) and np.all(bounds >= 0.0)):
            raise ValueError(
                "SymmetryConfig.max_object_correction must be two finite numbers ≥ 0 "
                f"([m], [rad]), got {self.max_object_correction!r}"
            )
        if not 0.0 < self.position_gain <= 1.0:
            raise ValueError(
                f"SymmetryConfig.position_gain must lie in (0, 1], got {self.position_gain}"
            )
        if self.stick_tips not in STICK_TIPS:
            raise ValueError(
                f"SymmetryConfig.stick_tips must be one of {list(STICK_TIPS)}, got "
                f"{self.stick_tips!r}"
            )
        if not (math.isfinite(self.period) and self.period > 0.0):
            raise ValueError(
                f"SymmetryConfig.period must be a positive time [s], got {self.period}"
            )
        for label, scale in self.label_gain_scale.items():
            value = np.asarray(scale, dtype=float)
            if value.shape not in ((), (6,)) or not (
                np.all(np.isfinite(value)) and np.all(value >= 0.0)
            ):
                raise ValueError(
                    f"SymmetryConfig.label_gain_scale[{label!r}] must be one or six finite "
                    f"numbers ≥ 0 (force x, y, z; moment x, y, z), got {scale!r}"
                )
        for label, wrench in self.internal_setpoint.items():
            if np.shape(wrench) != (6,) or not np.all(np.isfinite(wrench)):
                raise ValueError(
                    f"SymmetryConfig.internal_setpoint[{label!r}] must be 6 finite numbers "
                    f"[f; m], got {wrench!r}"
                )


class SymmetryOutput(NamedTuple):
    """One period of the law. Arrays are fresh (rows of one batch's arrays, never the law's
    state)."""

    hand_positions: np.ndarray  # (p, 3) reference grasp-frame positions in {W} [m]
    hand_rotations: np.ndarray  # (p, 3, 3) reference grasp-frame orientations in {W}
    wrench_applied: np.ndarray  # (6,) measured F^A at O in {W} [N, N·m]
    wrench_internal: np.ndarray  # (6(p−1),) measured F^I in the basis' label order
    internal_error: np.ndarray  # (6(p−1),) F^I − F^I,des
    hand_wrench_feedforward: np.ndarray  # (p, 6) desired hand-on-object wrench, in {H_j}
    object_correction: np.ndarray  # (6,) c added to the desired object pose [m, rad], {W}


def grasp_sticks(hand_positions, hand_rotations, object_position, object_rotation):
    """The virtual sticks of §6.3.2 at the moment of grasping, fixed in the hand frames.

    Returns:
        ``(stick_hand, rotation_hand_object)``: ``^{H_j}r`` from each grasp frame to O in
        {H_j} [m] (p, 3), and the object's orientation in each hand frame (p, 3, 3).
    """
    positions = as_finite_array(hand_positions, (None, 3), "hand_positions")
    p = positions.shape[0]
    rotations = as_finite_array(hand_rotations, (p, 3, 3), "hand_rotations")
    r_o = as_finite_array(object_position, (3,), "object_position")
    rot_o = check_rotation(object_rotation, "object_rotation")
    stick = np.einsum("pji,pj->pi", rotations, r_o - positions)
    return stick, np.einsum("pji,jk->pik", rotations, rot_o)


class SymmetryLaw:
    """The hybrid law (6.83)–(6.87) on the reference hand poses of a team.

    Args:
        basis: the team's internal-wrench basis (:func:`coop_envs.cooperation.team_basis`).
        stick_hand: ``^{H_j}r_{OH_j}`` (p, 3) from :func:`grasp_sticks`.
        rotation_hand_object: (p, 3, 3) from :func:`grasp_sticks`.
        object_mass: M_O [kg], for the weight feed-forward.
        config: gains and selection.
    """

    def __init__(
        self,
        basis: InternalWrenchBasis,
        stick_hand,
        rotation_hand_object,
        object_mass: float,
        config: SymmetryConfig | None = None,
    ) -> None:
        self.basis = basis
        self.config = SymmetryConfig() if config is None else config
        p = basis.p
        self.p = p
        self.stick_hand = as_finite_array(stick_hand, (p, 3), "stick_hand").copy()
        self.rotation_hand_object = as_finite_array(
            rotation_hand_object, (p, 3, 3), "rotation_hand_object"
        ).copy()
        if not (np.isfinite(object_mass) and object_mass > 0.0):
            raise ValueError(f"object_mass must be positive, got {object_mass}")
        self.object_mass = float(object_mass)
        cfg = self.config
        for name in ("internal_setpoint", "label_gain_scale"):
            unknown = sorted(set(getattr(cfg, name)) - set(basis.labels))
            if unknown:
                raise ValueError(
                    f"{name} names unknown internal wrenches {unknown}; "
                    f"this team has {list(basis.labels)}"
                )
        weights = np.full(p, 1.0 / p) if cfg.load_sharing is None else cfg.load_sharing
        self.load_sharing = load_sharing_inverse(weights)  # (6p, 6), validates the weights
        internal_des = np.zeros((p - 1, 6))
        for label, wrench in cfg.internal_setpoint.items():
            internal_des[basis.index(label)] = wrench
        self.internal_desired = internal_des.ravel()  # (6(p−1),)
        gains = np.tile(
            np.r_[
                np.broadcast_to(np.asarray(cfg.force_gain, dtype=float), (3,)),
                np.broadcast_to(np.asarray(cfg.moment_gain, dtype=float), (3,)),
            ],
            p - 1,
        )
        scale = np.ones((p - 1, 6))
        for label, value in cfg.label_gain_scale.items():
            scale[basis.index(label)] = np.broadcast_to(np.asarray(value, dtype=float), (6,))
        self._force_gains = gains * scale.ravel()  # (6(p−1),)
        self._filter_blend = (
            1.0 - math.exp(-cfg.period / cfg.wrench_filter) if cfg.wrench_filter > 0.0 else 1.0
        )
        self._filtered_wrenches: np.ndarray | None = None
        self._object_rows = np.ascontiguousarray(basis.sum_inverse)  # E^# of (6.82), (6p, 6)
        self._object_correction = np.zeros(6)
        self._desired_at_measurement = (np.zeros(3), np.eye(3))
        self._hand_positions = np.zeros((p, 3))
        self._hand_rotations = np.tile(np.eye(3), (p, 1, 1))
        self._ready = False

    def reset(self, hand_positions, hand_rotations) -> None:
        """Start the references at the given (e.g. measured) hand poses."""
        p = self.p
        self._hand_positions = as_finite_array(hand_positions, (p, 3), "hand_positions").copy()
        self._hand_rotations = as_finite_array(hand_rotations, (p, 3, 3), "hand_rotations").copy()
        tips, tip_rotations = self._tips(self._hand_positions, self._hand_rotations)
        # the object pose the next measurement is compared with: where the grasp holds it
        self._desired_at_measurement = (tips.mean(axis=0), tip_rotations[0].copy())
        self._object_correction = np.zeros(6)
        self._filtered_wrenches = None
        self._ready = True

    @property
    def hand_references(self) -> tuple[np.ndarray, np.ndarray]:
        """The current reference hand poses ((p, 3), (p, 3, 3)), copies."""
        return self._hand_positions.copy(), self._hand_rotations.copy()

    @property
    def object_correction(self) -> np.ndarray:
        """c, the bounded correction of the desired object pose (6,) [m, rad] in {W}, a copy
        (zeros without ``object_feedback_gain``)."""
        return self._object_correction.copy()

    @property
    def filtered_wrenches(self) -> np.ndarray | None:
        """The state of the ``wrench_filter`` low-pass, (p, 6) hand on object in {H_j}, a copy;
        None while the filter is off or has not started."""
        return None if self._filtered_wrenches is None else self._filtered_wrenches.copy()

    def filter_wrenches(self, hand_wrenches) -> np.ndarray:
        """The low-pass of ``wrench_filter`` on the hand wrenches (p, 6), advanced one period;
        the input itself when the filter is off. The first sample after :meth:`reset` starts
        the filter."""
        if self.config.wrench_filter <= 0.0:
            return hand_wrenches
        if self._filtered_wrenches is None:
            self._filtered_wrenches = np.array(hand_wrenches, dtype=float)
        else:
            self._filtered_wrenches += self._filter_blend * (
                hand_wrenches - self._filtered_wrenches
            )
        return self._filtered_wrenches.copy()

    def _tips(self, positions, rotations):
        """Virtual-stick tips r_Oj = r_Hj + R_Hj ^H r and their frames R_Oj (§6.3.2)."""
        tips = positions + np.einsum("pij,pj->pi", rotations, self.stick_hand)
        return tips, rotations @ self.rotation_hand_object

    def object_pose(self, hand_positions, hand_rotations) -> tuple[np.ndarray, np.ndarray]:
        """The object pose the hands see (§6.3.2: each virtual stick's tip is O): the mean of
        the stick tips (3,) and the rotation nearest, in the Frobenius norm, to the mean of the
        tips' frames (3, 3), from the grasp frames ``hand_positions`` (p, 3), ``hand_rotations``
        (p, 3, 3) in {W} (e.g. measured through forward kinematics)."""
        p = self.p
        positions = as_finite_array(hand_positions, (p, 3), "hand_positions")
        rotations = as_finite_array(hand_rotations, (p, 3, 3), "hand_rotations")
        tips, tip_rotations = self._tips(positions, rotations)
        u, _, vt = np.linalg.svd(tip_rotations.mean(axis=0))
        if np.linalg.det(u @ vt) < 0.0:
            u[:, -1] *= -1.0
        return tips.mean(axis=0), u @ vt

    def measure(self, hand_positions, hand_rotations, hand_wrenches):
        """(6.38), (6.65): ``(F^A, F^I)`` from the measured hand poses and wrenches.

        Args:
            hand_positions: (p, 3) measured grasp-frame positions in {W} [m].
            hand_rotations: (p, 3, 3).
            hand_wrenches: (p, 6) hand on object, in {H_j} [N, N·m].
        """
        p = self.p
        positions = as_finite_array(hand_positions, (p, 3), "hand_positions")
        rotations = as_finite_array(hand_rotations, (p, 3, 3), "hand_rotations")
        wrenches = as_finite_array(hand_wrenches, (p, 6), "hand_wrenches")
        return self._measure(positions, rotations, wrenches)

    def _measure(self, positions, rotations, wrenches):
        tips, _ = self._tips(positions, rotations)
        return self.basis.split(_wrenches_at_centres(positions, rotations, wrenches, tips, 1)[0])

    def _correct_object_pose(self, error) -> None:
        """The integral of (6.83) on the measured stick tips: c ← c + k_O E^#ᵀ δX_O,meas, with
        ``error`` (6p,) the tips' error against the desired pose of the instant the measurement
        was taken; |c| bounded."""
        cfg = self.config
        correction = self._object_correction
        correction += cfg.object_feedback_gain * (error @ self._object_rows)
        for rows, bound in zip((slice(0, 3), slice(3, 6)), cfg.max_object_correction, strict=True):
            norm = float(np.linalg.norm(correction[rows]))
            if norm > bound:
                correction[rows] *= bound / norm

    def step(
        self,
        object_position_desired,
        object_rotation_desired,
        hand_positions,
        hand_rotations,
        hand_wrenches,
        object_acceleration_desired=None,
        internal_setpoint_offset=None,
        force_gain_factors=None,
    ) -> SymmetryOutput:
        """Advance one control period (a batch of one of :func:`step_batch`). The arguments
        are trusted (the control loop's own arrays: shapes and finiteness are the caller's to
        keep); :meth:`measure` checks them.

        Args:
            object_position_desired: r_O^des at the *next* control instant [m] (3,); tracking
                the next instant makes the law feed the reference velocity forward.
            object_rotation_desired: R_O^des (3, 3).
            hand_positions, hand_rotations, hand_wrenches: the measurements of :meth:`measure`:
                the hand poses from the arms' forward kinematics at the instant of the wrenches,
                the instant the previous call's desired pose was for.
            object_acceleration_desired: optional (3,) for the M a_des feed-forward [m/s²].
            internal_setpoint_offset: optional (6(p−1),) added to F^I,des for this period only
                [N, N·m] (the learning agents' residual on the setpoint).
            force_gain_factors: optional (p − 1,) factors on each label's K_F for this period
                only (the learning agents' residual on the force law's gain).
        """
        (result,) = step_batch(
            [
                LawRequest(
                    self,
                    object_position_desired,
                    object_rotation_desired,
                    hand_positions,
                    hand_rotations,
                    hand_wrenches,
                    internal_setpoint_offset,
                    force_gain_factors,
                    object_acceleration_desired,
                )
            ]
        )
        return result

    def _limit(self, sticks: np.ndarray) -> None:
        """Scale each stick displacement down to the per-period bounds (in place)."""
        cfg = self.config
        for rows, bound in (
            (slice(0, 3), cfg.max_step_translation),
            (slice(3, 6), cfg.max_step_rotation),
        ):
            norms = np.linalg.norm(sticks[:, rows], axis=1)
            scale = np.minimum(1.0, bound / np.maximum(norms, 1e-300))
            sticks[:, rows] *= scale[:, None]

    def feedforward(self, object_acceleration_desired=None) -> np.ndarray:
        """(p, 6) hand-on-object wrenches in {H_j} realising F^A,des and F^I,des, (6.49)."""
        return _hand_feedforward(
            self._hand_positions,
            self._hand_rotations,
            self.stick_hand,
            self._object_feedforward(object_acceleration_desired),
        )

    def _object_feedforward(self, object_acceleration_desired=None) -> np.ndarray:
        """(p, 6) the wrenches at O in {W} the hands apply for F^A,des and F^I,des, (6.49)."""
        applied_des = np.zeros(6)
        applied_des[2] = self.object_mass * GRAVITY
        if object_acceleration_desired is not None:
            acc = as_finite_array(object_acceleration_desired, (3,), "object_acceleration_desired")
            applied_des[:3] += self.object_mass * acc
        return (self.load_sharing @ applied_des + self.basis.V @ self.internal_desired).reshape(
            self.p, 6
        )


def _hand_feedforward(positions, rotations, stick_hand, wrench_object) -> np.ndarray:
    """The wrenches at O ``wrench_object`` (rows, 6) mapped to the hand frames of the reference
    hand poses ``positions`` (rows, 3), ``rotations`` (rows, 3, 3) with their sticks
    ``stick_hand`` (rows, 3): (rows, 6) in {H_j}. Row by row, so any number of teams' hands at
    once (each row's products those of its team alone)."""
    rot_t = np.transpose(rotations, (0, 2, 1))
    tips = positions + np.einsum("pij,pj->pi", rotations, stick_hand)
    offsets = positions - tips  # from O to each hand
    force_hand = np.einsum("pij,pj->pi", rot_t, wrench_object[:, :3])
    moment_o = wrench_object[:, 3:] - cross3(offsets, wrench_object[:, :3])
    return np.concatenate([force_hand, np.einsum("pij,pj->pi", rot_t, moment_o)], axis=1)


class LawRequest(NamedTuple):
    """One team's period of the law for :func:`step_batch`: the arguments of
    :meth:`SymmetryLaw.step` (trusted, as there)."""

    law: SymmetryLaw
    object_position_desired: np.ndarray  # (3,)
    object_rotation_desired: np.ndarray  # (3, 3)
    hand_positions: np.ndarray  # (p, 3)
    hand_rotations: np.ndarray  # (p, 3, 3)
    hand_wrenches: np.ndarray  # (p, 6)
    internal_setpoint_offset: np.ndarray | None = None
    force_gain_factors: np.ndarray | None = None
    object_acceleration_desired: np.ndarray | None = None


def _stackable(requests) -> bool:
    """Whether the teams' laws share what :func:`step_batch` stacks: the configuration and the
    team size."""
    law0 = requests[0].law
    config, p = law0.config, law0.p
    return all(
        (r.law.config is config or r.law.config == config) and r.law.p == p for r in requests
    )


def _wrenches_at_centres(positions, rotations, wrenches, tips, teams: int) -> np.ndarray:
    """(6.38): the hand wrenches of ``teams`` teams (rows team by team, (B·p, …)) mapped to
    each team's object CoM as its hands see it (the mean of its stick tips), (B, 6p)."""
    centres = tips.reshape(teams, -1, 3).mean(axis=1)  # (B, 3)
    offsets = positions - np.repeat(centres, len(positions) // teams, axis=0)
    return wrenches_to_point(rotations, offsets, wrenches).reshape(teams, -1)


def step_batch(requests) -> list[SymmetryOutput]:
    """:meth:`SymmetryLaw.step` of B teams at once, each team's result bit for bit its own.

    The per-hand work of every team (the stick tips, (6.38) to O, the tip errors of (6.83),
    the SO(3) logarithms and exponentials, the step bounds, the new references) runs once on
    (B·p, …) rows; the basis maps (6.65), (6.82), (6.87) and the load-sharing feed-forward are
    one product per team (a matrix-vector product each). :meth:`SymmetryLaw.step` is a
    batch of one.
    Teams whose configuration or size differs are stepped in batches of one. The arguments are
    trusted, as :meth:`SymmetryLaw.step` says."""
    if not requests:
        return []
    if not _stackable(requests):
        return [step_batch([r])[0] for r in requests]
    if not all(r.law._ready for r in requests):
        raise RuntimeError("call SymmetryLaw.reset(hand_positions, hand_rotations) first")
    laws = [r.law for r in requests]
    law0 = laws[0]
    cfg, p, b = law0.config, law0.p, len(laws)
    stick_hand = np.concatenate([law.stick_hand for law in laws])  # (B·p, 3)
    hand_object = np.concatenate([law.rotation_hand_object for law in laws])  # (B·p, 3, 3)

    def tips_of(positions, rotations):
        return positions + np.einsum("pij,pj->pi", rotations, stick_hand), rotations @ hand_object

    positions = np.concatenate([r.hand_positions for r in requests])
    rotations = np.concatenate([r.hand_rotations for r in requests])
    wrenches = np.concatenate([r.law.filter_wrenches(r.hand_wrenches) for r in requests])
    measured_tips, measured_tip_rotations = tips_of(positions, rotations)
    wrench_object = _wrenches_at_centres(positions, rotations, wrenches, measured_tips, b)
    splits = [law.basis.split(wrench_object[k]) for k, law in enumerate(laws)]
    r_des = [r.object_position_desired for r in requests]
    rot_des = [r.object_rotation_desired for r in requests]
    if cfg.object_feedback_gain > 0.0:
        desired = [law._desired_at_measurement for law in laws]
        error = np.empty((b * p, 6))
        error[:, :3] = np.repeat(np.array([d[0] for d in desired]), p, axis=0) - measured_tips
        desired_rotations = np.repeat(np.array([d[1] for d in desired]), p, axis=0)
        error[:, 3:] = so3_log_many(
            desired_rotations @ np.transpose(measured_tip_rotations, (0, 2, 1))
        )
        error = error.reshape(b, 6 * p)
        for k, law in enumerate(laws):
            law._correct_object_pose(error[k])
            law._desired_at_measurement = (r_des[k], rot_des[k])
        corrections = np.array([law._object_correction for law in laws])  # (B, 6)
        turns = so3_exp_many(corrections[:, 3:])  # (B, 3, 3)
        r_des = [r_des[k] + corrections[k, :3] for k in range(b)]
        rot_des = [turns[k] @ rot_des[k] for k in range(b)]
    references = np.concatenate([law._hand_positions for law in laws])
    reference_rotations = np.concatenate([law._hand_rotations for law in laws])
    tips, tip_rotations = tips_of(references, reference_rotations)
    if cfg.stick_tips == "measured":
        error_tips, error_rotations = measured_tips, measured_tip_rotations
    else:
        error_tips, error_rotations = tips, tip_rotations
    tip_error = np.empty((b * p, 6))
    tip_error[:, :3] = np.repeat(np.array(r_des), p, axis=0) - error_tips
    tip_error[:, 3:] = so3_log_many(
        np.repeat(np.array(rot_des), p, axis=0) @ np.transpose(error_rotations, (0, 2, 1))
    )
    tip_error = tip_error.reshape(b, 6 * p)
    sticks = np.empty((b, 6 * p))
    internal_errors = []
    for k, (law, request) in enumerate(zip(laws, requests, strict=True)):
        displacement_ai = law.basis.displacement_ai(cfg.position_gain * tip_error[k])
        internal_desired = law.internal_desired
        if request.internal_setpoint_offset is not None:
            internal_desired = internal_desired + request.internal_setpoint_offset
        internal_error = splits[k][1] - internal_desired
        internal_errors.append(internal_error)
        if cfg.force_control:
            gains = law._force_gains
            if request.force_gain_factors is not None:
                gains = gains * np.repeat(request.force_gain_factors, 6)
            displacement_ai[6:] = -gains * internal_error
        sticks[k] = law.basis.stick_displacements(displacement_ai)
    sticks = sticks.reshape(b * p, 6)
    law0._limit(sticks)
    new_tips = tips + sticks[:, :3]
    new_tip_rotations = so3_exp_many(sticks[:, 3:]) @ tip_rotations
    hand_rotations = new_tip_rotations @ np.transpose(hand_object, (0, 2, 1))
    hand_positions = new_tips - np.einsum("pij,pj->pi", hand_rotations, stick_hand)
    feedforward = _hand_feedforward(
        hand_positions,
        hand_rotations,
        stick_hand,
        np.concatenate(
            [
                law._object_feedforward(request.object_acceleration_desired)
                for law, request in zip(laws, requests, strict=True)
            ]
        ),
    )
    positions_out, rotations_out = hand_positions.copy(), hand_rotations.copy()
    outputs = []
    for k, law in enumerate(laws):
        rows = slice(k * p, (k + 1) * p)
        law._hand_rotations = hand_rotations[rows]
        law._hand_positions = hand_positions[rows]
        outputs.append(
            SymmetryOutput(
                hand_positions=positions_out[rows],
                hand_rotations=rotations_out[rows],
                wrench_applied=splits[k][0],
                wrench_internal=splits[k][1],
                internal_error=internal_errors[k],
                hand_wrench_feedforward=feedforward[rows],
                object_correction=law._object_correction.copy(),
            )
        )
    return outputs
