"""The leader–follower step law (6.90) of §6.4.4.

When the leader moves the object, the follower's hands are dragged from their neutral position
X^neutral to X^move. The follower steps so as to bring ΔX = X^move − X^neutral back to zero, with a
virtual spring and damper between object and robot:

    X^step = K_Pstep ΔX + K_Dstep ΔẊ.                                              (6.90)

X^step is the next desired footprint w.r.t. the current stance foot. Here it is planar,
``[Δx, Δy, Δψ]`` in the stance-foot frame {F_st} (the caller projects the hand displacement onto
the ground plane and yaw; the other components cannot be stepped), and it is the displacement of
the footprint from its *neutral* place beside the stance foot, ``[0, ±foot_separation, 0]``, so
ΔX = 0 gives a step in place. **The result is clipped** to the step limits
(:class:`~coop_envs.walking.footsteps.StepLimits`); :class:`StepCommand` says which components
were clipped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.walking.footsteps import Foot, Footstep, StepLimits

__all__ = ["StepCommand", "StepPDConfig", "step_pd"]


@dataclass(frozen=True)
class StepPDConfig:
    """Gains of (6.90) per planar axis ``[x, y, ψ]`` and the limits the step is clipped to.

    Attributes:
        kp: K_Pstep diagonal, (3,) [1] (footprint displacement per hand displacement).
        kd: K_Dstep diagonal, (3,) [s].
        limits: the step limits.
        single_support, double_support: timing of the commanded steps [s].
    """

    kp: tuple[float, float, float] = (1.0, 1.0, 1.0)
    kd: tuple[float, float, float] = (0.1, 0.1, 0.1)
    limits: StepLimits = field(default_factory=StepLimits)
    single_support: float = 0.7
    double_support: float = 0.1

    def __post_init__(self) -> None:
        for name in ("kp", "kd"):
            gains = np.asarray(getattr(self, name), dtype=float)
            if gains.shape != (3,) or not np.all(np.isfinite(gains)) or np.any(gains < 0.0):
                raise ValueError(
                    f"StepPDConfig.{name} must be 3 finite gains ≥ 0 for [x, y, ψ], got "
                    f"{getattr(self, name)!r}"
                )
            object.__setattr__(self, name, tuple(float(g) for g in gains))
        if not (self.single_support > 0.0 and self.double_support > 0.0):
            raise ValueError(
                f"StepPDConfig durations must be > 0 s, got single_support "
                f"{self.single_support}, double_support {self.double_support}"
            )


class StepCommand(NamedTuple):
    """Result of :func:`step_pd`."""

    footstep: Footstep  # the footprint in {W}
    step: np.ndarray  # (3,) X^step after clipping, w.r.t. the neutral footprint in {F_st}
    unclipped: np.ndarray  # (3,) X^step of (6.90) before clipping
    clipped: np.ndarray  # (3,) bool, which components the limits changed


def step_pd(
    stance_pose,
    swing_foot: Foot,
    hand_displacement,
    hand_displacement_rate,
    config: StepPDConfig | None = None,
) -> StepCommand:
    """The next footstep of a follower robot by (6.90), clipped to the step limits.

    Args:
        stance_pose: (3,) planar pose of the stance sole in {W}.
        swing_foot: the foot to place (the stance foot is the other).
        hand_displacement: (3,) ΔX = X^move − X^neutral, planar ``[x, y, ψ]`` in {F_st} [m, rad].
        hand_displacement_rate: (3,) ΔẊ [m/s, rad/s].
        config: gains and limits.
    """
    config = StepPDConfig() if config is None else config
    foot = Foot(swing_foot)
    delta = as_finite_array(hand_displacement, (3,), "hand_displacement")
    rate = as_finite_array(hand_displacement_rate, (3,), "hand_displacement_rate")
    unclipped = np.asarray(config.kp) * delta + np.asarray(config.kd) * rate  # (6.90)
    neutral = np.array([0.0, foot.side * config.limits.foot_separation, 0.0])
    relative = config.limits.clip(neutral + unclipped, foot)
    step = relative - neutral
    pose = config.limits.to_world(stance_pose, relative)
    footstep = Footstep(foot, *pose, config.single_support, config.double_support)
    clipped = np.abs(step - unclipped) > 1e-12
    return StepCommand(footstep, step, unclipped, clipped)
