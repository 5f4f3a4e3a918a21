"""Footsteps, step limits, the ZMP reference of a footstep sequence and a velocity-driven generator.

Planar conventions: a foot pose is ``[x, y, ψ]`` of the sole centre on flat ground (z = 0) in
{W} [m, m, rad]; arrays of both feet are ``(2, 3)`` with row ``Foot.RIGHT`` = 0 and row
``Foot.LEFT`` = 1 (the arm order of docs/design.md: right first).

A step is a double-support phase, in which the ZMP moves from where it was to the centre of the
stance sole, followed by a single-support phase, in which the ZMP stays at the stance sole centre
while the swing foot travels to the footstep (Kajita et al. 2003, §6.4.1 "the reference ZMP
trajectory is obtained by interpolating the discrete foot positions"). After the last step a final
double support brings the ZMP to the mid-point of the feet. Durations default to jrl-walkgen's
HRP-2 values: single support 0.7 s, double support 0.1 s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array

__all__ = [
    "Foot",
    "Footstep",
    "Segment",
    "StepLimits",
    "SupportPhase",
    "ZmpReference",
    "first_swing",
    "footsteps_from_velocity",
    "mean_heading",
    "plan_segments",
    "planar_rotation",
    "samples_in",
    "wrap_angle",
    "zmp_reference",
]


class Foot(IntEnum):
    """Which foot; the value is the row in ``(2, …)`` arrays of both feet."""

    RIGHT = 0
    LEFT = 1

    @property
    def other(self) -> Foot:
        return Foot(1 - self.value)

    @property
    def side(self) -> float:
        """+1 for the left foot (at +y of the body), −1 for the right foot."""
        return 1.0 if self is Foot.LEFT else -1.0


class SupportPhase(IntEnum):
    """Support phase; for single support the value equals the stance :class:`Foot`."""

    RIGHT = 0
    LEFT = 1
    DOUBLE = 2


def wrap_angle(angle):
    """Wrap an angle (or array of angles) [rad] to [−π, π)."""
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def mean_heading(yaw) -> float:
    """Mean of two headings [rad], through their wrapped difference (no jump at ±π)."""
    return float(wrap_angle(yaw[0] + 0.5 * wrap_angle(yaw[1] - yaw[0])))


def planar_rotation(yaw: float) -> np.ndarray:
    """The (2, 2) rotation of ``yaw`` [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


FIRST_STANCE_TIE = 0.01
"""[m] feet closer than this along a stance side direction leave the first swing to the
planner (:func:`first_swing`)."""


def first_swing(feet_poses, stance_side) -> Foot | None:
    """The foot that swings first so that the first stance foot is the one further along
    ``stance_side``: (2,) a direction in the ground plane of {W}, or None (returns None).

    Also None when the sole centres of ``feet_poses`` ((2, 3), right and left) lie within
    :data:`FIRST_STANCE_TIE` of each other along the direction, e.g. a robot facing along it:
    no foot is further that way, and the caller's own rule decides.

    A team that gives every robot the same direction makes them all shift their weight onto the
    same side of the ground at the same time, whatever their headings (docs/design.md, "The
    team's gait phase").
    """
    if stance_side is None:
        return None
    side = np.asarray(stance_side, dtype=float)
    along = feet_poses[:, :2] @ (side / np.hypot(side[0], side[1]))
    if abs(along[Foot.RIGHT] - along[Foot.LEFT]) < FIRST_STANCE_TIE:
        return None
    return Foot.RIGHT if along[Foot.RIGHT] < along[Foot.LEFT] else Foot.LEFT


def samples_in(duration: float, period: float, name: str) -> int:
    """Number of control periods in ``duration``; it must be a positive whole number of them.

    Raises:
        ValueError: ``"single_support 0.7013 s is not a whole number of control periods
            (0.005 s); …"``.
    """
    ratio = duration / period
    count = round(ratio)
    if count < 1 or abs(ratio - count) > 1e-6:
        raise ValueError(
            f"{name} {duration:g} s is not a whole number of control periods ({period:g} s); "
            f"use a positive multiple of the period"
        )
    return count


@dataclass(frozen=True)
class Footstep:
    """Where a swing foot lands, and the timing of its step.

    Attributes:
        foot: the swing foot.
        x, y: the sole centre of the footprint in {W} [m].
        yaw: the footprint's heading ψ [rad].
        single_support: duration of the swing (single support on the other foot) [s].
        double_support: duration of the double support before the swing, during which the ZMP
            moves to the stance foot [s].
    """

    foot: Foot
    x: float
    y: float
    yaw: float
    single_support: float = 0.7
    double_support: float = 0.1

    def __post_init__(self) -> None:
        if self.foot not in (0, 1):
            raise ValueError(f"foot must be Foot.RIGHT (0) or Foot.LEFT (1), got {self.foot!r}")
        object.__setattr__(self, "foot", Foot(int(self.foot)))
        for name in ("x", "y", "yaw", "single_support", "double_support"):
            value = float(getattr(self, name))
            if not np.isfinite(value):
                raise ValueError(f"Footstep.{name} must be finite, got {value}")
            object.__setattr__(self, name, value)
        if self.single_support <= 0.0 or self.double_support <= 0.0:
            raise ValueError(
                f"Footstep durations must be positive, got single_support {self.single_support} s "
                f"and double_support {self.double_support} s"
            )

    @property
    def pose(self) -> np.ndarray:
        """``[x, y, ψ]`` of the footprint, (3,)."""
        return np.array([self.x, self.y, self.yaw])

    @property
    def duration(self) -> float:
        """Double plus single support [s]."""
        return self.double_support + self.single_support


@dataclass(frozen=True)
class StepLimits:
    """Kinematic limits of one step, expressed in the stance-foot frame {F_st}.

    The swing footprint relative to the stance sole centre, ``[Δx, Δy, Δψ]`` in {F_st}, is kept in
    ``−max_backward ≤ Δx ≤ max_forward``, ``min_separation ≤ side·Δy ≤ max_separation`` (side = +1
    for a left swing foot) and ``|Δψ| ≤ max_yaw``. Defaults are HRP-2 class: feet 0.21 m apart,
    steps up to 0.25 m.

    Attributes:
        foot_separation: nominal lateral distance between the sole centres [m].
        max_forward, max_backward: longitudinal reach [m].
        min_separation, max_separation: lateral distance range between the sole centres [m].
        max_yaw: relative heading change per step [rad].
    """

    foot_separation: float = 0.21
    max_forward: float = 0.25
    max_backward: float = 0.15
    min_separation: float = 0.17
    max_separation: float = 0.35
    max_yaw: float = 0.35

    def __post_init__(self) -> None:
        for name in (
            "foot_separation",
            "max_forward",
            "max_backward",
            "min_separation",
            "max_separation",
            "max_yaw",
        ):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"StepLimits.{name} must be finite and ≥ 0, got {value}")
        if not self.min_separation <= self.foot_separation <= self.max_separation:
            raise ValueError(
                f"StepLimits needs min_separation ≤ foot_separation ≤ max_separation, got "
                f"{self.min_separation} ≤ {self.foot_separation} ≤ {self.max_separation}"
            )

    def clip(self, relative, swing_foot: Foot) -> np.ndarray:
        """Clip a relative footprint ``[Δx, Δy, Δψ]`` in {F_st} to the limits; returns a copy."""
        rel = as_finite_array(relative, (3,), "relative").copy()
        side = Foot(swing_foot).side
        rel[0] = np.clip(rel[0], -self.max_backward, self.max_forward)
        rel[1] = side * np.clip(side * rel[1], self.min_separation, self.max_separation)
        rel[2] = np.clip(wrap_angle(rel[2]), -self.max_yaw, self.max_yaw)
        return rel

    def to_world(self, stance_pose, relative) -> np.ndarray:
        """The footprint ``[x, y, ψ]`` in {W} of a relative footprint w.r.t. ``stance_pose``."""
        stance = as_finite_array(stance_pose, (3,), "stance_pose")
        rel = as_finite_array(relative, (3,), "relative")
        xy = stance[:2] + planar_rotation(stance[2]) @ rel[:2]
        return np.array([xy[0], xy[1], float(wrap_angle(stance[2] + rel[2]))])

    def to_stance(self, stance_pose, pose) -> np.ndarray:
        """The pose ``[x, y, ψ]`` in {W} expressed relative to ``stance_pose`` (inverse of
        :meth:`to_world`)."""
        stance = as_finite_array(stance_pose, (3,), "stance_pose")
        target = as_finite_array(pose, (3,), "pose")
        xy = planar_rotation(stance[2]).T @ (target[:2] - stance[:2])
        return np.array([xy[0], xy[1], float(wrap_angle(target[2] - stance[2]))])


