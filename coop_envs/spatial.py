"""Rigid-body spatial algebra: SO(3) exp/log, 6D small displacements, twist and wrench transforms.

Conventions (``docs/design.md``): a twist is ``V = [v; ω]`` and a wrench ``F = [f; m]`` (linear part
first), a small displacement is ``δX = [δr; δφ]``; all quantities are SI.

Equations from the reference chapter:

* (6.34) the vee operator, inverse of :func:`skew`;
* (6.33), (6.35) the SO(3) logarithm ``δφ = (ln δR)^∨`` with ``|δφ| = atan2(‖t‖, tr δR − 1)``;
* (6.31), (6.32), (6.36) the small displacement between two poses, rotation in {W};
* (6.83) the pose error with the rotation error in the current body frame;
* (6.2) the twist transform (partial grasp matrix) and (6.38) its transpose, the wrench transform.
"""

from __future__ import annotations

import numpy as np

from coop_envs._validation import ShapeError, as_array, as_finite_array

__all__ = [
    "GRAVITY",
    "InvalidRotationError",
    "check_rotation",
    "cross3",
    "pose_error",
    "skew",
    "small_displacement",
    "so3_exp",
    "so3_exp_many",
    "so3_log",
    "so3_log_many",
    "twist_transform",
    "vee",
    "wrench_transform",
    "wrenches_to_point",
]

GRAVITY = 9.81
"""Standard gravity used by every model and controller of the project [m/s²] (MuJoCo's
``opt.gravity`` is ``(0, 0, −GRAVITY)``)."""

# Below this angle [rad] the trigonometric ratios of exp/log switch to Taylor series; the
# series used are exact to float64 round-off there.
_SMALL_ANGLE = 1e-4
# Beyond π − this angle [rad] the log recovers the axis from the symmetric part of R, where
# the antisymmetric part t = 2 sin θ n carries too few significant digits.
_NEAR_PI = 1e-3
# Tolerance of ‖RᵀR − I‖ and |det R − 1| accepted as a rotation.
_ROTATION_TOLERANCE = 1e-6


