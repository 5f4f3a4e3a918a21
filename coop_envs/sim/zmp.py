"""The contact CoP a measured ZMP must equal (simulator ground truth), beside the ZMP from the
ankle F/T sensors of :mod:`coop_envs.walking.zmp`, re-exported here for the simulation layer.
"""

from __future__ import annotations

import mujoco
import numpy as np

from coop_envs.walking.zmp import ZmpEstimate, zmp_from_ankle_ft

__all__ = ["ZmpEstimate", "contact_cop", "zmp_from_ankle_ft"]


def contact_cop(model: mujoco.MjModel, data: mujoco.MjData, geoms) -> tuple[np.ndarray, float]:
    """Centre of pressure of the contact forces on ``geoms`` (e.g. both soles of a robot).

    Ground truth for tests and metrics (it reads the simulator, which a controller must not):
    ``p = Σ_i p_i f_zi / Σ_i f_zi`` over the contacts i involving one of ``geoms``, f_zi the
    vertical ({W}) force on the geom from ``mj_contactForce``.

    Returns:
        (cop (3,) in {W} [m], total vertical force [N]); cop is zero with no contact.
    """
    geoms = np.asarray(geoms, dtype=int)
    ncon = data.ncon
    if ncon == 0:
        return np.zeros(3), 0.0
    g1 = data.contact.geom1[:ncon]
    g2 = data.contact.geom2[:ncon]
    mine = np.flatnonzero(np.isin(g1, geoms) | np.isin(g2, geoms))
    if mine.size == 0:
        return np.zeros(3), 0.0
    wrench = np.zeros(6)
    fz = np.zeros(mine.size)
    for k, i in enumerate(mine):
        mujoco.mj_contactForce(model, data, int(i), wrench)
        frame = data.contact.frame[i].reshape(3, 3)  # rows: normal, tangent 1, tangent 2
        # the contact force acts on geom2 along +normal (normal points from geom1 to geom2)
        sign = 1.0 if np.isin(g2[i], geoms) else -1.0
        fz[k] = sign * (frame.T @ wrench[:3])[2]
    total = float(fz.sum())
    if total <= 0.0:
        return np.zeros(3), total
    return (fz[:, None] * data.contact.pos[mine]).sum(axis=0) / total, total