class Segment(NamedTuple):
    """One phase of a gait, ``samples`` control periods long.

    The ZMP goes from ``zmp_start`` to ``zmp_end`` (equal in single support). In single support
    ``swing_foot`` travels from ``swing_start`` to ``swing_end`` (planar poses); in double support
    ``swing_foot`` is ``None``. ``stance_foot`` is the foot the ZMP is on or heading to.
    ``step_index`` is the index of the footstep the segment belongs to, −1 for the final double
    support.
    """

    phase: SupportPhase
    samples: int
    zmp_start: np.ndarray  # (2,) [m]
    zmp_end: np.ndarray  # (2,) [m]
    stance_foot: Foot
    swing_foot: Foot | None
    swing_start: np.ndarray | None  # (3,) [m, m, rad]
    swing_end: np.ndarray | None  # (3,) [m, m, rad]
    step_index: int


def plan_segments(
    feet_poses,
    footsteps: Sequence[Footstep],
    period: float,
    zmp_start=None,
    first_double_support: float | None = None,
    final_double_support: float = 0.1,
) -> list[Segment]:
    """Split a footstep sequence into double- and single-support segments.

    Args:
        feet_poses: (2, 3) planar poses of the right and left soles at the start.
        footsteps: the steps, in order; each swings ``step.foot`` while the other foot stands.
        period: the control period T [s].
        zmp_start: (2,) ZMP at the start [m]; default the mid-point of the feet.
        first_double_support: duration of the first step's double support [s] when it should
            differ from ``footsteps[0].double_support`` (e.g. a slower start from standing).
        final_double_support: duration of the closing transfer to the mid-point [s]; no closing
            segment when there are no footsteps.

    Returns:
        The segments in time order.
    """
    feet = as_finite_array(feet_poses, (2, 3), "feet_poses").copy()
    zmp = (
        0.5 * (feet[0, :2] + feet[1, :2])
        if zmp_start is None
        else as_finite_array(zmp_start, (2,), "zmp_start").copy()
    )
    segments: list[Segment] = []
    for index, step in enumerate(footsteps):
        if not isinstance(step, Footstep):
            raise TypeError(f"footsteps[{index}] must be a Footstep, got {type(step).__name__}")
        stance = step.foot.other
        stance_xy = feet[stance, :2].copy()
        ds = step.double_support
        if index == 0 and first_double_support is not None:
            ds = first_double_support
        segments.append(
            Segment(
                SupportPhase.DOUBLE,
                samples_in(ds, period, "double_support"),
                zmp,
                stance_xy,
                stance,
                None,
                None,
                None,
                index,
            )
        )
        segments.append(
            Segment(
                SupportPhase(int(stance)),
                samples_in(step.single_support, period, "single_support"),
                stance_xy,
                stance_xy,
                stance,
                step.foot,
                feet[step.foot].copy(),
                step.pose,
                index,
            )
        )
        feet[step.foot] = step.pose
        zmp = stance_xy
    if footsteps:
        segments.append(
            Segment(
                SupportPhase.DOUBLE,
                samples_in(final_double_support, period, "final_double_support"),
                zmp,
                0.5 * (feet[0, :2] + feet[1, :2]),
                footsteps[-1].foot.other,
                None,
                None,
                None,
                -1,
            )
        )
    return segments


