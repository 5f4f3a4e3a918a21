"""ZMP from the ankle F/T sensors (as HRP-2 measures it): pure math on sensor values.

Per foot k, with the ground wrench ``[f; τ]`` on the foot at the ankle F/T frame (axes parallel
to the sole, origin at height d above it), the point on the sole plane about which the ground's
horizontal moment vanishes is, in the F/T frame,

    p_x = (−τ_y − f_x d) / f_z,    p_y = (τ_x − f_y d) / f_z,    p_z = −d          (1)

(from τ = p × f + τ_n ẑ). In {W}: ``p_k = r_k + R_k p``. Both feet combine weighted by their
normal forces, ``p = Σ_k f_zk p_k / Σ_k f_zk`` with f_zk the vertical ({W}) ground force. A
foot whose vertical force is below ``min_normal_force`` is in the air and contributes nothing;
with both feet in the air there is no ZMP: :attr:`ZmpEstimate.valid` is False and ``zmp`` is
zero (never NaN).

The one implementation for the walking controller (F/T frame poses from its own model) and for
the simulation's metrics (poses from the simulator, :mod:`coop_envs.sim.zmp`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from coop_envs._validation import ShapeError, as_array

__all__ = ["ZmpEstimate", "zmp_from_ankle_ft"]


class ZmpEstimate(NamedTuple):
    """ZMP of one robot (or of a batch, leading axes ``...``)."""

    zmp: np.ndarray  # (..., 3) in {W} [m]; zero where not valid
    valid: np.ndarray  # (...,) bool: at least one foot in contact
    foot_zmp: np.ndarray  # (..., 2, 3) per-foot CoP in {W}; zero for a foot in the air
    normal_force: np.ndarray  # (..., 2) vertical ground force per foot [N], clipped at 0
    in_contact: np.ndarray  # (..., 2) bool


def zmp_from_ankle_ft(
    ground_wrench, sensor_position, sensor_rotation, ft_height, min_normal_force: float = 5.0
) -> ZmpEstimate:
    """ZMP (1) from the ground wrenches at both ankle F/T sensors.

    Args:
        ground_wrench: (..., 2, 6) ``[f; τ]`` the ground exerts on each foot, at and in the F/T
            frame [N, N·m] (:attr:`SensorReading.ground_wrench`).
        sensor_position: (..., 2, 3) F/T frame origins in {W} [m] (from FK).
        sensor_rotation: (..., 2, 3, 3) F/T frame orientations in {W}.
        ft_height: d, F/T frame height above the sole [m]: scalar or (..., 2).
        min_normal_force: a foot with less vertical force [N] is in the air.
    """
    w = np.asarray(ground_wrench, dtype=float)
    if w.ndim < 2 or w.shape[-2:] != (2, 6):
        raise ShapeError(f"ground_wrench must have shape (..., 2, 6), got {w.shape}")
    lead = w.shape[:-2]
    r = as_array(sensor_position, (*lead, 2, 3), "sensor_position")
    rot = as_array(sensor_rotation, (*lead, 2, 3, 3), "sensor_rotation")
    d = np.broadcast_to(np.asarray(ft_height, dtype=float), (*lead, 2))
    if not min_normal_force > 0:
        raise ValueError(f"min_normal_force must be > 0 [N], got {min_normal_force}")
    f, tau = w[..., :3], w[..., 3:]
    f_world = np.einsum("...ij,...j->...i", rot, f)
    fz_world = f_world[..., 2]
    in_contact = fz_world >= min_normal_force
    # f_z in the sole frame; a foot tilted by more than 90° never counts as in contact
    fz_local = np.where(in_contact, f[..., 2], 1.0)
    p_local = np.stack(
        [(-tau[..., 1] - f[..., 0] * d) / fz_local, (tau[..., 0] - f[..., 1] * d) / fz_local, -d],
        axis=-1,
    )
    foot = r + np.einsum("...ij,...j->...i", rot, p_local)
    weight = np.where(in_contact, fz_world, 0.0)
    foot = np.where(in_contact[..., None], foot, 0.0)
    total = weight.sum(axis=-1)
    valid = total > 0
    zmp = np.einsum("...k,...ki->...i", weight, foot) / np.where(valid, total, 1.0)[..., None]
    return ZmpEstimate(
        zmp=zmp, valid=valid, foot_zmp=foot, normal_force=weight, in_contact=in_contact
    )
