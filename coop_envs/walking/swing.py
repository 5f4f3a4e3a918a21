"""Swing-foot trajectories with ground clearance and soft lift-off and touch-down.

With τ = t / T_ss ∈ [0, 1] the normalised swing time:

* horizontal position and yaw follow the quintic ``s(τ) = 10τ³ − 15τ⁴ + 6τ⁵``, whose velocity
  and acceleration vanish at τ = 0 and τ = 1;
* the height is ``z(τ) = z₀ + (z₁ − z₀) s(τ) + h b(τ)`` with the bump ``b(τ) = 64 τ³ (1 − τ)³``:
  b(½) = 1 is its maximum and b, b′, b″ vanish at both ends, so on level ground the apex is
  exactly the clearance h and the foot lifts off and lands with zero velocity and acceleration.

The yaw is blended along the shorter way round. Everything is vectorised over samples of τ.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.quintic import quintic
from coop_envs.walking.footsteps import wrap_angle

__all__ = ["SwingConfig", "SwingSample", "swing_trajectory"]


@dataclass(frozen=True)
class SwingConfig:
    """Swing-foot shape.

    Attributes:
        clearance: apex height h of the sole above the straight start–end blend [m]
            (jrl-walkgen HRP-2: 0.05–0.07 m).
    """

    clearance: float = 0.05

    def __post_init__(self) -> None:
        if not (np.isfinite(self.clearance) and self.clearance >= 0.0):
            raise ValueError(
                f"SwingConfig.clearance must be finite and ≥ 0 m, got {self.clearance}"
            )


class SwingSample(NamedTuple):
    """Swing-foot reference at n samples (sole centre, in {W})."""

    position: np.ndarray  # (n, 3) [m]
    velocity: np.ndarray  # (n, 3) [m/s]
    acceleration: np.ndarray  # (n, 3) [m/s²]
    yaw: np.ndarray  # (n,) [rad]
    yaw_rate: np.ndarray  # (n,) [rad/s]
    rotation: np.ndarray  # (n, 3, 3), rotation about z by yaw


def _bump(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """b, db/dτ, d²b/dτ² of 64 τ³ (1 − τ)³."""
    u = tau * (1.0 - tau)
    du = 1.0 - 2.0 * tau
    b = 64.0 * u**3
    db = 192.0 * u * u * du
    ddb = 192.0 * (2.0 * u * du * du - 2.0 * u * u)
    return b, db, ddb


def swing_trajectory(
    start, end, duration: float, tau, config: SwingConfig | None = None
) -> SwingSample:
    """Sample the swing from ``start`` to ``end`` at normalised times ``tau``.

    Args:
        start, end: (4,) ``[x, y, z, ψ]`` of the sole centre at lift-off and touch-down [m, rad].
        duration: the single-support time T_ss [s] (scales the derivatives).
        tau: (n,) normalised times in [0, 1].
        config: the swing shape; default :class:`SwingConfig`.

    Raises:
        ValueError: ``duration`` is not positive, or some τ lies outside [0, 1].
    """
    config = SwingConfig() if config is None else config
    p0 = as_finite_array(start, (4,), "start")
    p1 = as_finite_array(end, (4,), "end")
    t = as_finite_array(np.atleast_1d(tau), (None,), "tau")
    if not (np.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration must be a positive time in s, got {duration}")
    if t.size and (t.min() < 0.0 or t.max() > 1.0):
        raise ValueError(f"tau must lie in [0, 1], got values in [{t.min():g}, {t.max():g}]")
    s, ds, dds = quintic(t)
    b, db, ddb = _bump(t)
    delta = p1[:3] - p0[:3]  # (3,)
    delta_yaw = float(wrap_angle(p1[3] - p0[3]))
    inv_t = 1.0 / duration
    position = p0[:3] + s[:, None] * delta
    velocity = (ds * inv_t)[:, None] * delta
    acceleration = (dds * inv_t * inv_t)[:, None] * delta
    position[:, 2] += config.clearance * b
    velocity[:, 2] += config.clearance * db * inv_t
    acceleration[:, 2] += config.clearance * ddb * inv_t * inv_t
    yaw = wrap_angle(p0[3] + s * delta_yaw)
    yaw_rate = ds * inv_t * delta_yaw
    rotation = np.zeros((t.size, 3, 3))
    cos, sin = np.cos(yaw), np.sin(yaw)
    rotation[:, 0, 0] = cos
    rotation[:, 0, 1] = -sin
    rotation[:, 1, 0] = sin
    rotation[:, 1, 1] = cos
    rotation[:, 2, 2] = 1.0
    return SwingSample(position, velocity, acceleration, yaw, yaw_rate, rotation)
