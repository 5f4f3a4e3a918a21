"""The metrics of ``docs/design.md``, computed in one place for baselines, rewards, benchmarks
and tests.

* **Fall**: base height below a fraction of nominal, or torso tilt beyond a limit.
* **ZMP margin**: signed distance from the measured ZMP to the boundary of the current support
  polygon [m], positive inside (the per-sample distance comes from
  :func:`coop_envs.walking.support.zmp_margin`); summarised here as min and mean.
* **Internal wrench**: peak and RMS of ‖f^I − f^I_des‖ [N] and ‖m^I − m^I_des‖ [N·m] over an
  episode, and the spike count (samples whose internal-force error exceeds a threshold).
* **Tracking**: object position [m] and orientation [rad] error against the reference.
* **Settle time** (:data:`SETTLE_S`): every metric counts from it on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array
from coop_envs.spatial import check_rotation, so3_log

__all__ = [
    "SETTLE_S",
    "FallCriterion",
    "InternalWrenchStats",
    "ZmpMarginStats",
    "internal_wrench_stats",
    "orientation_error",
    "torso_tilt",
    "zmp_margin_stats",
]


SETTLE_S = 0.3
"""Metrics count from this time on [s] (docs/design.md, "Settle time"): the grasp's contacts and
welds settle first (≈ 450 N internal-force transient in the carry, a sole landing; the palms'
squeeze in the §6.5 shake), which is neither standing nor carrying."""


@dataclass(frozen=True)
class FallCriterion:
    """When a humanoid counts as fallen (docs/design.md "Fall").

    Attributes:
        height_fraction: fallen when the base height drops below this fraction of its nominal
            standing height; in (0, 1).
        tilt_limit_rad: fallen when the torso's z axis leans more than this from the world
            vertical [rad]; in (0, π/2].
    """

    height_fraction: float = 0.6
    tilt_limit_rad: float = 0.7

    def __post_init__(self) -> None:
        if not 0.0 < self.height_fraction < 1.0:
            raise ValueError(f"height_fraction must lie in (0, 1), got {self.height_fraction}")
        if not 0.0 < self.tilt_limit_rad <= np.pi / 2:
            raise ValueError(f"tilt_limit_rad must lie in (0, π/2], got {self.tilt_limit_rad}")

    def has_fallen(self, base_height: float, nominal_height: float, tilt_rad: float) -> bool:
        """True when the base is too low or the torso leans too far."""
        if nominal_height <= 0.0:
            raise ValueError(f"nominal_height must be positive, got {nominal_height}")
        return bool(
            base_height < self.height_fraction * nominal_height or tilt_rad > self.tilt_limit_rad
        )

    def fallen(self, base_heights, nominal_heights, torso_zz) -> np.ndarray:
        """:meth:`has_fallen` for several robots at once, from their base heights (n,) [m], the
        nominal heights (n,) [m] (positive) and the z-z entries (n,) of their torso rotations in
        {W} (the cosine of the tilt); returns (n,) bool. For a control loop: no checks."""
        tilt = np.arccos(np.clip(torso_zz, -1.0, 1.0))
        return (base_heights < self.height_fraction * nominal_heights) | (
            tilt > self.tilt_limit_rad
        )


def torso_tilt(rotation_torso_world) -> float:
    """Angle [rad] between the torso's z axis and the world's vertical."""
    rotation = check_rotation(rotation_torso_world, "rotation_torso_world")
    return float(np.arccos(np.clip(rotation[2, 2], -1.0, 1.0)))


def orientation_error(rotation, rotation_reference) -> float:
    """Magnitude [rad] of the rotation between a measured and a reference orientation."""
    return float(
        np.linalg.norm(so3_log(check_rotation(rotation).T @ check_rotation(rotation_reference)))
    )


@dataclass(frozen=True)
class ZmpMarginStats:
    """Summary of one robot's ZMP margin over an episode [m]; positive means inside."""

    min_m: float
    mean_m: float


def zmp_margin_stats(margins) -> ZmpMarginStats:
    """Min and mean of a series of signed ZMP margins [m] (NaN samples, e.g. flight, skipped)."""
    values = np.asarray(margins, dtype=float).ravel()
    values = values[np.isfinite(values)]
    if values.size == 0:
        raise ValueError("margins must hold at least one finite sample")
    return ZmpMarginStats(min_m=float(values.min()), mean_m=float(values.mean()))


@dataclass(frozen=True)
class InternalWrenchStats:
    """Episode summary of an internal-wrench error (docs/design.md "Internal wrench")."""

    peak_N: float
    rms_N: float
    spikes: int
    peak_Nm: float
    rms_Nm: float


def internal_wrench_stats(
    internal_wrench, internal_wrench_desired, spike_threshold_N: float
) -> InternalWrenchStats:
    """Peak, RMS and spike count of the internal-wrench error of one internal wrench.

    Args:
        internal_wrench: (T, 6) samples of one F^I = [f^I; m^I] [N, N·m], e.g. F^I_AB of (6.71).
        internal_wrench_desired: (6,) or (T, 6), the setpoint.
        spike_threshold_N: a sample is a spike when ‖f^I − f^I_des‖ exceeds this [N].
    """
    wrench = np.asarray(internal_wrench, dtype=float)
    if wrench.ndim != 2 or wrench.shape[1] != 6 or wrench.shape[0] == 0:
        raise ShapeError(f"internal_wrench must have shape (T, 6) with T ≥ 1, got {wrench.shape}")
    as_finite_array(wrench, wrench.shape, "internal_wrench")
    desired = np.broadcast_to(np.asarray(internal_wrench_desired, dtype=float), wrench.shape)
    if spike_threshold_N <= 0.0:
        raise ValueError(f"spike_threshold_N must be positive, got {spike_threshold_N}")
    error = wrench - desired
    force = np.linalg.norm(error[:, :3], axis=1)
    moment = np.linalg.norm(error[:, 3:], axis=1)
    return InternalWrenchStats(
        peak_N=float(force.max()),
        rms_N=float(np.sqrt(np.mean(force**2))),
        spikes=int(np.count_nonzero(force > spike_threshold_N)),
        peak_Nm=float(moment.max()),
        rms_Nm=float(np.sqrt(np.mean(moment**2))),
    )
