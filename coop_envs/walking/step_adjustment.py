"""Step adjustment: the swing foot's landing moved while it is in the air, when the ankle
strategy alone cannot capture the divergent component of motion (DCM).

The chapter's walking (§6.4) keeps the footsteps of the planner and corrects the DCM error with
the ZMP alone (step 5 of :mod:`coop_envs.controllers.walking`). A sole has a finite size, so
that correction saturates when the desired ZMP is clipped at the support polygon's edge; a
narrow foot (the G1's is 75.6 mm wide) saturates under a push that HRP-2's 138 mm sole
absorbs. The chapter is silent on stepping; this follows the linear inverted pendulum's DCM
(Englsberger et al. 2015, "Three-dimensional bipedal walking control based on divergent
component of motion"; Khadiv et al. 2016, "Step timing adjustment") and is derived here.

In single support the DCM ``ξ = c + ċ/ω`` obeys ``ξ̇ = ω (ξ − p)``. With the ZMP held at the
saturated ``p = p_ref + u`` (``u`` the clipped offset of the desired ZMP from the model's), the
error ``e = ξ − ξ_ref`` against the pattern, whose ZMP stays at ``p_ref`` until the touch-down,
reaches

    e(T) = u + (e − u) e^{ωT}                                            (†)

after the ``T`` seconds left in the swing. (†) holds while the DCM is beyond the saturated
ZMP, ``(e − u) · e > 0``; otherwise the ZMP can still bring it back and no step is needed.
Landing the foot ``e(T)`` further along puts the DCM where the plan wanted it relative to the
new footprint. The pattern generator then plans its double support to the moved foot
(:meth:`~coop_envs.walking.gait.WalkingPatternGenerator.move_landing`), which moves the
reference DCM towards the measured one, so ``e`` and with it (†) shrink as the adjustment takes
effect: the landing follows (†) as an integral action, ``Δ += g · e(T)`` per control period
while the ZMP is saturated and the DCM diverges, and stops once the ankle strategy suffices
again (``coop_envs.controllers.walking.WalkingControllerConfig.step_adjustment``).

What it does not change: the measured stance ZMP during the rest of the swing after a push. It
stays at the sole's edge until the touch-down, most likely because the IK still tracks the
pattern's CoM and the stiff servos pull the CoM back towards it (not shown). So the step helps
from the landing on only. Measured on the G1 in docs/g1.md, "Step adjustment"; no robot
enables it by default.

Pure array functions on a leading robot axis R.
"""

from __future__ import annotations

import numpy as np

__all__ = ["touchdown_dcm_error"]


def touchdown_dcm_error(dcm_error, zmp_offset, omega, time_left) -> np.ndarray:
    """(†) of the module docstring: the DCM error at the touch-down, (R, 2) [m], with the ZMP
    held at its offset.

    Args:
        dcm_error: (R, 2) ``ξ − ξ_ref`` now [m].
        zmp_offset: (R, 2) the desired ZMP after the support-polygon clip, less the pattern's
            model ZMP [m].
        omega: (R,) ``√(g / z_c)`` [1/s].
        time_left: (R,) time until the touch-down [s], ≥ 0.
    """
    growth = np.exp(np.asarray(omega) * np.asarray(time_left))[:, None]
    return zmp_offset + (dcm_error - zmp_offset) * growth