_EYE3 = np.eye(3)


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` over the last axis (size 3) of float arrays that broadcast, unchecked (for the
    per-period hot paths; public functions validate before calling it).

    The same floating-point operations as ``np.cross`` (hence bit-identical results), without
    its axis handling, which costs ≈ 10× more on (3,) or (p, 3) arrays.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    if a.ndim == 1 and b.ndim == 1:
        return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


class InvalidRotationError(ValueError):
    """A matrix given as a rotation is not orthonormal with determinant +1."""


def check_rotation(rotation, name: str = "rotation") -> np.ndarray:
    """Return ``rotation`` as a (3, 3) array after checking that it lies in SO(3).

    Raises:
        ShapeError: the input is not (3, 3).
        InvalidRotationError: ``RᵀR`` differs from the identity or ``det R`` from +1 by more
            than 1e-6.
    """
    matrix = as_finite_array(rotation, (3, 3), name)
    orthogonality = np.abs(matrix.T @ matrix - _EYE3).max()
    determinant = cross3(matrix[0], matrix[1]) @ matrix[2]  # np.linalg.det costs 5× more
    if orthogonality > _ROTATION_TOLERANCE or abs(determinant - 1.0) > _ROTATION_TOLERANCE:
        raise InvalidRotationError(
            f"{name} is not a rotation matrix: max|RᵀR − I| = {orthogonality:.3g}, "
            f"det R = {determinant:.6g}; expected an orthonormal matrix with det R = +1"
        )
    return matrix


def skew(vector) -> np.ndarray:
    """The cross-product matrix ``[v×]`` with ``[v×] w = v × w``; inverse of :func:`vee`, (6.34)."""
    x, y, z = as_finite_array(vector, (3,), "vector")
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def vee(matrix) -> np.ndarray:
    """Extract ``v`` from a skew-symmetric ``[v×]``, (6.34).

    Raises:
        ShapeError: the input is not (3, 3).
        ValueError: the input is not skew-symmetric (to 1e-9 of its largest entry).
    """
    m = as_finite_array(matrix, (3, 3), "matrix")
    scale = max(1.0, float(np.abs(m).max()))
    if np.abs(m + m.T).max() > 1e-9 * scale:
        raise ValueError("matrix must be skew-symmetric (M = −Mᵀ) to apply the vee operator")
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def so3_exp(rotation_vector) -> np.ndarray:
    """The rotation ``exp([φ×])`` of the rotation vector ``φ`` [rad] (Rodrigues' formula).

    Inverse of :func:`so3_log` for ``‖φ‖ < π``. Below 1e-4 rad the ratios sin θ/θ and
    (1 − cos θ)/θ² use their Taylor series, so the result stays orthonormal to round-off.
    """
    phi = as_finite_array(rotation_vector, (3,), "rotation_vector")
    theta_sq = float(phi @ phi)
    theta = np.sqrt(theta_sq)
    if theta < _SMALL_ANGLE:
        a = 1.0 - theta_sq / 6.0
        b = 0.5 - theta_sq / 24.0
    else:
        a = np.sin(theta) / theta
        b = (1.0 - np.cos(theta)) / theta_sq
    k = skew(phi)
    return np.eye(3) + a * k + b * (k @ k)


def so3_log(rotation) -> np.ndarray:
    """The rotation vector ``δφ = (ln R)^∨`` of a rotation matrix, (6.33)–(6.35).

    The chapter's formula ``δφ = atan2(‖t‖, r11 + r22 + r33 − 1) t / ‖t‖`` with
    ``t = (r32 − r23, r13 − r31, r21 − r12)`` is used where it is well conditioned. Two limits
    are handled so the result is exact there too:

    * near the identity ``t/‖t‖`` is 0/0; ``δφ = t θ / (2 sin θ)`` with the series of
      θ/sin θ is used instead (exactly 0 at R = I, as (6.35) prescribes);
    * near θ = π, ``t = 2 sin θ n`` vanishes; the axis is taken from the symmetric part
      ``(R + Rᵀ)/2 − cos θ I = (1 − cos θ) n nᵀ`` and its sign from t. At θ = π exactly both
      ``±π n`` are logarithms; the one returned has its largest component positive.

    The result has norm in [0, π].

    Raises:
        InvalidRotationError: the input is not a rotation matrix.
    """
    r = check_rotation(rotation)
    t = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    norm_t = float(np.linalg.norm(t))
    cos_theta = float(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))
    theta = float(np.arctan2(norm_t, np.trace(r) - 1.0))
    if theta < _SMALL_ANGLE:
        # θ / (2 sin θ) = 1/2 + θ²/12 + O(θ⁴)
        return t * (0.5 + theta * theta / 12.0)
    if theta < np.pi - _NEAR_PI:
        return theta * t / norm_t
    outer = (r + r.T) / 2.0 - cos_theta * np.eye(3)  # (1 − cos θ) n nᵀ
    column = int(np.argmax(np.diag(outer)))
    axis = outer[:, column] / np.sqrt(outer[column, column])
    if norm_t > 0.0:
        if axis @ t < 0.0:
            axis = -axis
    elif axis[np.argmax(np.abs(axis))] < 0.0:
        axis = -axis
    axis /= np.linalg.norm(axis)
    return theta * axis


def so3_exp_many(rotation_vectors) -> np.ndarray:
    """Vectorised :func:`so3_exp`: (n, 3) rotation vectors [rad] to (n, 3, 3) rotations.

    For hot paths: the inputs are only shape-checked, not checked for finiteness.
    """
    phi = np.asarray(rotation_vectors, dtype=float)
    if phi.ndim != 2 or phi.shape[1] != 3:
        raise ShapeError(f"rotation_vectors must have shape (n, 3), got {phi.shape}")
    theta_sq = np.einsum("ni,ni->n", phi, phi)
    theta = np.sqrt(theta_sq)
    small = theta < _SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta_sq / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta_sq / 24.0, (1.0 - np.cos(safe)) / (safe * safe))
    k = np.zeros((phi.shape[0], 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -phi[:, 2], phi[:, 1], -phi[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = phi[:, 2], -phi[:, 1], phi[:, 0]
    return np.eye(3) + a[:, None, None] * k + b[:, None, None] * (k @ k)


def so3_log_many(rotations) -> np.ndarray:
    """Vectorised :func:`so3_log`: (n, 3, 3) rotations to (n, 3) rotation vectors [rad].

    Same branches and limits as :func:`so3_log`. For hot paths: the inputs are only
    shape-checked, not checked to be rotations.
    """
    r = np.asarray(rotations, dtype=float)
    if r.ndim != 3 or r.shape[1:] != (3, 3):
        raise ShapeError(f"rotations must have shape (n, 3, 3), got {r.shape}")
    t = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    norm_t = np.linalg.norm(t, axis=1)
    trace_minus_one = np.trace(r, axis1=1, axis2=2) - 1.0
    theta = np.arctan2(norm_t, trace_minus_one)
    small = theta < _SMALL_ANGLE
    regular = ~small & (theta < np.pi - _NEAR_PI)
    if regular.all():  # the usual case, without the masked copies (the same operations)
        return theta[:, None] * t / norm_t[:, None]
    result = np.empty_like(t)
    result[small] = t[small] * (0.5 + theta[small, None] ** 2 / 12.0)
    result[regular] = theta[regular, None] * t[regular] / norm_t[regular, None]
    for i in np.flatnonzero(~small & ~regular):  # rare: within 1e-3 rad of π
        result[i] = so3_log(r[i])
    return result


def small_displacement(position, rotation, position_new, rotation_new) -> np.ndarray:
    """The 6D small displacement ``δX = [δr; δφ]`` from pose (r, R) to (r', R'), (6.31)–(6.36).

    ``δr = r' − r`` and ``δφ = (ln R' Rᵀ)^∨``: both expressed in {W}, the frame of the poses.
    """
    r = as_finite_array(position, (3,), "position")
    r_new = as_finite_array(position_new, (3,), "position_new")
    rot = check_rotation(rotation, "rotation")
    rot_new = check_rotation(rotation_new, "rotation_new")
    return np.concatenate([r_new - r, so3_log(rot_new @ rot.T)])


def pose_error(position, rotation, position_desired, rotation_desired) -> np.ndarray:
    """The position/orientation error of (6.83), (6.84) and (6.89).

    ``[r_des − r; (ln Rᵀ R_des)^∨]``: the position part is in the frame of the poses, the
    orientation part in the current body frame {R}. It equals ``Rᵀ`` applied to the angular part
    of :func:`small_displacement`, since ``Rᵀ R_des = Rᵀ (R_des Rᵀ) R``.
    """
    r = as_finite_array(position, (3,), "position")
    r_des = as_finite_array(position_desired, (3,), "position_desired")
    rot = check_rotation(rotation, "rotation")
    rot_des = check_rotation(rotation_desired, "rotation_desired")
    return np.concatenate([r_des - r, so3_log(rot.T @ rot_des)])


def twist_transform(rotation, offset) -> np.ndarray:
    """The twist transform of (6.2), the partial grasp matrix ``^{D}X``.

    Maps the twist ``V_O = [v_O; ω_O]`` of a body at point O, in {W}, to the twist of the same
    body at point D = O + ``offset``, expressed in frame {D} of orientation ``rotation``::

        X = [[Rᵀ, −Rᵀ [r×]],
             [0,   Rᵀ     ]]          # (6, 6)

    Args:
        rotation: R_D, the orientation of {D} in {W}, (3, 3).
        offset: r, the vector from O to D in {W} [m], (3,).
    """
    rot_t = check_rotation(rotation).T
    r = as_finite_array(offset, (3,), "offset")
    x = np.zeros((6, 6))
    x[:3, :3] = rot_t
    x[:3, 3:] = -rot_t @ skew(r)
    x[3:, 3:] = rot_t
    return x


def wrench_transform(rotation, offset) -> np.ndarray:
    """The wrench transform of (6.38), ``^{O}X_Hᵀ``: the transpose of :func:`twist_transform`.

    Maps a wrench ``[f; m]`` applied at point H and expressed in frame {H} of orientation
    ``rotation`` to the equivalent wrench at O = H − ``offset`` in {W}::

        Xᵀ = [[R,       0],
              [[r×] R,  R]]           # (6, 6);  f_O = R f,  m_O = R m + r × R f

    Args:
        rotation: R_H, the orientation of {H} in {W}, (3, 3).
        offset: r, the vector from O to H in {W} [m], (3,).
    """
    return twist_transform(rotation, offset).T


def wrenches_to_point(rotations, offsets, wrenches) -> np.ndarray:
    """Vectorised (6.38) for p wrenches at once: each row mapped from its frame to O in {W}.

    Args:
        rotations: (p, 3, 3), the orientation of each application frame in {W}; not re-checked
            for orthonormality (this runs every control step; callers pass rotations from FK).
        offsets: (p, 3), the vector from O to each application point in {W} [m].
        wrenches: (p, 6), each ``[f; m]`` in its own frame [N, N·m].

    Returns:
        (p, 6) wrenches at O in {W}.
    """
    rot = np.asarray(rotations, dtype=float)
    if rot.ndim != 3 or rot.shape[1:] != (3, 3):
        raise ShapeError(f"rotations must have shape (p, 3, 3), got {rot.shape}")
    p = rot.shape[0]
    r = as_array(offsets, (p, 3), "offsets")
    w = as_array(wrenches, (p, 6), "wrenches")
    force_world = np.einsum("pij,pj->pi", rot, w[:, :3])
    moment_world = np.einsum("pij,pj->pi", rot, w[:, 3:]) + cross3(r, force_world)
    return np.concatenate([force_world, moment_world], axis=1)
