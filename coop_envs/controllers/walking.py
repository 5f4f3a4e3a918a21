"""Closed-loop walking controller of one humanoid, from its own sensors and model only.

Each control period :meth:`WalkingController.step` turns a :class:`SensorReading`-like read-out of
*this* robot (encoders, IMU orientation and gyro, ankle F/T) and a :class:`WalkingCommand` into
joint-servo commands (:class:`WalkingOutput`: q_des, q̇_des, τ_ff), in this order:

1. **State estimation** (no simulator state): the base orientation is the IMU's, the joints the
   encoders'; the base translation is fixed by the assumption that the support feet stand flat
   where they were planned to land. With ``α_k`` the planned load share of foot k (1 on the
   stance foot in single support, the ZMP split below in double support) the translation is
   ``Σ_k α_k (p_k^plan − p_k^FK)``; the base linear velocity is the one that makes
   ``Σ_k α_k v_k = 0``. The measured ZMP is the ankle-F/T CoP of each foot in contact,
   :func:`coop_envs.walking.zmp.zmp_from_ankle_ft` with the F/T poses of the robot's own FK,
   weighted by the normal forces.
2. **Footsteps**: with a base velocity command the steps follow the unicycle path of
   :func:`~coop_envs.walking.footsteps.footsteps_from_velocity` from the committed feet; with a
   reference pose the §6.4.1 planner (:class:`~coop_envs.walking.planner.FootstepPlanner`) decides
   at every touch-down (and each period while standing) whether and where to step.
3. **Pattern**: :class:`~coop_envs.walking.gait.WalkingPatternGenerator` (ZMP preview control →
   CoM, swing-foot trajectory, phase).
4. **Whole-body IK (6.89)** on an internal reference configuration ``q_ref`` whose stance foot is
   the planned one (stance frame alternating; the other foot always tracks its planned pose, so
   its error is zero in double support), two warm-started iterations per period. ``q_ref``
   starts from the estimated posture with both soles solved onto their planned footprints.
   ``q̇_des`` and the reference acceleration are its finite differences.
5. **Balance feedback** (Kajita et al. 2010, "Biped walking stabilization based on linear inverted
   pendulum tracking"): a DCM feedback moves the desired ZMP away from the planned one,
   ``p_d = p_ref + (1 + k_ξ/ω)(ξ − ξ_ref)``, ``ξ = c + ċ/ω``, ``ω = √(g/z_c)``, clipped into
   the planned support polygon shrunk by a margin; ``p_d`` is split between the feet; and a
   foot damping control moves each ankle's pitch/roll targets so that the ankle torque measured
   by its F/T sensor tracks the torque of its share of ``p_d``:
   ``Δθ̇ = (τ_meas − τ_des)/D − Δθ/T_d`` (ground torques on the foot at the F/T frame).
   **Swing levelling** (``swing_levelling``): the stance ankle's offset and the stance leg's
   compliance tilt the whole body, and the swing foot with it; the six swing-leg joint targets
   are corrected so that the sole reaches its planned height, roll and pitch in {W} from the
   measured waist (:func:`swing_levelling_correction`), and the foot lands flat and on time.
6. **Torque feed-forward**: ``τ_ff`` from inverse dynamics at ``(q_ref, v_ref, a_ref)`` with the
   ground wrench ``f = m (c̈_ref − g)`` (minus the hand wrenches, if given) split between the soles
   by ``p_d``, each foot's part acting at its CoP (docs/design.md, feasibility study, item 1).

Frames: {W} world, z up, ground plane z = 0; feet are planar poses ``[x, y, ψ]`` of the sole
centres, rows right, left (:class:`~coop_envs.walking.footsteps.Foot`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coop_envs._validation import as_finite_array, unchecked
from coop_envs.controllers.balance import (
    clip_into_polygons,
    dcm_desired_zmp,
    foot_damping,
    polygon_halfplanes,
    sole_wrenches,
    stack_halfplanes,
)
from coop_envs.controllers.estimation import (
    EstimateRequest,
    KinematicsRequest,
    MeasuredKinematics,
    RobotEstimator,
    anchored,
    estimate,
    measure_kinematics,
)
from coop_envs.robot import names as C
from coop_envs.robot.ik import (
    IKRequest,
    IKResult,
    IKTargets,
    IKWeights,
    Pose,
    WholeBodyIK,
    step_batch,
)
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import walking_parameters
from coop_envs.spatial import GRAVITY
from coop_envs.walking.balance import DOUBLE_SUPPORT, load_shares
from coop_envs.walking.footsteps import (
    Foot,
    StepLimits,
    SupportPhase,
    first_swing,
    footsteps_from_velocity,
    mean_heading,
)
from coop_envs.walking.gait import (
    GaitConfig,
    GaitSample,
    PatternRequest,
    WalkingPatternGenerator,
    step_patterns,
)
from coop_envs.walking.planner import FootstepPlanner, PlannerConfig
from coop_envs.walking.preview import PreviewConfig
from coop_envs.walking.step_adjustment import touchdown_dcm_error
from coop_envs.walking.support import SoleGeometry, support_polygon
from coop_envs.walking.swing import SwingConfig

__all__ = [
    "ControllerConfigError",
    "ControllerTimings",
    "IKAnswer",
    "PatternAnswer",
    "ServoAnswer",
    "ServoRequest",
    "WalkingCommand",
    "WalkingController",
    "WalkingControllerConfig",
    "WalkingDiagnostics",
    "WalkingOutput",
    "run_phases",
    "servo_commands",
    "solve_patterns",
    "solve_requests",
    "solve_walker_requests",
    "split_between_feet",
    "swing_levelling_correction",
]

_SOLES = tuple(C.SOLE_SITES[s] for s in C.SIDES)  # right, left
_ANKLE_FT = tuple(C.ANKLE_FT_SITES[s] for s in C.SIDES)
_NQ_ROOT, _NV_ROOT = 7, 6
_SATURATED_ZMP = 1e-4  # [m]: a desired ZMP moved this far by the clip is saturated
# components of a sole-frame twist [v; ω] the swing levelling corrects: height, roll, pitch
_LEVELLED_COMPONENTS = np.array([False, False, True, True, True, False])


class ControllerConfigError(ValueError):
    """A :class:`WalkingControllerConfig` or :class:`WalkingCommand` field is invalid."""


def _positive(owner: str, name: str, value, allow_zero: bool = False) -> float:
    value = float(value)
    ok = math.isfinite(value) and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        bound = "≥ 0" if allow_zero else "> 0"
        raise ControllerConfigError(f"{owner}.{name} must be finite and {bound}, got {value}")
    return value


@dataclass(frozen=True)
class WalkingControllerConfig:
    """Gains, thresholds and timings of :class:`WalkingController`.

    Attributes:
        period: control period T [s] (5 ms as HRP-2).
        single_support, double_support: step timing [s] (jrl-walkgen's HRP-2 values).
        swing_clearance: swing-foot apex height [m].
        preview_horizon: N of the preview controller, samples (320 × 5 ms = 1.6 s).
        start_delay: ZMP hold before the first step from standing [s] (see ``GaitConfig``).
        start_double_support: the first double support from standing [s].
        transfer: double-support ZMP blend, ``"linear"`` or ``"smooth"``.
        velocity_steps: footsteps kept planned ahead in the base-velocity mode (beyond the
            committed ones: enough to fill the preview window).
        ik_iterations: warm-started IK updates per period.
        ik_damping: λ of the damped least squares.
        posture_weight: null-space pull toward the nominal posture.
        posture: the nominal posture of that pull: ``"half_sitting"`` (the model's), or
            ``"initial"``, the posture measured by the encoders at the first period (for a
            robot that starts in a task posture, e.g. holding an object: pulling its arms
            toward half-sitting leaks through the damped null space into its hands).
        dcm_gain: k_ξ of the DCM feedback [1/s]; 0 with ``dcm_feedback`` False uses the planned
            ZMP as the desired one.
        dcm_feedback: whether the desired ZMP follows the measured DCM.
        zmp_margin: the desired ZMP is kept this far inside the planned support polygon [m].
        ankle_damping: D of the foot damping control [N·m·s/rad]; ``foot_damping`` False
            disables it. With kp = 10⁴ N·m/rad ankle servos a torque error is corrected with the
            time constant D/kp = 40 ms. (1500, i.e. 0.15 s, gave the same mean ZMP margin over
            seeds 0–9 and a few mm less in the worst seed.)
        ankle_time_constant: T_d, return of the ankle offsets to zero [s].
        max_ankle_offset: bound of each ankle offset [rad].
        foot_damping: whether the foot damping control runs.
        velocity_filter: time constant of the first-order filter on the estimated CoM velocity
            and on the reference acceleration [s].
        contact_fraction: a foot whose vertical F/T force is below this fraction of the robot's
            weight is in the air (for the measured ZMP and the foot damping).
        swing_levelling: whether the swing leg's joint targets are corrected so that the swing
            sole reaches its planned height, roll and pitch in {W} although the real waist is
            off the reference configuration's waist (the body tilted by the stance ankle's foot
            damping offset and the stance leg's compliance; the waist measured from the IMU
            and the encoders, anchored on the planned stance sole). Without it the swing foot
            inherits that tilt and lands toe or heel first (docs/design.md, "Four humanoids:
            landing flat"). The correction is the sole-frame twist [v_z, ω_x, ω_y] from the
            reference leg's sole to the planned sole seen from the measured waist, mapped to the
            six leg joints by the leg's Jacobian; x, y and yaw are left as planned. Measured
            (docs/design.md): four humanoids, seeds 0–4, the minimum ZMP margin from ≤ 0.1 mm
            to ≥ 38.9 mm and the F^I peak from 55.5 to 29.9 N mean; two humanoids, seeds 0–2,
            from ≥ 14.0 to ≥ 46.6 mm and from 38.6 to 26.9 N. False is the controller before.
        swing_levelling_ramp: after lift-off the correction blends in over this time (smooth
            step) [s], so that a foot that is still unloading is not pushed into the ground.
        swing_levelling_release: after touch-down the correction reached at the last swing
            sample is held and returns to zero with this time constant [s], while the foot
            takes the load.
        step_adjustment: whether the swing foot's landing moves in the air when the DCM
            feedback's desired ZMP is clipped at the support polygon's edge and the DCM is
            beyond it (:mod:`coop_envs.walking.step_adjustment`): each such period the landing
            moves by ``step_adjustment_gain`` times the DCM error predicted at the touch-down,
            within the step limits. False (the default) keeps the planner's footsteps, as the
            chapter does.
        step_adjustment_gain: the fraction g of the predicted error added per period (an
            integral action whose time constant is period / g).
        step_adjustment_cutoff: no adjustment when less than this time is left in the swing
            [s]: the foot could not follow.
        step_adjustment_deadband: a predicted touch-down error below this is left to the
            ankle [m].
    """

    period: float = 0.005
    single_support: float = 0.7
    double_support: float = 0.1
    swing_clearance: float = 0.05
    preview_horizon: int = 320
    start_delay: float = 1.6
    start_double_support: float = 0.2
    transfer: str = "linear"
    velocity_steps: int = 4
    ik_iterations: int = 2
    ik_damping: float = 1e-2
    posture_weight: float = 0.1
    posture: str = "half_sitting"
    dcm_gain: float = 2.0
    dcm_feedback: bool = True
    zmp_margin: float = 0.02
    ankle_damping: float = 400.0
    ankle_time_constant: float = 0.2
    max_ankle_offset: float = 0.08
    foot_damping: bool = True
    velocity_filter: float = 0.01
    contact_fraction: float = 0.05
    swing_levelling: bool = True
    swing_levelling_ramp: float = 0.2
    swing_levelling_release: float = 0.2
    step_adjustment: bool = False
    step_adjustment_gain: float = 0.2
    step_adjustment_cutoff: float = 0.15
    step_adjustment_deadband: float = 0.005
    planner: PlannerConfig | None = field(default=None)

    @classmethod
    def for_robot(cls, robot: str, **overrides) -> WalkingControllerConfig:
        """The configuration for robot ``robot``: the defaults (HRP-2's), then what the robot's
        folder sets (:func:`coop_envs.robot.registry.walking_parameters`), then
        ``overrides``."""
        return cls(**{**walking_parameters(robot), **overrides})

    def __post_init__(self) -> None:
        owner = "WalkingControllerConfig"
        for name in (
            "period",
            "single_support",
            "double_support",
            "swing_clearance",
            "start_delay",
            "start_double_support",
            "ik_damping",
            "ankle_damping",
            "ankle_time_constant",
            "max_ankle_offset",
            "velocity_filter",
            "contact_fraction",
            "swing_levelling_ramp",
            "swing_levelling_release",
            "step_adjustment_cutoff",
        ):
            _positive(owner, name, getattr(self, name))
        for name in ("swing_levelling", "step_adjustment"):
            if not isinstance(getattr(self, name), bool):
                raise ControllerConfigError(
                    f"{owner}.{name} must be a bool, got {getattr(self, name)!r}"
                )
        if not 0.0 < self.step_adjustment_gain <= 1.0:
            raise ControllerConfigError(
                f"{owner}.step_adjustment_gain must be in (0, 1] (the fraction of the predicted "
                f"touch-down error added per period), got {self.step_adjustment_gain}"
            )
        if self.swing_levelling_ramp >= self.single_support:
            raise ControllerConfigError(
                f"{owner}.swing_levelling_ramp = {self.swing_levelling_ramp} s must be shorter "
                f"than the single support ({self.single_support} s): the correction must be "
                "complete before touch-down"
            )
        if self.posture not in ("half_sitting", "initial"):
            raise ControllerConfigError(
                f"{owner}.posture must be 'half_sitting' or 'initial', got {self.posture!r}"
            )
        for name in ("posture_weight", "dcm_gain", "zmp_margin", "step_adjustment_deadband"):
            _positive(owner, name, getattr(self, name), allow_zero=True)
        for name in ("preview_horizon", "ik_iterations", "velocity_steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or int(value) != value or value < 1:
                raise ControllerConfigError(f"{owner}.{name} must be an integer ≥ 1, got {value}")
        if self.transfer not in ("linear", "smooth"):
            raise ControllerConfigError(
                f"{owner}.transfer must be 'linear' or 'smooth', got {self.transfer!r}"
            )
        for name in ("single_support", "double_support", "start_delay", "start_double_support"):
            ratio = getattr(self, name) / self.period
            if abs(ratio - round(ratio)) > 1e-6:
                raise ControllerConfigError(
                    f"{owner}.{name} = {getattr(self, name)} s must be a whole number of control "
                    f"periods ({self.period} s)"
                )
        if self.contact_fraction >= 0.5:
            raise ControllerConfigError(
                f"{owner}.contact_fraction must be < 0.5 of the weight, got {self.contact_fraction}"
            )
        if self.planner is not None and not isinstance(self.planner, PlannerConfig):
            raise ControllerConfigError(
                f"{owner}.planner must be a PlannerConfig or None, got "
                f"{type(self.planner).__name__}"
            )


@dataclass(frozen=True)
class WalkingCommand:
    """What the robot is asked to do this period: walk free or follow a reference pose.

    Exactly one of ``base_velocity`` and ``reference_pose`` is given.

    Attributes:
        base_velocity: ``(v, ω)``: forward speed [m/s] along the robot's heading and yaw rate
            [rad/s]; ``(0, 0)`` stands.
        reference_pose: ``[x, y, ψ]`` in {W} of the planner's reference frame (§6.4.1, e.g.
            :func:`~coop_envs.walking.planner.reference_pose_from_hands`), for which the feet keep
            their offsets recorded at the controller's start.
        reference_ahead: optional prediction of that reference frame (with ``reference_pose``
            only): a function of the time from now [s] returning its pose ``[x, y, ψ]`` in {W}
            then. The planner plans each footstep for the reference predicted at the end of its
            swing (:meth:`~coop_envs.walking.planner.FootstepPlanner.plan`).
        hand_targets: optional ``(right, left)`` grasp-frame targets in {W} (``Pose`` or None
            each); None holds a hand relative to the waist.
        hand_wrenches: optional (2, 6) wrenches ``[f; m]`` the environment exerts on the right and
            left hand at the grasp frames, {W} axes [N, N·m], for the torque feed-forward.
        first_stance_side: optional (2,) direction in the ground plane of {W}: when the robot
            starts to walk, its first stance foot is the one further along it, and the other
            foot swings first. A team gives every robot the same direction so that all of them
            shift their weight the same way at the same time (``CarryConfig.gait_phase``).
            None: the footstep planner's own choice (the foot whose first step leaves the
            smaller error) or, walking free, the unicycle's (the left foot for a left turn).
            Feet less than 1 cm apart along it leave the choice to the planner as well.
    """

    base_velocity: tuple[float, float] | None = (0.0, 0.0)
    reference_pose: np.ndarray | None = None
    reference_ahead: Callable[[float], np.ndarray] | None = None
    hand_targets: tuple[Pose | None, Pose | None] | None = None
    hand_wrenches: np.ndarray | None = None
    first_stance_side: np.ndarray | None = None

    def __post_init__(self) -> None:
        if (self.base_velocity is None) == (self.reference_pose is None):
            raise ControllerConfigError(
                "WalkingCommand needs exactly one of base_velocity (v [m/s], ω [rad/s]) and "
                "reference_pose ([x, y, ψ]); pass base_velocity=None with a reference_pose"
            )
        if self.base_velocity is not None:
            velocity = as_finite_array(self.base_velocity, (2,), "base_velocity")
            object.__setattr__(self, "base_velocity", (float(velocity[0]), float(velocity[1])))
        if self.reference_pose is not None:
            pose = as_finite_array(self.reference_pose, (3,), "reference_pose").copy()
            object.__setattr__(self, "reference_pose", pose)
        if self.reference_ahead is not None:
            if self.reference_pose is None:
                raise ControllerConfigError(
                    "WalkingCommand.reference_ahead needs a reference_pose (it predicts that "
                    "frame); with base_velocity leave it None"
                )
            if not callable(self.reference_ahead):
                raise ControllerConfigError(
                    "WalkingCommand.reference_ahead must be a function of the time ahead [s] "
                    f"returning [x, y, ψ], got {type(self.reference_ahead).__name__}"
                )
        if self.hand_targets is not None:
            targets = tuple(self.hand_targets)
            if len(targets) != 2 or any(t is not None and not isinstance(t, Pose) for t in targets):
                raise ControllerConfigError(
                    "WalkingCommand.hand_targets must be (right, left), each a Pose in {W} or None"
                )
            object.__setattr__(self, "hand_targets", targets)
        if self.hand_wrenches is not None:
            wrenches = as_finite_array(self.hand_wrenches, (2, 6), "hand_wrenches").copy()
            object.__setattr__(self, "hand_wrenches", wrenches)
        if self.first_stance_side is not None:
            side = as_finite_array(self.first_stance_side, (2,), "first_stance_side").copy()
            if not np.any(side):
                raise ControllerConfigError(
                    "WalkingCommand.first_stance_side must be a non-zero (2,) direction in the "
                    "ground plane, got [0, 0]"
                )
            object.__setattr__(self, "first_stance_side", side)


class ControllerTimings(NamedTuple):
    """Wall-clock cost of one :meth:`WalkingController.step`, per component [µs]."""

    estimation: float
    planner: float
    preview: float  # the pattern generator's step (ZMP preview control, feet)
    ik: float
    dynamics: float  # inverse-dynamics feed-forward
    feedback: float  # DCM feedback and foot damping
    total: float


class WalkingDiagnostics(NamedTuple):
    """What the controller planned, wanted and measured this period ({W}, [m])."""

    time: float  # [s] since the first step
    phase: SupportPhase
    stance_foot: Foot
    touchdown: bool
    footsteps_planned: bool  # footsteps were (re)planned at the start of this period
    zmp_planned: np.ndarray  # (2,) p_ref of the pattern
    zmp_desired: np.ndarray  # (2,) p_d after the DCM feedback
    zmp_measured: np.ndarray  # (2,) from the ankle F/T; NaN with no foot in contact
    feet_in_contact: np.ndarray  # (2,) bool, from the ankle F/T
    support_polygon: np.ndarray  # (m, 2) planned support polygon, counter-clockwise
    feet_planned: np.ndarray  # (2, 3) planned sole poses
    com_planned: np.ndarray  # (3,)
    com_estimated: np.ndarray  # (3,)
    com_velocity_estimated: np.ndarray  # (3,) [m/s]
    dcm_error: np.ndarray  # (2,) ξ − ξ_ref
    ankle_offsets: np.ndarray  # (2, 2) foot damping offsets [rad], rows right, left; pitch, roll
    ik_error: float  # max |δX| of the IK at the input of its last update [m or rad]
    timings: ControllerTimings


class WalkingOutput(NamedTuple):
    """Servo commands of one period, in the robot's joint order (``RobotSpec.actuated_joints``)."""

    q_des: np.ndarray  # (joints,) [rad]
    qdot_des: np.ndarray  # (joints,) [rad/s]
    tau_ff: np.ndarray  # (joints,) [N·m]
    diagnostics: WalkingDiagnostics


class IKAnswer(NamedTuple):
    """What a robot's :meth:`WalkingController.step_phases` is sent back for its IK request."""

    result: IKResult
    seconds: float  # this robot's share of the batched solve's wall time [s]


class PatternAnswer(NamedTuple):
    """What a robot's :meth:`WalkingController.step_phases` is sent back for its pattern
    request (:class:`~coop_envs.walking.gait.PatternRequest`)."""

    sample: GaitSample
    seconds: float  # this robot's share of the batched step's wall time [s]


def solve_patterns(requests: list[PatternRequest]) -> list[PatternAnswer]:
    """All the robots' pattern periods in one batch (:func:`~coop_envs.walking.gait.step_patterns`),
    each answer carrying an equal share of the solve's wall time."""
    return _with_shares(step_patterns, requests, PatternAnswer)


def solve_requests(requests: list[IKRequest]) -> list[IKAnswer]:
    """All the robots' IK requests solved in one batch (:func:`~coop_envs.robot.ik.step_batch`),
    each answer carrying an equal share of the solve's wall time."""
    return _with_shares(step_batch, requests, IKAnswer)


def _with_shares(solve, requests: list, answer) -> list:
    """``solve(requests)``'s results, each wrapped as ``answer(result, seconds)`` with an equal
    share of the solve's wall time [s]."""
    t0 = time.perf_counter()
    results = solve(requests)
    share = (time.perf_counter() - t0) / max(1, len(requests))
    return [answer(result, share) for result in results]


class ServoRequest(NamedTuple):
    """One robot's steps 4 (the IK's result) to 6 for :func:`servo_commands`: what its
    :meth:`WalkingController.step_phases` knows once the IK is solved (trusted)."""

    walker: WalkingController
    sample: GaitSample
    command: WalkingCommand
    q_previous: np.ndarray  # (nq,) q_ref of the last period
    result: IKResult  # this period's IK
    com: np.ndarray  # (3,) estimated [m]
    ft_positions: np.ndarray  # (2, 3) ankle F/T frames in {W} (estimated)
    ft_rotations: np.ndarray  # (2, 3, 3)
    in_contact: np.ndarray  # (2,) bool: measured by the ankle F/T
    contact_plan: np.ndarray  # (2,) bool: planned
    feet_plan: np.ndarray  # (2, 3) planned soles [x, y, ψ]
    stance: int  # 0 right, 1 left in single support; walking.balance.DOUBLE_SUPPORT
    ground_wrench: np.ndarray  # (2, 6) ground on foot at the ankle F/T frames


class ServoAnswer(NamedTuple):
    """What :func:`servo_commands` answers one robot: its servo commands and the values of the
    balance feedback its diagnostics report."""

    q_des: np.ndarray  # (joints,) [rad]
    qdot_des: np.ndarray  # (joints,) [rad/s]
    tau_ff: np.ndarray  # (joints,) [N·m]
    zmp_desired: np.ndarray  # (2,) p_d [m]
    dcm_error: np.ndarray  # (2,) ξ − ξ_ref [m]
    support_polygon: np.ndarray  # (m, 2) planned, counter-clockwise
    seconds: float  # this robot's share of the phase's wall time [s]
    dynamics_seconds: float  # of which the IK's result and the inverse dynamics
    feedback_seconds: float  # of which the balance feedback


def servo_commands(requests: list[ServoRequest]) -> list[ServoAnswer]:
    """Steps 4 (its result) to 6 of R robots (module docstring), each concern one pass over
    (R, …) arrays; Pinocchio (the configuration difference, the inverse dynamics, the swing
    levelling's kinematics) per robot, as compiled calls. Updates each walker's q_ref, v_ref,
    a_ref, ankle offsets and swing-levelling state; every robot's result is that of the
    per-robot loop bit for bit (the goldens of ``tests/test_golden.py`` hold it).

    * **4, the IK's result**: q_ref (its quaternion renormalised), ``v_ref`` its finite
      difference, ``a_ref`` that of v_ref, filtered.
    * **5, balance**: ``p_d`` from the DCM feedback, clipped into the planned support polygon
      shrunk by the margin, split between the feet
      (:func:`~coop_envs.walking.balance.load_shares`); the swing levelling; the foot damping.
    * **6, τ_ff**: inverse dynamics at ``(q_ref, v_ref, a_ref)`` with the ground wrench
      ``m (c̈_ref − g)`` (minus the hand wrenches, if given) split by ``p_d`` at the feet's CoPs.
    """
    t0 = time.perf_counter()
    count = len(requests)
    walkers = [r.walker for r in requests]
    configs = [w.config for w in walkers]
    samples = [r.sample for r in requests]
    period = np.array([c.period for c in configs])
    # 4: the IK's result
    q = np.array([r.result.q for r in requests])
    orientation = q[:, 3:7]  # integrate/SE3 round trips let its norm drift by ~1e-9 per call
    orientation /= np.sqrt(np.matmul(orientation[:, None, :], orientation[:, :, None]))[:, 0]
    v_ref = np.array(
        [
            pin.difference(w._pin_model, r.q_previous, q[i])
            for i, (w, r) in enumerate(zip(walkers, requests, strict=True))
        ]
    )
    v_ref /= period[:, None]
    v_last = np.array([w._v_ref for w in walkers])
    a_ref = np.array([w._a_ref for w in walkers])
    blend = np.array([w._blend for w in walkers])
    a_ref += blend[:, None] * ((v_ref - v_last) / period[:, None] - a_ref)
    t1 = time.perf_counter()
    # 5: the desired ZMP and its split
    omega = np.array([w.omega for w in walkers])
    com = np.array([r.com for r in requests])
    com_velocity = np.array([w.estimator.com_velocity for w in walkers])
    com_plan = np.array([s.com_position[:2] for s in samples])
    com_velocity_plan = np.array([s.com_velocity[:2] for s in samples])
    xi = com[:, :2] + com_velocity[:, :2] / omega[:, None]
    xi_ref = com_plan + com_velocity_plan / omega[:, None]
    dcm_error = xi - xi_ref
    zmp = dcm_desired_zmp(
        np.array([s.zmp_model for s in samples]),
        dcm_error,
        omega,
        np.array([c.dcm_gain for c in configs]),
        np.array([c.dcm_feedback for c in configs]),
    )
    polygons = [
        w._support_polygon(r.feet_plan, r.contact_plan)
        for w, r in zip(walkers, requests, strict=True)
    ]
    normals, supports = stack_halfplanes([w._halfplanes for w in walkers])
    zmp_free = zmp
    zmp = clip_into_polygons(zmp, normals, supports, np.array([c.zmp_margin for c in configs]))
    adjusting = [
        i for i in range(count) if configs[i].step_adjustment and samples[i].swing_foot is not None
    ]
    if adjusting:
        _adjust_landings(
            [walkers[i] for i in adjusting],
            [requests[i] for i in adjusting],
            dcm_error[adjusting],
            zmp_free[adjusting],
            zmp[adjusting],
            omega[adjusting],
        )
    feet = np.array([r.feet_plan for r in requests])
    stance = np.array([r.stance for r in requests])
    alpha, cop = load_shares(zmp, feet[:, :, :2], stance)
    t2 = time.perf_counter()
    # 6: the ground force and the sole wrenches, then the inverse dynamics per robot
    mass = np.array([w.mass for w in walkers])
    acceleration = np.empty((count, 3))
    acceleration[:, :2] = [s.com_acceleration[:2] for s in samples]
    acceleration[:, 2] = GRAVITY
    force = mass[:, None] * acceleration
    hands = [r.command.hand_wrenches for r in requests]
    held = np.array([h is not None for h in hands])
    if held.any():
        hand_wrenches = np.array([h for h in hands if h is not None])
        force[held] = force[held] - hand_wrenches[:, :, :3].sum(axis=1)
    sole_views = []  # the IK's sole frames, through its bound views
    for w in walkers:
        ik = w.ik
        if ik._views_of is not ik.data:  # given data of its own since
            ik._bind_views()
        frame_views = ik._frame_views
        sole_views += [frame_views[i][1] for i in w._ik_sole_ids]
    soles = np.array(sole_views).reshape(count, 2, 3)
    wrenches = sole_wrenches(force, alpha, cop, soles)
    tau_ff = np.empty((count, q.shape[1] - _NQ_ROOT))
    for i, (walker, hand) in enumerate(zip(walkers, hands, strict=True)):
        frames, applied = [], []
        if hand is not None:
            frames += walker._hand_frames
            applied += (hand[0], hand[1])
        for k in range(2):
            if alpha[i, k] > 0.0:
                frames.append(walker._sole_frames[k])
                applied.append(wrenches[i, k])
        tau = walker.model.inverse_dynamics_at(q[i], v_ref[i], a_ref[i], frames, applied)
        tau_ff[i] = tau[_NV_ROOT:]
    t3 = time.perf_counter()
    # 5: the swing levelling (Pinocchio, per robot) and the foot damping
    q_des = q[:, _NQ_ROOT:].copy()
    levelled = [i for i in range(count) if configs[i].swing_levelling]
    swinging = [i for i in levelled if samples[i].swing_foot is not None]
    jacobians = dict(zip(swinging, _swing_jacobians(walkers, samples, swinging), strict=True))
    for i in levelled:
        walker = walkers[i]
        q_des[i, walker._leg_joints] += walker._swing_levelling(samples[i], q[i], jacobians.get(i))
    damped = np.array([c.foot_damping for c in configs])
    if damped.any():
        rows = np.flatnonzero(damped)
        in_contact = np.array([r.in_contact for r in requests])
        contact_plan = np.array([r.contact_plan for r in requests])
        contact = in_contact & contact_plan & (alpha > 0.0)
        gains = np.array(
            [
                [c.period, c.ankle_damping, c.ankle_time_constant, c.max_ankle_offset]
                for c in configs
            ]
        )
        offsets = foot_damping(
            np.array([walkers[i]._ankle_offsets for i in rows]),
            contact[rows],
            alpha[rows],
            cop[rows],
            force[rows],
            np.array([requests[i].ft_positions for i in rows]),
            np.array([requests[i].ft_rotations for i in rows]),
            np.array([requests[i].ground_wrench for i in rows]),
            gains[rows],
        )
        for j, i in enumerate(rows):
            walkers[i]._ankle_offsets = offsets[j]
            q_des[i, walkers[i]._ankle_joints] += offsets[j]
    t4 = time.perf_counter()
    answers = []
    share, dynamics, feedback = (
        (t4 - t0) / count,
        (t1 - t0 + t3 - t2) / count,
        (t2 - t1 + t4 - t3) / count,
    )
    for i, walker in enumerate(walkers):
        walker._q_ref = q[i].copy()
        walker._v_ref = v_ref[i].copy()
        walker._a_ref = a_ref[i].copy()
        answers.append(
            ServoAnswer(
                q_des[i],
                v_ref[i, _NV_ROOT:].copy(),
                tau_ff[i],
                zmp[i],
                dcm_error[i],
                polygons[i],
                share,
                dynamics,
                feedback,
            )
        )
    return answers


def _adjust_landings(walkers, requests, dcm_error, zmp_free, zmp, omega) -> None:
    """The step adjustment of the swinging robots whose configuration enables it
    (:mod:`coop_envs.walking.step_adjustment`): where the DCM feedback's desired ZMP was
    clipped and the DCM error lies beyond it, the landing moves by the gain times the DCM error
    predicted at the touch-down, clipped to the step limits around the planned stance sole. It
    acts on the plan from the next period on."""
    swings = [w._gait.swing_in_progress() for w in walkers]
    time_left = np.array(  # 0 where no swing has samples left (skipped below)
        [0.0 if s is None else s[1] * w.config.period for w, s in zip(walkers, swings, strict=True)]
    )
    clipped = np.any(np.abs(zmp_free - zmp) > _SATURATED_ZMP, axis=1)
    model_zmp = np.array([r.sample.zmp_model for r in requests])
    needed = touchdown_dcm_error(dcm_error, zmp - model_zmp, omega, time_left)
    beyond = dcm_error - (zmp - model_zmp)  # the DCM error the saturated ZMP cannot take
    diverging = np.sum(beyond * dcm_error, axis=1) > 0.0
    for i, walker in enumerate(walkers):
        cfg = walker.config
        if swings[i] is None or not (clipped[i] and diverging[i]):
            continue
        if time_left[i] < cfg.step_adjustment_cutoff:
            continue
        if np.hypot(*needed[i]) < cfg.step_adjustment_deadband:
            continue
        step = swings[i][0]
        stance = requests[i].feet_plan[int(step.foot.other)]
        target = step.pose
        target[:2] += cfg.step_adjustment_gain * needed[i]
        limits = walker.limits
        landing = limits.to_world(stance, limits.clip(limits.to_stance(stance, target), step.foot))
        walker._gait.move_landing(landing[0], landing[1])


def _swing_jacobians(walkers, samples, rows) -> np.ndarray:
    """The swing soles' LOCAL Jacobians on their leg's six columns, (len(rows), 6, 6), of the
    robots ``rows`` at the measured posture (their estimators' data, step 1): for all of them
    at once, Pinocchio's ``getFrameJacobian(…, LOCAL)`` bit for bit: each column's
    ``oMf.actInv`` of the joint Jacobian ``J``, ``Rᵀ (J_v − p × J_ω)`` and ``Rᵀ J_ω``, in its
    order of operations (the transposed product summed left to right)."""
    if not rows:
        return np.empty((0, 6, 6))
    rotations, translations, columns = [], [], []
    for i in rows:
        walker = walkers[i]
        k = int(samples[i].swing_foot)
        views = walker.estimator.views()  # frames: the soles first, right, left
        rotations.append(views[0][k])
        translations.append(views[1][k])
        columns.append(views[2][:, walker._leg_columns[k]])
    rotation = np.array(rotations)  # (S, 3, 3)
    p = np.array(translations)[:, :, None]  # (S, 3, 1)
    joint = np.array(columns)  # (S, 6, 6)
    w = joint[:, 3:]
    linear = np.empty((len(rows), 3, 6))
    linear[:, 0] = joint[:, 0] - (p[:, 1] * w[:, 2] - p[:, 2] * w[:, 1])
    linear[:, 1] = joint[:, 1] - (p[:, 2] * w[:, 0] - p[:, 0] * w[:, 2])
    linear[:, 2] = joint[:, 2] - (p[:, 0] * w[:, 1] - p[:, 1] * w[:, 0])
    out = np.empty((len(rows), 6, 6))
    for rows_out, x in ((slice(0, 3), linear), (slice(3, 6), w)):
        r = rotation[:, :, :, None]  # r[:, j, i] multiplies x[:, j]
        out[:, rows_out] = (r[:, 0] * x[:, 0, None] + r[:, 1] * x[:, 1, None]) + r[:, 2] * x[
            :, 2, None
        ]
    return out


def solve_walker_requests(requests: list) -> list:
    """The answers to a list of the walking controllers' phase requests, in order, each kind
    solved in one batch: :class:`~coop_envs.controllers.estimation.KinematicsRequest` by
    :func:`~coop_envs.controllers.estimation.measure_kinematics`,
    :class:`~coop_envs.controllers.estimation.EstimateRequest` by
    :func:`~coop_envs.controllers.estimation.estimate`, :class:`IKRequest` by
    :func:`solve_requests`. Raises TypeError for a request of another kind."""
    if requests:  # the usual round: one kind (checked before the general gathering)
        kind = type(requests[0])
        solve = WALKER_SOLVERS.get(kind)
        if solve is not None and all(type(r) is kind for r in requests):
            return solve(requests)
    answers: list = [None] * len(requests)
    for kind, solve in WALKER_SOLVERS.items():
        where = [k for k, r in enumerate(requests) if type(r) is kind]
        if where:
            for k, answer in zip(where, solve([requests[k] for k in where]), strict=True):
                answers[k] = answer
    unknown = {type(r).__name__ for r, a in zip(requests, answers, strict=True) if a is None}
    if unknown:
        raise TypeError(f"no solver for the phase requests {sorted(unknown)}")
    return answers


WALKER_SOLVERS = {
    KinematicsRequest: measure_kinematics,
    PatternRequest: solve_patterns,
    EstimateRequest: estimate,
    IKRequest: solve_requests,
    ServoRequest: servo_commands,
}
"""Each kind of the walking controllers' phase requests and the function that solves a list of
them (:func:`solve_walker_requests`), in the order a mixed list is solved."""


def run_phases(phases):
    """Drive one :meth:`WalkingController.step_phases` generator (it yields one request per
    phase and returns its output) with each request solved by :func:`solve_walker_requests`;
    returns what it returns."""
    try:
        request = next(phases)
        while True:
            request = phases.send(solve_walker_requests([request])[0])
    except StopIteration as stop:
        return stop.value


def split_between_feet(zmp, feet_xy, single_support_foot: Foot | None):
    """Load shares α (2,) and per-foot CoPs (2, 2) that put the resultant at ``zmp`` [m]: one
    robot's :func:`~coop_envs.walking.balance.load_shares` (single support: the stance foot
    carries everything at ``zmp``; double support: the ZMP projected on the segment between
    the sole centres)."""
    stance = DOUBLE_SUPPORT if single_support_foot is None else int(single_support_foot)
    alpha, cop = load_shares(
        np.asarray(zmp, dtype=float)[None], np.asarray(feet_xy, dtype=float)[None], [stance]
    )
    return alpha[0], cop[0]


def swing_levelling_correction(
    leg_reference: pin.SE3, waist: pin.SE3, sole_planned: pin.SE3, leg_jacobian
) -> np.ndarray:
    """(6,) change of the six leg joints [rad] that moves the sole, hanging from the measured
    waist, to the planned height, roll and pitch in {W} (first order).

    Args:
        leg_reference: L_ref, the sole in the waist frame in the reference configuration.
        waist: W, the measured waist pose in {W}.
        sole_planned: P, the planned sole pose in {W}.
        leg_jacobian: (6, 6) the sole's LOCAL Jacobian ([v; ω] in the sole frame) in the six leg
            joints, in the order of RobotSpec.leg_joints.

    The sole-frame twist ξ = log(L_ref⁻¹ W⁻¹ P) takes the reference leg's sole to the one the
    measured waist needs; only its [v_z, ω_x, ω_y] part is kept (x, y and yaw stay as planned in
    the leg), and δq solves J δq = ξ.
    """
    twist = pin.log6(leg_reference.actInv(waist.actInv(sole_planned)))
    xi = np.concatenate([twist.linear, twist.angular]) * _LEVELLED_COMPONENTS
    return np.linalg.solve(leg_jacobian, xi)


def _yaw_rotation(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class WalkingController:
    """Closed-loop walking of one humanoid (module docstring for the loop).

    Args:
        model: the robot's Pinocchio model (:class:`~coop_envs.robot.model.HumanoidModel`).
        feet_poses: (2, 3) planar poses ``[x, y, ψ]`` of the right and left soles in {W} at the
            start (where the robot was placed: its initial localisation).
        config: gains and timings.

    The controller builds its pattern generator at the first :meth:`step`, from the CoM it
    estimates there.
    """

    def __init__(
        self,
        model: HumanoidModel,
        feet_poses,
        config: WalkingControllerConfig | None = None,
    ) -> None:
        if not isinstance(model, HumanoidModel):
            raise TypeError(f"model must be a HumanoidModel, got {type(model).__name__}")
        self.config = WalkingControllerConfig() if config is None else config
        if not isinstance(self.config, WalkingControllerConfig):
            raise TypeError(
                f"config must be a WalkingControllerConfig, got {type(self.config).__name__}"
            )
        cfg = self.config
        self.model = model
        self.initial_feet = as_finite_array(feet_poses, (2, 3), "feet_poses").copy()
        separation = float(np.linalg.norm(self.initial_feet[1, :2] - self.initial_feet[0, :2]))
        if not 0.05 < separation < 1.0:
            raise ControllerConfigError(
                f"feet_poses: the soles are {separation:.3f} m apart; expected the two feet side "
                "by side, 0.05–1 m apart (rows right, left)"
            )
        self.mass = model.mass
        self.weight = self.mass * GRAVITY
        mj = model.mj_model
        half = mj.geom(C.SOLE_GEOMS["right"]).size
        self.sole = SoleGeometry(length=2.0 * float(half[0]), width=2.0 * float(half[1]))
        self.limits = StepLimits(
            foot_separation=separation,
            min_separation=min(0.8 * separation, StepLimits().min_separation),
            max_separation=max(1.6 * separation, StepLimits().max_separation),
        )
        self.planner_config = (
            PlannerConfig(
                limits=self.limits,
                single_support=cfg.single_support,
                double_support=cfg.double_support,
                lookahead=4,
            )
            if cfg.planner is None
            else cfg.planner
        )
        self.ik = WholeBodyIK(
            model.model,
            left_sole=C.SOLE_SITES["left"],
            right_sole=C.SOLE_SITES["right"],
            left_hand=C.GRASP_SITES["left"],
            right_hand=C.GRASP_SITES["right"],
            waist=model.robot.root_body,
            weights=IKWeights(),
            damping=cfg.ik_damping,
            nominal_posture=model.q_half_sitting,
            posture_weight=cfg.posture_weight,
        )
        self._pin_model = model.model
        self._sole_ids = [model.frame_id(n) for n in _SOLES]
        # the inverse dynamics' contact frames, and the IK's sole frames (rows right, left)
        self._hand_frames = list(model.wrench_frames([C.GRASP_SITES[s] for s in C.SIDES]))
        self._sole_frames = model.wrench_frames(_SOLES)
        self._ik_sole_ids = [self.ik.frame_ids[f"{s}_sole"] for s in C.SIDES]
        # d: height of the ankle F/T frame above the sole (both on the foot body)
        model.forward(model.q_half_sitting)
        self.ft_height = np.array(
            [
                model.frame_pose(a)[0][2] - model.frame_pose(s)[0][2]
                for a, s in zip(_ANKLE_FT, _SOLES, strict=True)
            ]
        )  # (2,) [m]
        self.min_normal_force = cfg.contact_fraction * self.weight
        # first-order filter weight of the CoM velocity and the reference acceleration
        self._blend = cfg.period / (cfg.velocity_filter + cfg.period)
        # step 1: the state estimate's part of this robot (batched across robots)
        self.estimator = RobotEstimator(
            model.model,
            self._sole_ids,
            [model.frame_id(n) for n in _ANKLE_FT],
            [model.frame_id(C.GRASP_SITES[s]) for s in C.SIDES],
            self.ft_height,
            self.min_normal_force,
            self._blend,
            self.initial_feet,
        )
        self._gait: WalkingPatternGenerator | None = None
        self._planner: FootstepPlanner | None = None
        self._q_ref = np.zeros(model.nq)
        self._v_ref = np.zeros(model.nv)
        self._a_ref = np.zeros(model.nv)
        self._ankle_offsets = np.zeros((2, 2))  # rows right, left; pitch, roll [rad]
        # swing levelling: the leg-joint corrections (rows right, left; RobotSpec.leg_joints order)
        # [rad], the correction held since touch-down, the time since each foot's lift-off [s]
        self._ref_data = model.model.createData()  # FK of q_ref (swing levelling, the start)
        # the robot's joint roles: the six leg joints and the ankles' (pitch, roll), rows right,
        # left, as actuated indices
        self._leg_joints = model.robot.leg_joint_indices
        self._ankle_joints = model.robot.ankle_joint_indices
        self._leg_columns = _NV_ROOT + self._leg_joints  # (2, 6) columns in v
        self._leg_correction = np.zeros((2, 6))
        self._leg_held = np.zeros((2, 6))
        self._swing_elapsed = np.zeros(2)
        self._waist_estimate = (np.eye(3), np.zeros(3))  # the last estimate's root pose
        self._time = 0.0
        self._velocity_walking = False
        self._last_touchdown = False
        self._polygon_key: tuple[bytes, bytes] | None = None
        self._polygon = np.zeros((0, 2))
        self._halfplanes = (np.zeros((0, 2)), np.zeros(0))
        self.com_height = float("nan")
        self.omega = float("nan")

    @property
    def reference_configuration(self) -> np.ndarray:
        """The IK's reference configuration q_ref (nq,) (Pinocchio order, {W} = the plan's world),
        a copy; zeros before the first :meth:`step`."""
        return self._q_ref.copy()

    @property
    def leg_corrections(self) -> np.ndarray:
        """(2, 6) the swing levelling's leg-joint corrections of the last period [rad], rows
        right, left; columns hip yaw, roll, pitch, knee, ankle pitch, roll (a copy)."""
        return self._leg_correction.copy()

    @property
    def gait(self) -> WalkingPatternGenerator | None:
        """The pattern generator (None before the first :meth:`step`)."""
        return self._gait

    def _support_polygon(self, feet_plan: np.ndarray, contact_plan: np.ndarray) -> np.ndarray:
        """Planned support polygon and its half-planes
        (:func:`~coop_envs.controllers.balance.polygon_halfplanes`), recomputed only when the
        planned support changes."""
        key = (contact_plan.tobytes(), feet_plan[contact_plan].tobytes())
        if key != self._polygon_key:
            self._polygon_key = key
            self._polygon = support_polygon(feet_plan, contact_plan, self.sole)
            self._halfplanes = polygon_halfplanes(self._polygon)
        return self._polygon

    # ------------------------------------------------------------------ state estimation
    def kinematics_request(self, reading) -> KinematicsRequest:
        """This robot's phase 1 of the state estimate for ``reading`` (its ``joint_pos``,
        ``joint_vel``, ``imu_quat`` w-x-y-z and ``imu_gyro``):
        :func:`~coop_envs.controllers.estimation.measure_kinematics` of a batch of robots
        solves it. A team solves it for all its robots before the law (which reads the hands
        from it, :func:`~coop_envs.controllers.estimation.hand_poses`) and then runs
        :meth:`step_phases` with ``kinematics_measured=True``."""
        return KinematicsRequest(
            self.estimator, reading.joint_pos, reading.joint_vel, reading.imu_quat, reading.imu_gyro
        )

    # ------------------------------------------------------------------ setup
    def _start(self, kinematics: MeasuredKinematics, feet_plan) -> None:
        cfg = self.config
        at = anchored(
            MeasuredKinematics(*(field[None] for field in kinematics)),
            np.array([[0.5, 0.5]]),
            feet_plan[None],
        )
        q = kinematics.q.copy()
        q[:3] = at.base_position[0]
        com = at.com[0]
        self.com_height = float(com[2])
        self.omega = math.sqrt(GRAVITY / self.com_height)
        gait_config = GaitConfig(
            preview=PreviewConfig(
                com_height=self.com_height, period=cfg.period, horizon=int(cfg.preview_horizon)
            ),
            swing=SwingConfig(clearance=cfg.swing_clearance),
            start_delay=cfg.start_delay,
            start_double_support=cfg.start_double_support,
            transfer=cfg.transfer,
        )
        self._gait = WalkingPatternGenerator(feet_plan, gait_config, com_position=com[:2])
        middle = 0.5 * (feet_plan[0, :2] + feet_plan[1, :2])
        heading = mean_heading(feet_plan[:, 2])
        self._planner = FootstepPlanner.from_grasp(
            np.array([*middle, heading]), feet_plan, self.planner_config
        )
        self._q_ref = self._initial_reference(q, com, feet_plan, heading)
        if cfg.posture == "initial":
            self.ik.nominal_posture = self._q_ref.copy()

    def _initial_reference(self, q, com, feet_plan, heading) -> np.ndarray:
        """The reference configuration at the start: the estimated posture with both soles
        moved exactly onto their planned, flat footprints and the CoM kept where it is.

        The encoders at the start may show a posture whose soles are off their plan (the robot
        lands, or stands with an offset); holding that posture would keep the offset in the
        reference until the first step, where the foot that becomes the swing foot would jump
        to its planned pose in one period.
        """
        model, data = self._pin_model, self._ref_data
        pin.framesForwardKinematics(model, data, q)
        right = pin.SE3(_yaw_rotation(feet_plan[0, 2]), np.array([*feet_plan[0, :2], 0.0]))
        correction = right * data.oMf[self._sole_ids[0]].inverse()
        placement = model.jointPlacements[1]
        root = placement.inverse() * correction * placement * pin.XYZQUATToSE3(q[:_NQ_ROOT])
        q = q.copy()
        q[:_NQ_ROOT] = pin.SE3ToXYZQUAT(root)
        left = Pose(np.array([*feet_plan[1, :2], 0.0]), _yaw_rotation(feet_plan[1, 2]))
        targets = IKTargets(
            stance="right",
            com_position=com,
            waist_rotation=_yaw_rotation(heading),
            swing_foot=left,
            frame="world",
        )
        result = self.ik.solve(q, targets, max_iterations=50, tolerance=1e-9)
        q_ref = result.q
        q_ref[3:7] /= np.linalg.norm(q_ref[3:7])
        return q_ref

    # ------------------------------------------------------------------ footsteps
    def _plan(self, command: WalkingCommand, touchdown: bool) -> bool:
        """Footsteps for the period about to start; returns whether they were (re)planned."""
        gait = self._gait
        cfg = self.config
        if command.reference_pose is not None:
            if touchdown or not gait.walking:
                ahead = command.reference_ahead
                feet = gait.committed_feet_poses()
                last = gait.committed_last_swing
                steps = self._planner.plan(
                    feet,
                    command.reference_pose,
                    gait.walking,
                    last,
                    reference_ahead=ahead,
                    lead_time=(
                        0.0
                        if ahead is None
                        else gait.time_to_new_swing(self.planner_config.double_support)
                    ),
                    first_swing=(
                        None if last is not None else first_swing(feet, command.first_stance_side)
                    ),
                )
                if steps or gait.walking:
                    gait.set_footsteps(steps)
                return True
            return False
        v, w = command.base_velocity
        moving = abs(v) > 1e-6 or abs(w) > 1e-6
        if moving and (touchdown or not gait.walking or not self._velocity_walking):
            last = gait.committed_last_swing
            feet = gait.committed_feet_poses()
            if last is None:
                first = first_swing(feet, command.first_stance_side)
            else:
                # the walking frame sits beside the last footprint (not at the mid-point of the
                # staggered feet, which lags half a step): restart the unicycle from there
                first = Foot(last).other
                landed = feet[last]
                lateral = np.array([-math.sin(landed[2]), math.cos(landed[2])])
                half = 0.5 * self.limits.foot_separation
                feet = np.empty((2, 3))
                feet[:, 2] = landed[2]
                feet[Foot.RIGHT, :2] = landed[:2] - (Foot(last).side + 1.0) * half * lateral
                feet[Foot.LEFT, :2] = landed[:2] - (Foot(last).side - 1.0) * half * lateral
            steps = footsteps_from_velocity(
                feet,
                v,
                w,
                int(cfg.velocity_steps),
                self.limits,
                cfg.single_support,
                cfg.double_support,
                first_foot=first,
                close=True,
            )
            gait.set_footsteps(steps)
            self._velocity_walking = True
            return True
        if not moving and self._velocity_walking:
            gait.set_footsteps([])
            self._velocity_walking = False
            return True
        return False

    # ------------------------------------------------------------------ the control period
    def step(self, reading, command: WalkingCommand | None = None) -> WalkingOutput:
        """One control period from this robot's sensor reading (the loop of the module
        docstring, one method per concern): :meth:`step_phases` with this robot's IK solved
        alone (a batch of one, :func:`~coop_envs.robot.ik.step_batch`).

        Args:
            reading: this robot's read-out, with fields ``joint_pos`` (joints,), ``joint_vel``
                (joints,), ``imu_quat`` (4,) w-x-y-z, ``imu_gyro`` (3,) and ``ground_wrench`` (2, 6)
                (e.g. one robot's slice of :class:`~coop_envs.sim.sensors.SensorReading`,
                averaged over the physics substeps of the period). Trusted: the read-out of the
                loop's own sensors, which checks the simulation for instability.
            command: what to do; default stand still.
        """
        return run_phases(self.step_phases(reading, command))

    def step_phases(
        self, reading, command: WalkingCommand | None = None, kinematics_measured: bool = False
    ):
        """:meth:`step` as a generator that stops at each batched phase: it yields this
        robot's request of the phase, takes the answer sent back (:func:`solve_walker_requests`
        solves a list of them) and returns the :class:`WalkingOutput` (``StopIteration.value``).
        The phases, in order: the kinematics of the state estimate
        (:class:`~coop_envs.controllers.estimation.KinematicsRequest`, skipped with
        ``kinematics_measured`` True: the caller solved :meth:`kinematics_request` of this
        ``reading`` this period), the pattern (:class:`~coop_envs.walking.gait.PatternRequest`,
        after the footsteps are planned), the estimate
        (:class:`~coop_envs.controllers.estimation.EstimateRequest`), the whole-body IK
        (:class:`~coop_envs.robot.ik.IKRequest`) and the servo commands
        (:class:`ServoRequest`). A team or a batch of teams runs every robot
        up to a phase, solves that phase of all robots at once (one array pass) and goes on
        (:func:`run_phases` does it for one)."""
        cfg = self.config
        t0 = time.perf_counter()
        command = WalkingCommand() if command is None else command
        kinematics_seconds = 0.0
        if not kinematics_measured:
            t_own = time.perf_counter()
            yield self.kinematics_request(reading)
            t0 -= time.perf_counter() - t_own  # the solve is counted by its share
        kinematics_seconds = self.estimator.measured.seconds
        if self._gait is None:
            self._start(self.estimator.kinematics, self.initial_feet)
        gait = self._gait

        # footsteps (planner) for the period about to start, then the pattern
        t1 = time.perf_counter()
        planned = self._plan(command, self._last_touchdown)
        t2 = time.perf_counter()
        pattern = yield PatternRequest(gait)
        t2_answer = time.perf_counter()
        sample = pattern.sample
        self._last_touchdown = sample.touchdown
        t3 = time.perf_counter()
        feet_plan = np.empty((2, 3))  # [x, y, ψ] per foot
        feet_plan[:, :2] = sample.feet_position[:, :2]
        feet_plan[:, 2] = sample.feet_yaw
        single = None if sample.swing_foot is None else sample.stance_foot
        contact_plan = np.ones(2, dtype=bool)
        if sample.swing_foot is not None:
            contact_plan[sample.swing_foot] = False
        t_request = time.perf_counter()
        est = yield EstimateRequest(
            self.estimator,
            sample.zmp_reference,
            feet_plan,
            DOUBLE_SUPPORT if single is None else int(single),
            reading.ground_wrench,
        )
        t_answer = time.perf_counter()
        com, ft_position, ft_rotation = est.com, est.ft_positions, est.ft_rotations
        measured = est.zmp
        self._waist_estimate = (est.waist_rotation, est.base_position)
        t4 = time.perf_counter()
        q_prev = self._q_ref
        request, com_target = self._ik_request(sample, command)
        t5 = time.perf_counter()
        answer = yield request
        t6 = time.perf_counter()
        servo_request = ServoRequest(
            self,
            sample,
            command,
            q_prev,
            answer.result,
            com,
            ft_position,
            ft_rotation,
            measured.in_contact,
            contact_plan,
            feet_plan,
            DOUBLE_SUPPORT if single is None else int(single),
            reading.ground_wrench,
        )
        t6_request = time.perf_counter()
        servo = yield servo_request
        t6_answer = time.perf_counter()
        self._time += cfg.period
        us = 1e6
        estimation_solves = kinematics_seconds + est.seconds
        t7 = time.perf_counter()
        own = t7 - t6_answer + t6_request - t6 + t4 - t_answer + t_request - t2_answer + t2 - t0
        timings = ControllerTimings(
            estimation=(t4 - t_answer + t_request - t3 + t1 - t0 + estimation_solves) * us,
            planner=(t2 - t1) * us,
            preview=(t3 - t2_answer + pattern.seconds) * us,
            ik=(t5 - t4 + answer.seconds) * us,
            dynamics=servo.dynamics_seconds * us,
            feedback=(t7 - t6_answer + t6_request - t6 + servo.feedback_seconds) * us,
            total=(own + estimation_solves + pattern.seconds + answer.seconds + servo.seconds) * us,
        )
        diagnostics = WalkingDiagnostics(
            time=self._time,
            phase=sample.phase,
            stance_foot=sample.stance_foot,
            touchdown=sample.touchdown,
            footsteps_planned=planned,
            zmp_planned=sample.zmp_reference.copy(),
            zmp_desired=servo.zmp_desired,
            zmp_measured=measured.zmp[:2] if measured.valid else np.full(2, np.nan),
            feet_in_contact=measured.in_contact,
            support_polygon=servo.support_polygon,
            feet_planned=feet_plan,
            com_planned=com_target,
            com_estimated=com,
            com_velocity_estimated=est.com_velocity,
            dcm_error=servo.dcm_error,
            ankle_offsets=self._ankle_offsets.copy(),
            ik_error=answer.result.max_error,
            timings=timings,
        )
        return WalkingOutput(servo.q_des, servo.qdot_des, servo.tau_ff, diagnostics)

    # ------------------------------------------------------------------ the period's concerns
    def _ik_request(self, sample, command: WalkingCommand) -> tuple[IKRequest, np.ndarray]:
        """Step 4, its problem: (6.89) on the reference configuration, stance foot as planned.
        Returns the request and the CoM target."""
        cfg = self.config
        stance = C.SIDES[sample.stance_foot]
        com_target = np.array([*sample.com_position[:2], self.com_height])
        heading = mean_heading(sample.feet_yaw)
        # the other foot always tracks its planned pose (zero error in double support), so that
        # no drift of a held foot is released as a jump at lift-off
        other = sample.stance_foot.other
        swing = unchecked(
            Pose, position=sample.feet_position[other], rotation=sample.feet_rotation[other]
        )
        right_hand = left_hand = None
        if command.hand_targets is not None:
            right_hand, left_hand = command.hand_targets
        targets = unchecked(
            IKTargets,
            stance=stance,
            com_position=com_target,
            waist_rotation=_yaw_rotation(heading),
            swing_foot=swing,
            left_hand=left_hand,
            right_hand=right_hand,
            frame="world",
        )
        return IKRequest(self.ik, self._q_ref, targets, int(cfg.ik_iterations)), com_target

    def _swing_levelling(self, sample, q_ref, jacobian=None) -> np.ndarray:
        """Leg-joint corrections (2, 6) [rad] that put the swing sole at its planned height, roll
        and pitch in {W} as seen from the measured waist (``swing_levelling``).

        The reference leg reaches the planned sole P from the reference waist W_ref:
        L_ref = W_ref⁻¹ S_ref. The real leg hangs from the measured waist W (IMU orientation,
        translation anchored on the planned stance sole, step 1), so it should reach
        L = W⁻¹ P instead. ξ = log(L_ref⁻¹ L) is the sole-frame twist between them; its
        [v_z, ω_x, ω_y] part is mapped to the six leg joints by the sole's LOCAL Jacobian at the
        measured posture (the leg joints move the sole relative to the waist). The leg's own
        tracking error does not enter, so no loop is closed around the swing foot's servos.
        The correction blends in after lift-off; after touch-down it is held and decays.
        ``jacobian``: that LOCAL Jacobian on the swing leg's columns (6, 6) when the caller has
        it (:func:`servo_commands`, for all robots at once), else Pinocchio's here.
        """
        cfg = self.config
        release = 1.0 - cfg.period / cfg.swing_levelling_release
        swing = sample.swing_foot
        for k in range(2):
            if swing is not None and k == swing:
                continue
            if self._swing_elapsed[k] > 0.0:  # touched down: hold the last swing correction
                self._leg_held[k] = self._leg_correction[k]
                self._swing_elapsed[k] = 0.0
            self._leg_held[k] *= release
            self._leg_correction[k] = self._leg_held[k]
        if swing is None:
            return self._leg_correction
        k = int(swing)
        self._swing_elapsed[k] += cfg.period
        self._leg_held[k] *= release
        model, data = self._pin_model, self._ref_data
        sole_id = self._sole_ids[k]
        pin.forwardKinematics(model, data, q_ref)
        sole_reference = pin.updateFramePlacement(model, data, sole_id)
        # the estimate's data holds the joint Jacobians at the measured posture (step 1)
        if jacobian is None:
            jacobian = pin.getFrameJacobian(model, self.estimator.data, sole_id, pin.LOCAL)
            jacobian = jacobian[:, self._leg_columns[k]]
        waist_rotation, waist_position = self._waist_estimate
        target = swing_levelling_correction(
            data.oMi[1].actInv(sole_reference),
            pin.SE3(waist_rotation, waist_position),
            pin.SE3(sample.feet_rotation[k], sample.feet_position[k]),
            jacobian,
        )
        u = min(1.0, self._swing_elapsed[k] / cfg.swing_levelling_ramp)
        w = u * u * (3.0 - 2.0 * u)
        self._leg_correction[k] = w * target + (1.0 - w) * self._leg_held[k]
        return self._leg_correction
