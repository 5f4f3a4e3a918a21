"""The on-line footstep planner of §6.4.1.

Each robot plans its own footsteps. After grasping, it records the offsets d_k of its feet
(k = right, left) in the frame of the ground projection of the mid-point between its hands (or,
for a robot walking free, of its commanded base pose). While the object moves, the desired foot
poses ``(d_k^des, ψ_k^des)`` are that frame's current pose composed with the recorded offsets, and
the errors of §6.4.1 are

    e_pk = ‖d_k^des − d_k‖,    e_Ak = |ψ_k^des − ψ_k|   (k = 1, 2).

Standing, the robot starts to step when some e_pk or e_Ak exceeds its start threshold; walking,
it keeps stepping until all of them are below the (smaller) stop thresholds — the hysteresis keeps
it from toggling. The decision is taken after every step, at touch-down (§6.4.1: "checked after
every step"). A step places the swing foot at its desired pose, clipped to the step limits in the
stance-foot frame, so a far target is reached in several steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.walking.footsteps import Foot, Footstep, StepLimits, planar_rotation, wrap_angle

__all__ = [
    "FootErrors",
    "FootstepPlanner",
    "PlannerConfig",
    "predict_planar_pose",
    "reference_pose_from_hands",
    "reference_poses_from_hands",
]


@dataclass(frozen=True)
class PlannerConfig:
    """Thresholds and limits of the footstep planner.

    Attributes:
        start_position: e_p above which a standing robot starts to walk [m].
        start_yaw: e_A above which a standing robot starts to walk [rad].
        stop_position: a walking robot stops when every e_pk is below this [m].
        stop_yaw: … and every e_Ak below this [rad].
        limits: per-step limits in the stance-foot frame.
        lookahead: how many footsteps :meth:`FootstepPlanner.plan` returns at most, each planned
            from the previous one as if it landed as planned (the preview controller needs the
            ZMP reference about one step ahead).
        single_support, double_support: timing of the planned steps [s].
    """

    start_position: float = 0.05
    start_yaw: float = 0.1
    stop_position: float = 0.02
    stop_yaw: float = 0.05
    limits: StepLimits = field(default_factory=StepLimits)
    lookahead: int = 2
    single_support: float = 0.7
    double_support: float = 0.1

    def __post_init__(self) -> None:
        for name in ("start_position", "start_yaw", "stop_position", "stop_yaw"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"PlannerConfig.{name} must be finite and > 0, got {value}")
        if self.stop_position > self.start_position or self.stop_yaw > self.start_yaw:
            raise ValueError(
                "PlannerConfig stop thresholds must not exceed the start thresholds (hysteresis), "
                f"got stop ({self.stop_position} m, {self.stop_yaw} rad) > start "
                f"({self.start_position} m, {self.start_yaw} rad)"
            )
        if int(self.lookahead) != self.lookahead or self.lookahead < 1:
            raise ValueError(
                f"PlannerConfig.lookahead must be an integer ≥ 1, got {self.lookahead}"
            )
        if not (self.single_support > 0.0 and self.double_support > 0.0):
            raise ValueError(
                f"PlannerConfig durations must be > 0 s, got single_support "
                f"{self.single_support}, double_support {self.double_support}"
            )


class FootErrors(NamedTuple):
    """The errors of §6.4.1 for both feet (rows right, left)."""

    position: np.ndarray  # (2,) e_pk [m]
    yaw: np.ndarray  # (2,) e_Ak [rad]


def reference_pose_from_hands(right_hand, left_hand) -> np.ndarray:
    """Ground projection of the mid-point between the hands, ``[x, y, ψ]`` in {W}.

    The heading ψ is perpendicular to the right-to-left hand vector, pointing forward (a left hand
    at +y of a robot facing +x gives ψ = 0).

    Args:
        right_hand, left_hand: (3,) hand positions in {W} [m].
    """
    right = as_finite_array(right_hand, (3,), "right_hand")
    left = as_finite_array(left_hand, (3,), "left_hand")
    if np.hypot(*(left[:2] - right[:2])) < 1e-9:
        raise ValueError("right_hand and left_hand coincide in the ground plane; no heading")
    return reference_poses_from_hands(right[None], left[None])[0]


def reference_poses_from_hands(right_hands, left_hands) -> np.ndarray:
    """:func:`reference_pose_from_hands` of n robots at once, unchecked (the control loop's own
    hand references): (n, 3) right and left hand positions → (n, 3) ``[x, y, ψ]``."""
    across = left_hands[:, :2] - right_hands[:, :2]
    poses = np.empty((len(across), 3))
    poses[:, :2] = 0.5 * (right_hands[:, :2] + left_hands[:, :2])
    poses[:, 2] = np.arctan2(-across[:, 0], across[:, 1])
    return poses


def predict_planar_pose(pose, twist, duration: float) -> np.ndarray:
    """The planar pose ``[x, y, ψ]`` reached after ``duration`` [s] under a constant twist.

    The twist ``[ẋ, ẏ, ψ̇]`` is the frame's velocity at ``pose``, in {W} ([m/s], [rad/s]);
    constant means constant in the moving frame (a straight line at ψ̇ = 0, else a circular
    arc), i.e. ``pose ∘ exp(duration · [u, ψ̇])`` with the body velocity ``u = R(ψ)ᵀ [ẋ, ẏ]``
    and the exponential of SE(2).
    """
    x, y, psi = pose
    vx, vy, rate = twist
    angle = rate * duration
    if abs(angle) < 1e-9:
        return np.array([x + vx * duration, y + vy * duration, psi + angle])
    # world-frame displacement: ∫ R(ψ̇ s) v ds over [0, duration]
    sin, one_minus_cos = np.sin(angle), 1.0 - np.cos(angle)
    dx = (sin * vx - one_minus_cos * vy) / rate
    dy = (one_minus_cos * vx + sin * vy) / rate
    return np.array([x + dx, y + dy, psi + angle])


class FootstepPlanner:
    """On-line footstep planner of §6.4.1 for one robot.

    Args:
        config: thresholds and limits.
        foot_offsets: (2, 3) offsets ``[x, y, ψ]`` of the right and left sole in the reference
            frame; default the feet side by side, ``±foot_separation/2`` apart.
    """

    def __init__(self, config: PlannerConfig | None = None, foot_offsets=None) -> None:
        self.config = PlannerConfig() if config is None else config
        if foot_offsets is None:
            half = 0.5 * self.config.limits.foot_separation
            foot_offsets = [[0.0, -half, 0.0], [0.0, half, 0.0]]
        self.foot_offsets = as_finite_array(foot_offsets, (2, 3), "foot_offsets").copy()

    @classmethod
    def from_grasp(
        cls, reference_pose, feet_poses, config: PlannerConfig | None = None
    ) -> FootstepPlanner:
        """Record the feet offsets d_k w.r.t. the reference frame at the moment of grasping.

        Args:
            reference_pose: (3,) e.g. :func:`reference_pose_from_hands` after the grasp.
            feet_poses: (2, 3) the current sole poses.
        """
        ref = as_finite_array(reference_pose, (3,), "reference_pose")
        feet = as_finite_array(feet_poses, (2, 3), "feet_poses")
        offsets = np.empty((2, 3))
        offsets[:, :2] = (feet[:, :2] - ref[:2]) @ planar_rotation(ref[2])  # Rᵀ (d − r)
        offsets[:, 2] = wrap_angle(feet[:, 2] - ref[2])
        return cls(config, offsets)

    def desired_feet(self, reference_pose) -> np.ndarray:
        """(2, 3) desired sole poses ``[d_k^des, ψ_k^des]`` for the reference frame's pose."""
        ref = as_finite_array(reference_pose, (3,), "reference_pose")
        desired = np.empty((2, 3))
        desired[:, :2] = ref[:2] + self.foot_offsets[:, :2] @ planar_rotation(ref[2]).T
        desired[:, 2] = wrap_angle(ref[2] + self.foot_offsets[:, 2])
        return desired

    def errors(self, feet_poses, reference_pose) -> FootErrors:
        """e_pk and e_Ak of §6.4.1 for both feet."""
        feet = as_finite_array(feet_poses, (2, 3), "feet_poses")
        desired = self.desired_feet(reference_pose)
        return FootErrors(
            np.linalg.norm(desired[:, :2] - feet[:, :2], axis=1),
            np.abs(wrap_angle(desired[:, 2] - feet[:, 2])),
        )

    def should_step(self, feet_poses, reference_pose, walking: bool) -> bool:
        """The start/stop decision with hysteresis: start thresholds when standing, stop ones
        when walking."""
        err = self.errors(feet_poses, reference_pose)
        cfg = self.config
        limit_p = cfg.stop_position if walking else cfg.start_position
        limit_a = cfg.stop_yaw if walking else cfg.start_yaw
        return bool(np.any(err.position > limit_p) or np.any(err.yaw > limit_a))

    def _step_to(self, feet: np.ndarray, foot: Foot, desired: np.ndarray) -> np.ndarray:
        """The swing foot's desired pose, clipped to the step limits w.r.t. the other foot."""
        limits = self.config.limits
        stance = feet[foot.other]
        return limits.to_world(stance, limits.clip(limits.to_stance(stance, desired[foot]), foot))

    def plan(
        self,
        feet_poses,
        reference_pose,
        walking: bool,
        last_swing: Foot | None = None,
        reference_ahead=None,
        lead_time: float = 0.0,
        first_swing: Foot | None = None,
    ) -> list[Footstep]:
        """The next footsteps to append to the gait; empty to stand (or stop).

        Call it while standing (each control period, or whenever the reference moves) and at
        every touch-down while walking.

        Args:
            feet_poses: (2, 3) current sole poses (right, left).
            reference_pose: (3,) the reference frame's current pose.
            walking: whether the robot is walking (selects the stop thresholds).
            last_swing: the foot that swung last; the next step swings the other one. ``None``
                (starting) swings the foot whose first step, after clipping, leaves the smaller
                error (errors scaled by the start thresholds): e.g. the left foot opens a step
                to the left.
            reference_ahead: optional prediction of the reference frame: a function of the
                time from now [s] that returns its (3,) pose then (e.g. a constant twist,
                :func:`predict_planar_pose`, or the reference generator's own preview). With
                it, each footstep is planned for the reference predicted at the end of its own
                swing, and the thresholds are checked against the reference predicted for the
                step after it; without it (§6.4.1 as printed), every step goes to the current
                reference.
            lead_time: time from now until the first footstep's swing begins [s] (e.g.
                :meth:`~coop_envs.walking.gait.WalkingPatternGenerator.time_to_new_swing`);
                used with ``reference_ahead`` only.
            first_swing: starting (``last_swing`` None), the foot to swing first instead of
                the one that leaves the smaller error (e.g. a team's gait phase,
                :func:`~coop_envs.walking.footsteps.first_swing`); ignored while walking.

        Returns:
            Up to ``lookahead`` footsteps, alternating feet, each within the step limits; the
            look-ahead stops early once the planned feet are within the stop thresholds.
        """
        feet = as_finite_array(feet_poses, (2, 3), "feet_poses").copy()
        cfg = self.config
        period = cfg.single_support + cfg.double_support
        if reference_ahead is None:
            references = [reference_pose] * (cfg.lookahead + 1)
        else:
            first = lead_time + cfg.single_support  # the first swing's end
            references = [reference_ahead(first + j * period) for j in range(cfg.lookahead + 1)]
        if not self.should_step(feet, references[0], walking):
            return []
        if last_swing is None and first_swing is not None:
            foot = Foot(first_swing)
        elif last_swing is None:
            desired = self.desired_feet(references[0])
            scores = []
            for candidate in Foot:
                trial = feet.copy()
                trial[candidate] = self._step_to(trial, candidate, desired)
                err = self.errors(trial, references[0])
                scores.append(np.sum(err.position / cfg.start_position + err.yaw / cfg.start_yaw))
            foot = Foot(int(np.argmin(scores)))
        else:
            foot = Foot(last_swing).other
        steps: list[Footstep] = []
        for j in range(cfg.lookahead):
            pose = self._step_to(feet, foot, self.desired_feet(references[j]))
            steps.append(Footstep(foot, *pose, cfg.single_support, cfg.double_support))
            feet[foot] = pose
            if not self.should_step(feet, references[j + 1], walking=True):
                break
            foot = foot.other
        return steps
