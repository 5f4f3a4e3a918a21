"""The minimum-jerk quintic blend ``s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`` on [0, 1] and its derivatives.

s(0) = 0, s(1) = 1, and s′ and s″ vanish at both ends, so a motion blended with it starts and
ends at rest with zero acceleration (C²). Used by the swing-foot trajectories
(:mod:`coop_envs.walking.swing`) and the §6.5 shake reference
(:mod:`coop_envs.dualarm.trajectory`). Layer 1: no imports; it takes floats and numpy arrays alike.
"""

from __future__ import annotations

__all__ = ["quintic"]


def quintic(tau):
    """s, ds/dτ, d²s/dτ² of ``10τ³ − 15τ⁴ + 6τ⁵`` at ``tau`` (a float or an array, unclamped).

    The caller clamps τ to [0, 1] where it may leave it (outside, the polynomial goes on).
    """
    t2 = tau * tau
    s = t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * t2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return s, ds, dds
