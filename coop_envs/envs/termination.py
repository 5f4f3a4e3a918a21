"""When a carrying episode ends, and why (``infos[agent]["termination_reason"]``).

Termination, checked after every control period, in this order:

* ``"unstable: <why>"``: NaN/inf in qpos/qacc or a MuJoCo bad-qacc/qpos/qvel/ctrl warning
  (:func:`coop_envs.sim.stability.unstable_reason`), a non-finite measurement or reward;
* ``"fall: humanoid_<i>[, …]"``: a robot met the :class:`~coop_envs.metrics.FallCriterion`;
* ``"grasp_overload"``: some measured internal force ‖f^I‖ exceeds ``max_internal_force``.

Truncation at ``max_cycles`` decision steps is not a termination (its reason is None).
"""

from __future__ import annotations

import numpy as np

__all__ = ["termination_reason"]


def termination_reason(record, max_internal_force: float) -> str | None:
    """The reason the episode ends after this :class:`~coop_envs.envs.core.PeriodRecord`, or
    None."""
    if record.unstable is not None:
        return f"unstable: {record.unstable}"
    if not (np.all(np.isfinite(record.internal)) and np.all(np.isfinite(record.soles))):
        return "unstable: non-finite measurement"
    if record.fell.any():
        return "fall: " + ", ".join(f"humanoid_{i}" for i in np.flatnonzero(record.fell))
    force = np.linalg.norm(record.internal.reshape(-1, 6)[:, :3], axis=1)
    if np.any(force > max_internal_force):
        return "grasp_overload"
    return None
