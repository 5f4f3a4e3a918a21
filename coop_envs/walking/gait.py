"""On-line walking pattern generator: footsteps → ZMP reference → CoM (preview control) and feet.

Each control period :meth:`WalkingPatternGenerator.step` returns the references the whole-body IK
of (6.89) needs: the CoM from Kajita's preview control (:mod:`.preview`), both feet (the swing
foot from :mod:`.swing`), the support phase and the stance foot. Footsteps can be appended or
replaced while walking (§6.4.1: the planner decides at every touch-down); with none the robot
stands, its ZMP reference at the mid-point of its feet.

Everything that does not depend on the current period is computed when the footsteps change: the
ZMP reference, phases and feet trajectories are sampled into arrays that reach from the current
sample to the end of the plan plus a standing tail one preview window long. A period then costs
one preview-controller step and a few array views.

Feet are given by their sole centres on flat ground at z = 0; the CoM reference is at constant
height z_c. Segments that begin within the preview horizon are committed, so the ZMP reference
never changes inside the window the controller has already seen. With the planner of §6.4.1
the control loop reads::

    sample = gait.step()
    if sample.touchdown or not gait.walking:
        steps = planner.plan(gait.committed_feet_poses(), reference_pose, gait.walking,
                             gait.committed_last_swing)
        gait.set_footsteps(steps)

Because of the commitment, the robot reacts to a new reference about one preview horizon
(two steps) later; a caller can pass the planner a reference predicted that far ahead. The one
change inside the window is :meth:`WalkingPatternGenerator.move_landing`, the swing under way
landing elsewhere (a step adjustment, :mod:`coop_envs.walking.step_adjustment`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.quintic import quintic
from coop_envs.walking.footsteps import (
    Foot,
    Footstep,
    Segment,
    SupportPhase,
    plan_segments,
    samples_in,
    transfer_profile,
)
from coop_envs.walking.preview import PreviewConfig, ZmpPreviewController, step_many
from coop_envs.walking.swing import SwingConfig, swing_trajectory

__all__ = [
    "GaitConfig",
    "GaitSample",
    "GaitTiming",
    "PatternRequest",
    "WalkingPatternGenerator",
    "step_patterns",
]

_PHASES = tuple(SupportPhase)
_FEET = tuple(Foot)


@dataclass(frozen=True)
class GaitConfig:
    """Parameters of the walking pattern generator.

    Attributes:
        preview: the preview controller (period, horizon, z_c, weights).
        swing: the swing-foot shape (clearance).
        start_delay: when walking starts from standing, the ZMP reference is held at the
            mid-point for this long before the first double support [s]. Footsteps given on-line
            enter the preview window at once; a delay of about the preview horizon (1.6 s) lets
            the controller anticipate them (shorter delays leave a ZMP transient of the
            cart-table at the start: 6–18 cm at 0.8 s, < 1 cm at 1.6 s for z_c = 0.81 m).
        start_double_support: duration of that first double support [s].
        final_double_support: the transfer of the ZMP to the mid-point after the last step [s].
        transfer: double-support ZMP blend, "linear" or "smooth".
        commit_horizon: footsteps whose double support begins within this time of the current
            sample are kept by :meth:`WalkingPatternGenerator.set_footsteps` [s]; None means
            the preview horizon N T, so that the ZMP reference never changes inside the preview
            window (a change 0.8 s ahead of a 0.25 m step throws the cart-table's ZMP ≈ 0.4 m).
            0 lets every footstep whose double support has not begun be replaced.
    """

    preview: PreviewConfig = field(default_factory=PreviewConfig)
    swing: SwingConfig = field(default_factory=SwingConfig)
    start_delay: float = 1.6
    start_double_support: float = 0.2
    final_double_support: float = 0.1
    transfer: str = "linear"
    commit_horizon: float | None = None

    def __post_init__(self) -> None:
        if self.commit_horizon is not None and not (
            np.isfinite(self.commit_horizon) and self.commit_horizon >= 0.0
        ):
            raise ValueError(
                f"GaitConfig.commit_horizon must be None or a finite time ≥ 0 s, got "
                f"{self.commit_horizon}"
            )
        samples_in(self.start_delay, self.preview.period, "start_delay")
        samples_in(self.start_double_support, self.preview.period, "start_double_support")
        samples_in(self.final_double_support, self.preview.period, "final_double_support")
        transfer_profile(np.zeros(1), self.transfer)


class GaitSample(NamedTuple):
    """References at the current control period. Arrays are views the next step overwrites."""

    time: float  # [s] since construction
    com_position: np.ndarray  # (3,) [m], z = z_c
    com_velocity: np.ndarray  # (3,) [m/s]
    com_acceleration: np.ndarray  # (3,) [m/s²]
    zmp_reference: np.ndarray  # (2,) [m]
    zmp_window: np.ndarray  # (N + 1, 2) reference from this sample on [m]
    zmp_model: np.ndarray  # (2,) ZMP of the cart-table at the CoM state [m]
    phase: SupportPhase
    stance_foot: Foot  # the foot the ZMP is on or heading to
    swing_foot: Foot | None  # None in double support
    touchdown: bool  # a swing ended at this sample: time to call the planner
    feet_position: np.ndarray  # (2, 3) sole centres, rows right, left [m]
    feet_velocity: np.ndarray  # (2, 3) [m/s]
    feet_acceleration: np.ndarray  # (2, 3) [m/s²]
    feet_yaw: np.ndarray  # (2,) [rad]
    feet_yaw_rate: np.ndarray  # (2,) [rad/s]
    feet_rotation: np.ndarray  # (2, 3, 3)


class GaitTiming(NamedTuple):
    """Where the current sample sits in the plan (:meth:`WalkingPatternGenerator.timing`).

    Times are from the current sample [s]; ``math.inf`` where the plan holds no such event (a
    foot with no swing planned). Events inside the preview window are committed; later ones
    may still be replanned.
    """

    phase_fraction: float  # in [0, 1): how far the current segment has run; 0 when standing
    segment_remaining: float  # until the current segment ends (0 when standing)
    lift_off: np.ndarray  # (2,) until each foot's next lift-off (its first sample in the air)
    touch_down: np.ndarray  # (2,) until each foot's next touch-down (its last swing sample)
    next_footstep: Footstep | None  # the swing in progress, else the next one planned


class _Plan(NamedTuple):
    zmp: np.ndarray  # (M, 2)
    phase: np.ndarray  # (M,) int8
    stance: np.ndarray  # (M,) int8
    swing: np.ndarray  # (M,) int8, −1 in double support
    touchdown: np.ndarray  # (M,) bool
    position: np.ndarray  # (M, 2, 3)
    velocity: np.ndarray  # (M, 2, 3)
    acceleration: np.ndarray  # (M, 2, 3)
    yaw: np.ndarray  # (M, 2)
    yaw_rate: np.ndarray  # (M, 2)
    rotation: np.ndarray  # (M, 2, 3, 3)


def _empty_plan(size: int) -> _Plan:
    return _Plan(
        np.empty((size, 2)),
        np.empty(size, np.int8),
        np.empty(size, np.int8),
        np.full(size, -1, np.int8),
        np.zeros(size, bool),
        np.empty((size, 2, 3)),
        np.zeros((size, 2, 3)),
        np.zeros((size, 2, 3)),
        np.empty((size, 2)),
        np.zeros((size, 2)),
        np.zeros((size, 2, 3, 3)),
    )


class _Entry(NamedTuple):
    """A segment placed on the global sample axis: samples first … end − 1."""

    kind: str  # "hold", "ramp" (double support to a stance foot), "swing" or "final"
    segment: Segment
    footstep: Footstep | None
    first: int
    end: int


class WalkingPatternGenerator:
    """Footsteps in, CoM / feet / phase references out, one control period at a time.

    Args:
        feet_poses: (2, 3) planar poses ``[x, y, ψ]`` of the right and left sole centres; the
            ground is the plane z = 0.
        config: generator parameters.
        com_position: (2,) initial CoM ground position [m]; default the mid-point of the feet.
            The CoM starts at rest.
    """

    def __init__(self, feet_poses, config: GaitConfig | None = None, com_position=None) -> None:
        self.config = GaitConfig() if config is None else config
        feet = as_finite_array(feet_poses, (2, 3), "feet_poses")
        middle = 0.5 * (feet[0, :2] + feet[1, :2])
        start = middle if com_position is None else com_position
        self.preview = ZmpPreviewController(self.config.preview, start)
        self._period = self.config.preview.period
        self._tail = self.config.preview.horizon + 2
        horizon = self.config.commit_horizon
        self._commit = (
            self.config.preview.horizon if horizon is None else round(horizon / self._period)
        )
        self._k = 0
        self._plan_start = 0
        self._entries: list[_Entry] = []
        self._last_swing: Foot | None = None
        self._com = np.zeros((3, 3))  # rows position, velocity, acceleration
        self._com[0, :2] = self.preview.state[0]
        self._com[0, 2] = self.config.preview.com_height
        self._plan = _empty_plan(self._tail)
        self._stand_index = 0
        self._fill_standing(self._plan, 0, feet, middle, Foot.RIGHT)

    # ----------------------------------------------------------------- plan construction
    def _fill_standing(self, plan: _Plan, start: int, feet, zmp, stance: Foot) -> None:
        plan.zmp[start:] = zmp
        plan.phase[start:] = SupportPhase.DOUBLE
        plan.stance[start:] = stance
        plan.swing[start:] = -1
        plan.touchdown[start:] = False
        self._fill_feet(plan, slice(start, None), feet)

    @staticmethod
    def _fill_feet(plan: _Plan, rows: slice, feet: np.ndarray) -> None:
        plan.position[rows, :, :2] = feet[:, :2]
        plan.position[rows, :, 2] = 0.0
        plan.velocity[rows] = 0.0
        plan.acceleration[rows] = 0.0
        plan.yaw[rows] = feet[:, 2]
        plan.yaw_rate[rows] = 0.0
        cos, sin = np.cos(feet[:, 2]), np.sin(feet[:, 2])
        plan.rotation[rows] = 0.0
        plan.rotation[rows, :, 0, 0] = cos
        plan.rotation[rows, :, 0, 1] = -sin
        plan.rotation[rows, :, 1, 0] = sin
        plan.rotation[rows, :, 1, 1] = cos
        plan.rotation[rows, :, 2, 2] = 1.0

    def _fill_segments(self, plan: _Plan, start: int, segments: list[Segment], feet) -> int:
        """Sample ``segments`` into ``plan`` from row ``start``; return the row after them."""
        feet = feet.copy()
        row = start
        for seg in segments:
            rows = slice(row, row + seg.samples)
            tau = np.arange(1, seg.samples + 1) / seg.samples
            blend = transfer_profile(tau, self.config.transfer)[:, None]
            plan.zmp[rows] = seg.zmp_start + blend * (seg.zmp_end - seg.zmp_start)
            plan.phase[rows] = seg.phase
            plan.stance[rows] = seg.stance_foot
            plan.touchdown[rows] = False
            self._fill_feet(plan, rows, feet)
            if seg.swing_foot is None:
                plan.swing[rows] = -1
            else:
                foot = seg.swing_foot
                plan.swing[rows] = foot
                begin = np.array([*seg.swing_start[:2], 0.0, seg.swing_start[2]])
                end = np.array([*seg.swing_end[:2], 0.0, seg.swing_end[2]])
                swing = swing_trajectory(
                    begin, end, seg.samples * self._period, tau, self.config.swing
                )
                plan.position[rows, foot] = swing.position
                plan.velocity[rows, foot] = swing.velocity
                plan.acceleration[rows, foot] = swing.acceleration
                plan.yaw[rows, foot] = swing.yaw
                plan.yaw_rate[rows, foot] = swing.yaw_rate
                plan.rotation[rows, foot] = swing.rotation
                plan.touchdown[row + seg.samples - 1] = True
                feet[foot] = seg.swing_end
            row += seg.samples
        return row

    def _split(self) -> tuple[list[_Entry], int, str]:
        """The committed prefix of the plan, the sample after it, and the kind of its last entry.

        Committed are the segments that begin within ``commit_horizon`` of the current sample
        (the one in progress included), and the swing of a committed double support. The kind
        "stand" means the committed part has ended (the robot stands).
        """
        commit_until = self._k + self._commit
        kept: list[_Entry] = []
        for entry in self._entries:
            if entry.first <= commit_until or (
                entry.kind == "swing" and kept and kept[-1].footstep is entry.footstep
            ):
                kept.append(entry)
            else:
                break
        k = self._k
        if kept and kept[-1].end - 1 > k:  # finish the committed entries
            keep_until, last_kind = kept[-1].end, kept[-1].kind
        elif kept and kept[-1].end - 1 == k:  # the last one ends at this very sample
            keep_until, last_kind = k + 1, kept[-1].kind
        else:
            keep_until, last_kind = k + 1, "stand"
        if last_kind == "final" and keep_until == k + 1:
            last_kind = "stand"
        return kept, keep_until, last_kind

    def _state_at(self, sample: int) -> tuple[np.ndarray, np.ndarray, Foot]:
        """Feet poses (2, 3), ZMP reference (2,) and stance foot planned at a global sample."""
        row = sample - self._plan_start
        plan = self._plan
        feet = np.column_stack([plan.position[row, :, :2], plan.yaw[row]])
        return feet, plan.zmp[row].copy(), Foot(int(plan.stance[row]))

    def set_footsteps(self, footsteps: Sequence[Footstep]) -> None:
        """Replace every footstep that is not committed with ``footsteps``.

        Committed, and kept, are the segments (swings, double supports, the start delay, the
        final double support) that begin within ``commit_horizon`` of the current sample
        (default: the preview horizon), so that the ZMP reference inside the preview window
        never changes under the controller. Plan the new footsteps from
        :meth:`committed_feet_poses` and :attr:`committed_last_swing`. The new plan continues
        from the end of the committed part:

        * after a swing: the next step's own double support (walking goes on);
        * after the start delay: the start double support;
        * from standing or a final double support: the start delay, then the start double
          support (so a stop that is already committed is carried out before walking resumes).

        An empty sequence stops the robot: a final double support to the mid-point of the feet
        follows the committed steps.
        """
        footsteps = list(footsteps)
        for index, step in enumerate(footsteps):
            if not isinstance(step, Footstep):
                raise TypeError(f"footsteps[{index}] must be a Footstep, got {type(step).__name__}")
        kept, keep_until, last_kind = self._split()
        rest = self._entries[len(kept) :]
        feet, zmp, stance = self._state_at(keep_until - 1)
        middle = 0.5 * (feet[0, :2] + feet[1, :2])
        period = self._period
        cfg = self.config
        entries: list[tuple[str, Segment, Footstep | None]] = []
        if footsteps:
            first_ds = cfg.start_double_support if last_kind in ("hold", "stand", "final") else None
            entries = self._step_entries(feet, footsteps, zmp, first_ds)
            if last_kind in ("stand", "final"):
                n = samples_in(cfg.start_delay, period, "start_delay")
                hold = Segment(SupportPhase.DOUBLE, n, zmp, zmp, stance, None, None, None, -1)
                entries.insert(0, ("hold", hold, None))
        elif last_kind == "swing":
            if [e.kind for e in rest] == ["final"]:
                return  # already stopping after the committed steps
            entries.append(self._final_entry(zmp, middle, stance))
        elif not rest:
            return
        self._rebuild(keep_until, kept, entries, feet)

    def committed_feet_poses(self) -> np.ndarray:
        """(2, 3) sole poses at the end of the committed part of the plan: where the footsteps
        given to :meth:`set_footsteps` start from."""
        _, keep_until, _ = self._split()
        return self._state_at(keep_until - 1)[0]

    def time_to_new_swing(self, double_support: float) -> float:
        """Time from the current sample until the swing of the first footstep given to
        :meth:`set_footsteps` now would begin [s]: the rest of the committed part, then (when
        walking would resume from standing) the start delay and the start double support, else
        the footstep's own ``double_support`` [s]. Its swing ends one single support later."""
        _, keep_until, last_kind = self._split()
        lead = (keep_until - 1 - self._k) * self._period
        if last_kind in ("stand", "final"):
            lead += self.config.start_delay
        if last_kind in ("hold", "stand", "final"):
            return lead + self.config.start_double_support
        return lead + double_support

    @property
    def committed_last_swing(self) -> Foot | None:
        """The swing foot of the last committed footstep (or of the last step taken)."""
        kept, _, _ = self._split()
        swings = [e for e in kept if e.kind == "swing"]
        return swings[-1].footstep.foot if swings else self._last_swing

    def _rebuild(self, keep_until: int, kept: list[_Entry], entries, feet: np.ndarray) -> None:
        """Resample the plan: rows from the current sample to ``keep_until`` are copied, the new
        ``entries`` sampled after them, and a standing tail of one preview window appended."""
        old = self._plan
        offset = self._plan_start
        copied = keep_until - self._k
        segments = [seg for _, seg, _ in entries]
        size = copied + sum(seg.samples for seg in segments) + self._tail
        plan = _empty_plan(size)
        source = slice(self._k - offset, keep_until - offset)
        for new_array, old_array in zip(plan, old, strict=True):
            new_array[:copied] = old_array[source]
        end = self._fill_segments(plan, copied, segments, feet)
        final_feet = np.column_stack([plan.position[end - 1, :, :2], plan.yaw[end - 1]])
        final_stance = Foot(int(plan.stance[end - 1]))
        self._fill_standing(plan, end, final_feet, plan.zmp[end - 1].copy(), final_stance)
        self._plan = plan
        self._plan_start = self._k
        self._stand_index = end
        sample = keep_until
        for entry in kept:
            if entry.kind == "swing" and entry.end <= self._k + 1:
                self._last_swing = entry.footstep.foot
        self._entries = [e for e in kept if e.end > self._k]
        for kind, seg, step in entries:
            self._entries.append(_Entry(kind, seg, step, sample, sample + seg.samples))
            sample += seg.samples

    def swing_in_progress(self) -> tuple[Footstep, int] | None:
        """The footstep of the swing under way and the samples after the current one up to and
        including its touch-down sample (≥ 1), or None when no swing has samples left (double
        support, standing, or the touch-down sample itself)."""
        index = self._swing_under_way()
        if index is None:
            return None
        entry = self._entries[index]
        return entry.footstep, entry.end - 1 - self._k

    def _swing_under_way(self) -> int | None:
        """The index in the entries of the swing with samples left after the current one."""
        for index, entry in enumerate(self._entries):
            if entry.kind == "swing" and entry.first <= self._k < entry.end - 1:
                return index
        return None

    def move_landing(self, x: float, y: float) -> None:
        """Move the landing point of the swing under way to ``(x, y)`` in {W} [m], keeping its
        heading and its touch-down time: a step adjustment while the foot is in the air.

        The swing foot's remaining samples (after the current one) get the displacement blended
        in by the minimum-jerk profile (:func:`coop_envs.quintic.quintic`) over the time left, so
        its position, velocity and acceleration stay continuous at the current sample and
        reach the new landing at rest. Everything planned after the touch-down is planned again
        from the new footprint with the same footsteps (:func:`plan_segments`): the double
        support's ZMP ramp to the moved foot and, after the last footstep, the final transfer to
        the feet's new mid-point. So the ZMP reference inside the preview window changes: this
        is the one exception to the commitment of :meth:`set_footsteps`, and a footstep left
        where it was reproduces the plan exactly. Raises ``RuntimeError`` when no swing is under
        way (:meth:`swing_in_progress`).
        """
        found = self._swing_under_way()
        if found is None:
            raise RuntimeError(
                "move_landing needs a swing under way with samples left (see swing_in_progress)"
            )
        entry = self._entries[found]
        step = entry.footstep
        target = np.array([float(x), float(y)])
        if not np.all(np.isfinite(target)):
            raise ValueError(f"the landing point must be finite, got ({x}, {y})")
        delta = target - (step.x, step.y)
        samples = entry.end - 1 - self._k
        duration = samples * self._period
        tau = np.arange(1, samples + 1) / samples
        profile, rate, curvature = quintic(tau)
        rate /= duration
        curvature /= duration**2
        rows = slice(self._k + 1 - self._plan_start, entry.end - self._plan_start)
        foot = int(step.foot)
        plan = self._plan
        plan.position[rows, foot, :2] += profile[:, None] * delta
        plan.velocity[rows, foot, :2] += rate[:, None] * delta
        plan.acceleration[rows, foot, :2] += curvature[:, None] * delta
        moved = dataclasses.replace(step, x=target[0], y=target[1])
        segment = entry.segment._replace(swing_end=moved.pose)
        kept = [*self._entries[:found], entry._replace(segment=segment, footstep=moved)]
        rest = self._entries[found + 1 :]
        feet, zmp, stance = self._state_at(entry.end - 1)
        footsteps = [e.footstep for e in rest if e.kind == "swing"]
        entries: list[tuple[str, Segment, Footstep | None]] = []
        if footsteps:
            entries = self._step_entries(feet, footsteps, zmp, None)
        elif rest:  # the final double support, now to the new mid-point
            entries.append(self._final_entry(zmp, 0.5 * (feet[0, :2] + feet[1, :2]), stance))
        self._rebuild(entry.end, kept, entries, feet)

    def _step_entries(self, feet, footsteps, zmp, first_double_support) -> list:
        """The ``(kind, segment, footstep)`` entries of ``footsteps`` from ``feet`` and ``zmp``:
        a ramp and a swing per footstep, then the final double support."""
        segments = plan_segments(
            feet,
            footsteps,
            self._period,
            zmp,
            first_double_support,
            self.config.final_double_support,
        )
        kinds = ["ramp", "swing"] * len(footsteps) + ["final"]
        return [
            (kind, seg, None if kind == "final" else footsteps[seg.step_index])
            for kind, seg in zip(kinds, segments, strict=True)
        ]

    def _final_entry(self, zmp, middle, stance: Foot) -> tuple:
        """The entry of a final double support that takes the ZMP from ``zmp`` to ``middle``."""
        n = samples_in(self.config.final_double_support, self._period, "final_double_support")
        final = Segment(SupportPhase.DOUBLE, n, zmp, middle, stance, None, None, None, -1)
        return ("final", final, None)

    def append_footsteps(self, footsteps: Sequence[Footstep]) -> None:
        """Add footsteps after those already planned."""
        self.set_footsteps([*self.pending_footsteps, *footsteps])

    # ----------------------------------------------------------------- queries
    @property
    def time(self) -> float:
        """Time of the current sample [s]."""
        return self._k * self._period

    @property
    def pending_footsteps(self) -> list[Footstep]:
        """Planned footsteps that are not committed (those :meth:`set_footsteps` replaces)."""
        kept, _, _ = self._split()
        return [e.footstep for e in self._entries[len(kept) :] if e.kind == "swing"]

    @property
    def committed_footsteps(self) -> list[Footstep]:
        """Planned footsteps that are committed and whose swing has not ended."""
        kept, _, _ = self._split()
        return [e.footstep for e in kept if e.kind == "swing" and e.end > self._k + 1]

    @property
    def walking(self) -> bool:
        """Whether the plan goes on after the current sample (a step, the start delay or the
        final double support is under way); False when standing."""
        return self._k - self._plan_start < self._stand_index

    @property
    def last_swing(self) -> Foot | None:
        """The foot of the last swing that has touched down, None if none is remembered."""
        done = [e for e in self._entries if e.kind == "swing" and e.end <= self._k + 1]
        return done[-1].footstep.foot if done else self._last_swing

    def timing(self) -> GaitTiming:
        """The gait's timing at the current sample: phase fraction, time to each foot's next
        lift-off and touch-down, the next footstep (:class:`GaitTiming`), read off the plan's
        segments (nothing is simulated)."""
        k, period = self._k, self._period
        fraction = remaining = 0.0
        lift_off = np.full(2, math.inf)
        touch_down = np.full(2, math.inf)
        next_footstep = None
        for entry in self._entries:
            if entry.end <= k:
                continue
            if entry.first <= k and remaining == 0.0:  # the segment under way
                fraction = (k - entry.first) / (entry.end - entry.first)
                remaining = (entry.end - k) * period
            if entry.kind != "swing":
                continue
            foot = int(entry.footstep.foot)
            if next_footstep is None:
                next_footstep = entry.footstep
            if entry.first > k and lift_off[foot] == math.inf:
                lift_off[foot] = (entry.first - k) * period
            if touch_down[foot] == math.inf:
                touch_down[foot] = (entry.end - 1 - k) * period
        return GaitTiming(fraction, remaining, lift_off, touch_down, next_footstep)

    def planned_ahead(self, samples) -> tuple[np.ndarray, np.ndarray]:
        """The pattern's planned CoM and ZMP reference ``samples`` periods ahead of the current
        sample, each (len(samples), 2) [m], as planned now: the preview controller rolled out
        from its state (:meth:`ZmpPreviewController.predict`), the reference held at its last
        planned value beyond the plan (as :meth:`step` holds it). ``samples``: integers ≥ 1."""
        ahead = np.asarray(samples)
        if ahead.ndim != 1 or ahead.size == 0 or not np.issubdtype(ahead.dtype, np.integer):
            raise ValueError(f"samples must be a non-empty 1-D sequence of integers, got {samples}")
        if ahead.min() < 1:
            raise ValueError(f"samples must be ≥ 1 (periods ahead), got {ahead.tolist()}")
        row = self._k - self._plan_start
        last = int(ahead.max())
        rows = row + np.arange(last + self.preview.window_length - 1)
        zmp = self._plan.zmp[np.minimum(rows, self._plan.zmp.shape[0] - 1)]
        return self.preview.predict_at(zmp, ahead.tolist()), zmp[ahead].copy()

    def zmp_window(self) -> np.ndarray:
        """(N + 1, 2) ZMP reference from the current sample on, as planned now (a view)."""
        row = self._k - self._plan_start
        return self._plan.zmp[row : row + self._tail - 1]

    def feet_poses(self) -> np.ndarray:
        """(2, 3) planar poses of the soles at the current sample (a copy)."""
        row = self._k - self._plan_start
        return np.column_stack([self._plan.position[row, :, :2], self._plan.yaw[row]])

    def reset_com(self, com_position, com_velocity=(0.0, 0.0), com_acceleration=(0.0, 0.0)):
        """Re-seed the preview controller with a measured CoM state (ground components)."""
        self.preview.reset(com_position, com_velocity, com_acceleration)

    # ----------------------------------------------------------------- the control period
    def step(self) -> GaitSample:
        """Advance one control period and return the references at the new sample (a batch of
        one of :func:`step_patterns`)."""
        return step_patterns([PatternRequest(self)])[0]

    def _advance(self, state) -> GaitSample:
        """The period after the preview step to ``state``: the sample index, the plan's rows."""
        plan = self._plan
        row = self._k - self._plan_start
        self._k += 1
        row += 1
        if row > self._stand_index:
            self._plan_start += row - self._stand_index
            row = self._stand_index
        com = self._com
        com[0, :2] = state.position
        com[1, :2] = state.velocity
        com[2, :2] = state.acceleration
        swing = int(plan.swing[row])
        return GaitSample(
            self._k * self._period,
            com[0],
            com[1],
            com[2],
            plan.zmp[row],
            plan.zmp[row : row + self._tail - 1],
            state.zmp,
            _PHASES[plan.phase[row]],
            _FEET[plan.stance[row]],
            None if swing < 0 else _FEET[swing],
            bool(plan.touchdown[row]),
            plan.position[row],
            plan.velocity[row],
            plan.acceleration[row],
            plan.yaw[row],
            plan.yaw_rate[row],
            plan.rotation[row],
        )


class PatternRequest(NamedTuple):
    """One robot's control period of its pattern generator, for :func:`step_patterns`."""

    generator: WalkingPatternGenerator


def step_patterns(requests: list[PatternRequest]) -> list[GaitSample]:
    """:meth:`WalkingPatternGenerator.step` of R robots: their ZMP preview controllers advanced
    together (:func:`~coop_envs.walking.preview.step_many`, one pass of stacked products), then
    each generator's plan rows read. Each sample is that of the robot's own step, bit for bit."""
    generators = [r.generator for r in requests]
    states = step_many([g.preview for g in generators], [g.zmp_window() for g in generators])
    return [g._advance(state) for g, state in zip(generators, states, strict=True)]
