"""When a carrying episode ends, and why (``infos[agent]["termination_reason"]``).

Termination, checked after every control period, in this order:

* ``"unstable: <why>"``: NaN/inf in qpos/qacc or a MuJoCo bad-qacc/qpos/qvel/ctrl warning
  (:func:`coop_envs.sim.stability.unstable_reason`), a non-finite measurement or reward;
* ``"fall: humanoid_<i>[, …]"``: a robot met the :class:`~coop_envs.metrics.FallCriterion`;
* ``"grasp_overload"``: some measured internal force ‖f^I‖ exceeds ``max_internal_force``, or
  (``carry_v2`` only) some measured internal moment ‖m^I‖ exceeds ``max_internal_moment``: the
  three moment actions set m^I,des, so a torn grasp can come from the moments as well.

Truncation at ``max_cycles`` decision steps is not a termination (its reason is None).
"""

from __future__ import annotations

import numpy as np

__all__ = ["episode_end", "episode_ends", "termination_reason"]


def termination_reason(
    record, max_internal_force: float, max_internal_moment: float | None = None
) -> str | None:
    """The reason the episode ends after this :class:`~coop_envs.envs.core.PeriodRecord`, or
    None. ``max_internal_moment`` None: the moments are not checked (``carry_v1``)."""
    if record.unstable is not None:
        return f"unstable: {record.unstable}"
    if not (np.all(np.isfinite(record.internal)) and np.all(np.isfinite(record.soles))):
        return "unstable: non-finite measurement"
    if record.fell.any():
        return "fall: " + ", ".join(f"humanoid_{i}" for i in np.flatnonzero(record.fell))
    wrenches = record.internal.reshape(-1, 6)
    force = np.linalg.norm(wrenches[:, :3], axis=1)
    if np.any(force > max_internal_force):
        return "grasp_overload"
    if max_internal_moment is not None:
        moment = np.linalg.norm(wrenches[:, 3:], axis=1)
        if np.any(moment > max_internal_moment):
            return "grasp_overload"
    return None


def episode_end(record, config) -> str | None:
    """:func:`termination_reason` with the limits of ``config``
    (:class:`~coop_envs.envs.config.EnvConfig`) for its version."""
    moment = config.max_internal_moment if config.version >= 2 else None
    return termination_reason(record, config.max_internal_force, moment)


def episode_ends(records, config) -> list[str | None]:
    """:func:`episode_end` of many records of one configuration (the teams of a batch after a
    period), in their order. The stable records are checked in one array pass; the reason is
    built by :func:`episode_end` only for a record that the pass flags (or that is
    unstable), so the result is the same as one :func:`episode_end` per record."""
    out: list[str | None] = [None] * len(records)
    stable = []
    for i, record in enumerate(records):
        if record.unstable is None:
            stable.append(i)
        else:
            out[i] = episode_end(record, config)
    if not stable:
        return out
    internal = np.array([records[i].internal for i in stable])  # (k, 6L)
    soles = np.array([records[i].soles for i in stable]).reshape(len(stable), -1)
    fell = np.array([records[i].fell for i in stable])  # (k, n)
    wrenches = internal.reshape(len(stable), -1, 6)
    flagged = (
        ~np.isfinite(internal).all(axis=1)
        | ~np.isfinite(soles).all(axis=1)
        | fell.any(axis=1)
        | (np.linalg.norm(wrenches[..., :3], axis=2) > config.max_internal_force).any(axis=1)
    )
    if config.version >= 2:
        moment = np.linalg.norm(wrenches[..., 3:], axis=2)
        flagged |= (moment > config.max_internal_moment).any(axis=1)
    for j in np.flatnonzero(flagged).tolist():
        out[stable[j]] = episode_end(records[stable[j]], config)
    return out
