"""Hybrid position/force control of p arms through virtual sticks, (6.81)–(6.88).

One control step, for an :class:`~coop_envs.cooperation.internal_basis.InternalWrenchBasis`::

    (δX^AI)_X = [object pose error (6.83); relative pose errors (6.84)]       # (6p,)
    (δX^AI)_F = K_F^AI ((F^AI)^des − [E; Q] F_O)                              # (6.85)
    (δX^AI)_hybrid = (E_6p − S)(δX^AI)_X + S (δX^AI)_F                        # (6.86)
    δX_O^ref = (Uᵀ)^{-1} (δX^AI)_hybrid                                       # (6.87)
    q_j^des = J_Oj^+ δX_Oj^ref + q_j                                           # (6.88)

The displacements obey virtual work, (6.81)–(6.82): ``δX^AI = Uᵀ δX_O`` with
``(F^AI)ᵀ δX^AI = F_Oᵀ δX_O``. Only the pure functions live here; the controller that runs
them in simulation belongs to ``coop_envs.controllers``.

Frames: the orientation error of (6.83)–(6.84) is the chapter's ``(ln Rᵀ R^des)^∨``, expressed
in the current body frame; pass ``world_frame=True`` to get it in {W} (``R`` times it), the frame
of world-frame Jacobians J_Oj.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array
from coop_envs.cooperation.internal_basis import InternalWrenchBasis
from coop_envs.spatial import pose_error, so3_exp_many, so3_log_many

__all__ = [
    "HybridPositionForceLaw",
    "SelectionError",
    "damped_pseudo_inverse",
    "force_displacement",
    "hybrid_displacement",
    "joint_update",
    "object_pose_error",
    "relative_pose_errors",
    "relative_poses",
    "selection_vector",
    "virtual_stick_references",
]


class SelectionError(ValueError):
    """A selection matrix S of (6.86) that is not diagonal with entries 0 or 1."""


def _diagonal(value, n: int, name: str) -> np.ndarray:
    """A diagonal given as (n,) or as an (n, n) diagonal matrix, returned as (n,)."""
    array = np.asarray(value, dtype=float)
    if array.shape == (n, n):
        off = array - np.diag(np.diag(array))
        if np.any(off != 0.0):
            raise ShapeError(f"{name} must be diagonal; pass its diagonal as shape ({n},)")
        array = np.diag(array).copy()
    return as_finite_array(array, (n,), name)


def object_pose_error(
    position, rotation, position_desired, rotation_desired, world_frame: bool = False
) -> np.ndarray:
    """The object's position error ``(δX^A)_X = [r^des − r; (ln Rᵀ R^des)^∨]``, (6.83), (6,).

    Args:
        position, rotation: r_O [m] (3,) and R_O (3, 3), the object's current pose in {W}.
        position_desired, rotation_desired: r_O^des, R_O^des.
        world_frame: return the angular part in {W} instead of the body frame.
    """
    error = pose_error(position, rotation, position_desired, rotation_desired)
    if world_frame:
        error[3:] = np.asarray(rotation, dtype=float) @ error[3:]
    return error


def relative_poses(
    basis: InternalWrenchBasis, tip_positions, tip_rotations, reference_rotation
) -> tuple[np.ndarray, np.ndarray]:
    """The relative poses ``(r_Ol, R_Ol)`` along each internal wrench, used by (6.84).

    The relative displacement of (6.82) is ``δX^I = Vᵀ δX_O``; this is its finite counterpart:
    ``r_Ol = Σ_j V_jlᵀ r_Oj`` for the positions, and for the orientations the world-frame
    deviations ``φ_j = (ln R_Oj R_refᵀ)^∨`` of the stick tips from ``R_ref`` combined the same
    way, ``R_Ol = exp(Σ_j V_jlᵀ φ_j)``. With the firm grasp all tips coincide with the object
    (6.37) and every relative pose is (r, E_3) for a constant r; its derivative with respect to
    the tip displacements is Vᵀ.

    Args:
        basis: the internal-wrench basis.
        tip_positions: r_Oj, the virtual-stick tips in {W} [m], (p, 3).
        tip_rotations: R_Oj, (p, 3, 3).
        reference_rotation: R_ref, usually the measured object orientation R_O, (3, 3).

    Returns:
        ``(r_rel, R_rel)`` of shapes (p − 1, 3) and (p − 1, 3, 3).
    """
    p = basis.p
    positions = as_finite_array(tip_positions, (p, 3), "tip_positions")
    rotations = as_finite_array(tip_rotations, (p, 3, 3), "tip_rotations")
    reference = as_finite_array(reference_rotation, (3, 3), "reference_rotation")
    v = basis.V.reshape(p, 6, p - 1, 6)
    deviations = so3_log_many(rotations @ reference.T)  # (p, 3)
    r_rel = np.einsum("jalb,ja->lb", v[:, :3, :, :3], positions)
    phi_rel = np.einsum("jalb,ja->lb", v[:, 3:, :, 3:], deviations)
    return r_rel, so3_exp_many(phi_rel)


def relative_pose_errors(
    positions, rotations, positions_desired, rotations_desired, world_frame: bool = False
) -> np.ndarray:
    """The relative position errors ``(δX^I_l)_X`` of (6.84), stacked, (6(p − 1),).

    Args:
        positions, rotations: the relative poses r_Ol (p − 1, 3) [m] and R_Ol (p − 1, 3, 3),
            e.g. from :func:`relative_poses`.
        positions_desired, rotations_desired: their desired values, same shapes. Zero error
            keeps the kinematic constraint, so the corresponding internal wrench goes to zero.
        world_frame: return the angular parts in {W} instead of the relative frames.
    """
    r = as_finite_array(positions, (None, 3), "positions")
    m = r.shape[0]
    rot = as_finite_array(rotations, (m, 3, 3), "rotations")
    r_des = as_finite_array(positions_desired, (m, 3), "positions_desired")
    rot_des = as_finite_array(rotations_desired, (m, 3, 3), "rotations_desired")
    errors = np.concatenate(
        [r_des - r, so3_log_many(np.einsum("kba,kbc->kac", rot, rot_des))], axis=1
    )  # (m, 6), the rows of (6.84), as spatial.pose_error computes them
    if world_frame:
        errors[:, 3:] = np.einsum("kab,kb->ka", rot, errors[:, 3:])
    return errors.reshape(-1)


def force_displacement(gains, wrench_ai_desired, wrench_ai) -> np.ndarray:
    """``(δX^AI)_F = K_F^AI ((F^AI)^des − F^AI)``, the position-based force law (6.85).

    Args:
        gains: the diagonal of K_F^AI (n,) or the diagonal matrix (n, n), each ≥ 0 [m/N for
            force rows, rad/(N·m) for moment rows].
        wrench_ai_desired, wrench_ai: ``[F^A; F^I]`` desired and measured, (n,) or (..., n).
    """
    measured = np.asarray(wrench_ai, dtype=float)
    if measured.ndim == 0:
        raise ShapeError(f"wrench_ai must have shape (n,) or (..., n), got {measured.shape}")
    n = measured.shape[-1]
    k = _diagonal(gains, n, "gains")
    if np.any(k < 0.0):
        raise ValueError(f"gains must be ≥ 0, got min {k.min():.6g}")
    desired = np.asarray(wrench_ai_desired, dtype=float)
    if desired.shape[-1:] != (n,):
        raise ShapeError(f"wrench_ai_desired must end in ({n},), got {desired.shape}")
    return k * (desired - measured)


def selection_vector(selection, n: int) -> np.ndarray:
    """The diagonal of the selection matrix S of (6.86), (n,), checked to hold only 0 and 1.

    Raises:
        ShapeError: not (n,) or an (n, n) diagonal matrix.
        SelectionError: an entry is neither 0 nor 1.
    """
    s = _diagonal(selection, n, "selection")
    bad = np.flatnonzero((s != 0.0) & (s != 1.0))
    if bad.size:
        raise SelectionError(
            f"selection entries must be 0 (position control) or 1 (force control), "
            f"got selection[{bad[0]}] = {s[bad[0]]:.6g}"
        )
    return s


def hybrid_displacement(selection, displacement_position, displacement_force) -> np.ndarray:
    """``(δX^AI)_hybrid = (E − S)(δX^AI)_X + S (δX^AI)_F``, (6.86).

    Args:
        selection: diagonal of S (n,) or S (n, n); 1 selects force control.
        displacement_position: (δX^AI)_X, (n,), from (6.83)–(6.84).
        displacement_force: (δX^AI)_F, (n,), from (6.85).
    """
    x = as_finite_array(displacement_position, (None,), "displacement_position")
    n = x.shape[0]
    f = as_finite_array(displacement_force, (n,), "displacement_force")
    s = selection_vector(selection, n)
    return x + s * (f - x)


def virtual_stick_references(basis: InternalWrenchBasis, displacement_hybrid) -> np.ndarray:
    """``δX_O^ref = (Uᵀ)^{-1} (δX^AI)_hybrid``, (6.87): the virtual-stick-tip references (p, 6)."""
    hybrid = as_finite_array(displacement_hybrid, (6 * basis.p,), "displacement_hybrid")
    return (basis.stick_matrix @ hybrid).reshape(basis.p, 6)


def damped_pseudo_inverse(jacobian, damping: float) -> np.ndarray:
    """The damped least-squares inverse ``Jᵀ (J Jᵀ + λ² E)^{-1}`` of J (m, n), shape (n, m).

    ``λ`` (``damping``, in the units of J's entries, e.g. m/rad) trades accuracy for bounded
    joint steps near singularities: it is the Moore–Penrose inverse J^+ for λ = 0 and full row
    rank, and the step ``J^# δX`` never exceeds ``‖δX‖ / (2λ)``.
    """
    j = as_finite_array(jacobian, (None, None), "jacobian")
    if not np.isfinite(damping) or damping < 0.0:
        raise ValueError(f"damping must be a finite number ≥ 0, got {damping!r}")
    if damping == 0.0:
        return np.linalg.pinv(j)
    gram = j @ j.T + damping**2 * np.eye(j.shape[0])
    return np.linalg.solve(gram, j).T


def joint_update(jacobian, displacement, joint_positions, damping: float = 1e-3) -> np.ndarray:
    """``q^des = J_Oj^+ δX_Oj^ref + q``, (6.88), with the damped inverse of
    :func:`damped_pseudo_inverse`.

    Args:
        jacobian: J_Oj (6, n), mapping δq to the stick-tip displacement δX_Oj (6.37).
        displacement: δX_Oj^ref (6,), from (6.87).
        joint_positions: q_j (n,) [rad].
        damping: λ of the damped inverse (default 1e-3).
    """
    j = as_finite_array(jacobian, (None, None), "jacobian")
    dx = as_finite_array(displacement, (j.shape[0],), "displacement")
    q = as_finite_array(joint_positions, (j.shape[1],), "joint_positions")
    return q + damped_pseudo_inverse(j, damping) @ dx


@dataclass(frozen=True, eq=False)
class HybridPositionForceLaw:
    """(6.85)–(6.87) for one basis, with the gains and the selection fixed at construction.

    Attributes:
        basis: the internal-wrench basis (p arms).
        force_gains: diagonal of K_F^AI (6p,), ≥ 0.
        selection: diagonal of S (6p,), 1 where a component is force controlled.
    """

    basis: InternalWrenchBasis
    force_gains: np.ndarray
    selection: np.ndarray
    _force_map: np.ndarray = field(init=False, repr=False)
    _position_map: np.ndarray = field(init=False, repr=False)
    _offset_map: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        n = 6 * self.basis.p
        gains = _diagonal(self.force_gains, n, "force_gains")
        if np.any(gains < 0.0):
            raise ValueError(f"force_gains must be ≥ 0, got min {gains.min():.6g}")
        s = selection_vector(self.selection, n)
        stick = self.basis.stick_matrix  # (6p, 6p)
        # δX_O^ref = stick ((1 − s) δX_X + s k (F_des − [E; Q] F_O)), folded into three maps.
        force_map = -(stick * (s * gains)) @ self.basis.split_matrix
        offset_map = stick * (s * gains)
        position_map = stick * (1.0 - s)
        for name, value in (
            ("force_gains", gains),
            ("selection", s),
            ("_force_map", force_map),
            ("_position_map", position_map),
            ("_offset_map", offset_map),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def stick_references(self, displacement_position, wrench_arms, wrench_ai_desired):
        """δX_O^ref (p, 6) from the position errors (6.83)–(6.84) (6p,), the measured arm
        wrenches F_O (6p,) and the desired ``[F^A; F^I]`` (6p,), (6.85)–(6.87)."""
        n = 6 * self.basis.p
        x = as_finite_array(displacement_position, (n,), "displacement_position")
        f = as_finite_array(wrench_arms, (n,), "wrench_arms")
        f_des = as_finite_array(wrench_ai_desired, (n,), "wrench_ai_desired")
        ref = self._position_map @ x + self._force_map @ f + self._offset_map @ f_des
        return ref.reshape(self.basis.p, 6)

    @property
    def wrench_jacobian(self) -> np.ndarray:
        """∂ vec(δX_O^ref) / ∂F_O = −(Uᵀ)^{-1} S K [E; Q], (6p, 6p) [m/N, rad/(N·m)]."""
        return self._force_map
