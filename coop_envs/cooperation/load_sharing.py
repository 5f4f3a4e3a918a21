"""Multi-arm statics: the sum matrix, load sharing and the null-space projector, (6.40)–(6.49).

p arms grasp one object firmly; arm j applies the wrench ``F_Oj = [f; m]`` at the object's
origin O in {W}. The applied (resultant) wrench is their sum, (6.40)::

    F^A = E_{6×6p} F_O,   E_{6×6p} = [E_6 … E_6],   F_O = [F_O1; …; F_Op]   # (6,), (6, 6p), (6p,)

and every solution of (6.40) is, (6.41)::

    F_O = E^# F^A + N F^a,   N = E_6p − E^# E_{6×6p}

with E^# a generalised inverse. (6.48) gives the family of generalised inverses
``E^# = [λ_1 E_6; …; λ_p E_6]`` with load-sharing coefficients ``λ_j ≥ 0``, ``Σ λ_j = 1``
(the chapter writes ``λ_1 = 1 − Σ_{j≥2} λ_j``); ``λ_j = 1/p`` is the pseudo-inverse.
"""

from __future__ import annotations

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array

__all__ = [
    "LoadSharingError",
    "check_arm_count",
    "check_weights",
    "distribute_wrench",
    "load_sharing_inverse",
    "null_space_projector",
    "sum_matrix",
]

# Tolerance on |Σ λ_j − 1| accepted for load-sharing coefficients.
_WEIGHT_SUM_TOLERANCE = 1e-9


class LoadSharingError(ValueError):
    """Load-sharing coefficients that are negative or do not sum to one, (6.48)."""


def check_arm_count(p, minimum: int = 1) -> int:
    """``p`` as an int after checking that it is a number of arms ≥ ``minimum``."""
    if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < minimum:
        raise ValueError(f"p (the number of arms) must be an integer ≥ {minimum}, got {p!r}")
    return int(p)


def sum_matrix(p: int) -> np.ndarray:
    """The sum matrix ``E_{6×6p} = [E_6 … E_6]`` of (6.40), shape (6, 6p).

    Raises:
        ValueError: ``p`` is not an integer ≥ 1.
    """
    p = check_arm_count(p)
    return np.tile(np.eye(6), (1, p))  # (6, 6p)


def check_weights(weights) -> np.ndarray:
    """Return the load-sharing coefficients ``λ`` of (6.48) as a (p,) array after validation.

    Raises:
        ShapeError: ``weights`` is not a non-empty 1-D sequence.
        LoadSharingError: a coefficient is negative or their sum differs from 1 by more than 1e-9.
    """
    lam = np.asarray(weights, dtype=float)
    if lam.ndim != 1 or lam.size == 0:
        raise ShapeError(f"weights must have shape (p,) with p ≥ 1, got {lam.shape}")
    lam = as_finite_array(lam, (None,), "weights")
    negative = np.flatnonzero(lam < 0.0)
    if negative.size:
        j = int(negative[0])
        raise LoadSharingError(
            f"load-sharing coefficients must be ≥ 0 (6.48), got weights[{j}] = {lam[j]:.6g}"
        )
    total = float(lam.sum())
    if abs(total - 1.0) > _WEIGHT_SUM_TOLERANCE:
        raise LoadSharingError(
            f"load-sharing coefficients must sum to 1 (6.48), got sum = {total:.6g}; "
            "divide the weights by their sum"
        )
    return lam


def load_sharing_inverse(weights) -> np.ndarray:
    """The generalised inverse ``E^# = [λ_1 E_6; …; λ_p E_6]`` of (6.48), shape (6p, 6).

    It satisfies ``E E^# = E_6`` and hence ``E E^# E = E``. Equal weights ``1/p`` give the
    Moore–Penrose pseudo-inverse ``E^+ = (1/p) [E_6; …; E_6]`` of (6.45).

    Args:
        weights: λ_j, the share of the applied wrench carried by arm j, (p,); each ≥ 0, summing
            to 1.

    Raises:
        ShapeError, LoadSharingError: see :func:`check_weights`.
    """
    lam = check_weights(weights)
    return np.kron(lam[:, None], np.eye(6))  # (6p, 6)


def null_space_projector(weights) -> np.ndarray:
    """The projector ``N = E_6p − E^# E_{6×6p}`` onto the null space of E, (6.41), (6p, 6p).

    ``E N = 0`` and ``N² = N``; with equal weights N is the orthogonal projector of (6.45).
    """
    sharing = load_sharing_inverse(weights)  # (6p, 6)
    p = sharing.shape[0] // 6
    return np.eye(6 * p) - sharing @ sum_matrix(p)


def distribute_wrench(wrench_applied, weights, wrench_arbitrary=None) -> np.ndarray:
    """Arm wrenches realising the applied wrench: ``F_O = E^# F^A + N F^a``, (6.41), (6.49).

    Args:
        wrench_applied: F^A = [f; m] at O in {W} [N, N·m], (6,).
        weights: load-sharing coefficients λ, (p,).
        wrench_arbitrary: F^a, any stacked wrench (6p,); its null-space part adds internal
            wrenches without changing F^A. ``None`` means zero.

    Returns:
        F_O = [F_O1; …; F_Op], (6p,); ``E_{6×6p} F_O = F^A`` exactly up to round-off.
    """
    sharing = load_sharing_inverse(weights)  # (6p, 6)
    p = sharing.shape[0] // 6
    wrench = sharing @ as_finite_array(wrench_applied, (6,), "wrench_applied")
    if wrench_arbitrary is not None:
        arbitrary = as_finite_array(wrench_arbitrary, (6 * p,), "wrench_arbitrary")
        # N F^a = F^a − E^# (E F^a), without forming the (6p, 6p) projector.
        wrench = wrench + arbitrary - sharing @ arbitrary.reshape(p, 6).sum(axis=0)
    return wrench