def transfer_profile(tau: np.ndarray, transfer: str) -> np.ndarray:
    """The double-support ZMP blend at normalised time τ ∈ [0, 1]: linear or smoothstep."""
    if transfer == "linear":
        return tau
    if transfer == "smooth":
        return tau * tau * (3.0 - 2.0 * tau)
    raise ValueError(f"transfer must be 'linear' or 'smooth', got {transfer!r}")


class ZmpReference(NamedTuple):
    """A sampled ZMP reference: sample j is at time (j + 1) T after the start."""

    zmp: np.ndarray  # (n, 2) [m]
    phase: np.ndarray  # (n,) SupportPhase values
    stance_foot: np.ndarray  # (n,) Foot values


def zmp_reference(
    feet_poses,
    footsteps: Sequence[Footstep],
    period: float = 0.005,
    zmp_start=None,
    first_double_support: float | None = None,
    final_double_support: float = 0.1,
    transfer: str = "linear",
) -> ZmpReference:
    """The ZMP reference of a footstep sequence, sampled at ``period`` (see :func:`plan_segments`).

    Single support holds the ZMP at the stance sole centre; double support blends it from the
    previous support to the next with ``transfer`` ("linear" as Kajita 2003, or "smooth", a
    C¹ smoothstep). Samples cover (0, total duration]; the last sample is the final mid-point.
    """
    transfer_profile(np.zeros(1), transfer)
    segments = plan_segments(
        feet_poses, footsteps, period, zmp_start, first_double_support, final_double_support
    )
    total = sum(seg.samples for seg in segments)
    zmp = np.empty((total, 2))
    phase = np.empty(total, dtype=np.int8)
    stance = np.empty(total, dtype=np.int8)
    start = 0
    for seg in segments:
        stop = start + seg.samples
        tau = np.arange(1, seg.samples + 1) / seg.samples
        blend = transfer_profile(tau, transfer)[:, None]
        zmp[start:stop] = seg.zmp_start + blend * (seg.zmp_end - seg.zmp_start)
        phase[start:stop] = seg.phase
        stance[start:stop] = seg.stance_foot
        start = stop
    return ZmpReference(zmp, phase, stance)


