"""Detecting a simulation that has gone unstable.

MuJoCo resets the state silently after some failures (e.g. a bad ``qacc``), so a loop that only
looks for NaN would carry on with a reset robot. Every loop that steps the physics (the
environments, the baselines) asks :func:`unstable_reason` after each control period.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["INSTABILITY_WARNINGS", "unstable_reason"]

INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)


_WARNING_INDEX = np.array([int(w) for w in INSTABILITY_WARNINGS])


def unstable_reason(data: mujoco.MjData) -> str | None:
    """Why the physics is no longer trustworthy, or None: NaN/inf in qpos or qacc, or a MuJoCo
    bad-qacc/qpos/qvel/ctrl warning."""
    if not (np.isfinite(data.qpos).all() and np.isfinite(data.qacc).all()):
        return "NaN or inf in qpos/qacc"
    if data.warning.number[_WARNING_INDEX].any():  # every period: one check for the four
        for warning in INSTABILITY_WARNINGS:
            if data.warning[warning].number > 0:
                return f"MuJoCo warning {warning.name}"
    return None