def footsteps_from_velocity(
    feet_poses,
    velocity: float,
    yaw_rate: float,
    steps: int,
    limits: StepLimits | None = None,
    single_support: float = 0.7,
    double_support: float = 0.1,
    first_foot: Foot | None = None,
    close: bool = True,
) -> list[Footstep]:
    """Footsteps that walk a unicycle path of forward speed ``velocity`` and ``yaw_rate``.

    The body frame starts at the mid-point of the feet with their mean heading. Each step of
    duration T_s = double + single support advances it by L = v T_s along its heading, turned by
    Δψ = ω T_s first; the swing foot lands at ±foot_separation/2 beside it. L is clipped to
    ``[−max_backward, max_forward]`` and Δψ to ±``max_yaw`` (so the walked speed is the commanded
    one only within the limits). With ``close`` a last step sets the feet side by side.

    Args:
        feet_poses: (2, 3) planar poses of the right and left soles.
        velocity: forward speed v [m/s] (negative walks backward).
        yaw_rate: ω [rad/s], positive turns left.
        steps: number of advancing steps (≥ 0), not counting the closing one.
        limits: step limits; default :class:`StepLimits`.
        first_foot: the first swing foot; default the left one for a left turn, else the right.
        close: append the closing step.
    """
    limits = StepLimits() if limits is None else limits
    feet = as_finite_array(feet_poses, (2, 3), "feet_poses")
    if not (np.isfinite(velocity) and np.isfinite(yaw_rate)):
        raise ValueError(f"velocity and yaw_rate must be finite, got {velocity}, {yaw_rate}")
    if int(steps) != steps or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps}")
    step_time = single_support + double_support
    length = float(np.clip(velocity * step_time, -limits.max_backward, limits.max_forward))
    turn = float(np.clip(yaw_rate * step_time, -limits.max_yaw, limits.max_yaw))
    foot = (Foot.LEFT if yaw_rate > 0.0 else Foot.RIGHT) if first_foot is None else Foot(first_foot)
    heading = float(feet[0, 2] + 0.5 * wrap_angle(feet[1, 2] - feet[0, 2]))
    centre = 0.5 * (feet[0, :2] + feet[1, :2])
    half = 0.5 * limits.foot_separation
    result: list[Footstep] = []
    for index in range(int(steps) + (1 if close else 0)):
        if index < steps:
            heading += turn
            centre = centre + length * np.array([np.cos(heading), np.sin(heading)])
        xy = centre + planar_rotation(heading) @ np.array([0.0, foot.side * half])
        result.append(
            Footstep(
                foot,
                xy[0],
                xy[1],
                float(wrap_angle(heading)),
                single_support,
                double_support,
            )
        )
        foot = foot.other
    return result
