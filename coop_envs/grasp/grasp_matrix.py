"""Grasp matrix, hand Jacobian and the net object wrench, (6.1)–(6.12).

With p contacts, c = Σ c_k transmitted components and the object twist ``V_O = [v_O; ω_O]`` at
O_O in {W}:

* (6.1), (6.2): the object's twist at contact k in {D_k} is ``^{Dk}X V_O`` (partial grasp
  matrix, :func:`coop_envs.spatial.twist_transform`);
* (6.9): ``Gᵀ = B_cᵀ X`` (c, 6) and the hand Jacobian ``J = B_cᵀ blockdiag(^{Dk}J)`` (c, n_θ),
  so the contact constraint (6.8) reads ``Gᵀ V_O = J θ̇`` (6.10);
* (6.11), (6.12): power balance gives the net object wrench at O_O in {W},
  ``F_O = G λ`` with λ the stacked transmitted contact components ``B_cᵀ F_C``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array
from coop_envs.grasp.contacts import Contact
from coop_envs.spatial import check_rotation, twist_transform

__all__ = [
    "check_contacts",
    "contact_frame_jacobian",
    "grasp_matrix",
    "hand_jacobian",
    "object_wrench",
    "partial_grasp_matrix",
]


def partial_grasp_matrix(rotation, position) -> np.ndarray:
    """``^{Dk}X`` of (6.2), (6, 6): maps ``V_O`` (at O_O, {W}) to the object twist at D_k in {D_k}.

    Args:
        rotation: ``R_Dk``, (3, 3).
        position: ``r_Dk``, from O_O to the contact, in {W} [m], (3,).
    """
    return twist_transform(rotation, position)


def grasp_matrix(contacts: Sequence[Contact]) -> np.ndarray:
    """The grasp matrix G of (6.9), (6, c), from ``Gᵀ = B_cᵀ X``.

    Column block k holds contact k's transmitted components in the order of its ``B_c``
    columns: (f_x, f_y, f_z) for point contacts with friction, then m_z for soft fingers,
    f_z alone for frictionless ones, the full ``[f; m]`` for firm ones. The block equals the
    rows ``wrench_rows`` of ``^{Dk}Xᵀ`` = (6.38): a wrench component at D_k in {D_k} mapped to
    O_O in {W}.
    """
    contacts = check_contacts(contacts)
    blocks = [
        partial_grasp_matrix(k.rotation, k.position)[list(k.model.wrench_rows)] for k in contacts
    ]
    return np.vstack(blocks).T  # (6, c)


def contact_frame_jacobian(rotation, jacobian_world) -> np.ndarray:
    """Express a fingertip Jacobian in {D_k}: ``^{Dk}J = blockdiag(R_Dkᵀ, R_Dkᵀ) J_W``, (6, n).

    Args:
        rotation: ``R_Dk``, (3, 3).
        jacobian_world: (6, n), maps θ̇ to the fingertip twist ``[v; ω]`` *at the contact point*,
            both parts in {W}.
    """
    rot_t = check_rotation(rotation).T
    jac = np.asarray(jacobian_world, dtype=float)
    if jac.ndim != 2 or jac.shape[0] != 6:
        raise ShapeError(f"jacobian_world must have shape (6, n), got {jac.shape}")
    jac = as_finite_array(jac, (6, None), "jacobian_world")
    return np.vstack([rot_t @ jac[:3], rot_t @ jac[3:]])


def hand_jacobian(contacts: Sequence[Contact], finger_jacobians: Sequence) -> np.ndarray:
    """The hand Jacobian of (6.9), ``J = B_cᵀ blockdiag(^{D1}J, …, ^{Dp}J)``, (c, Σ n_k).

    Args:
        contacts: the p contacts.
        finger_jacobians: p arrays (6, n_k), finger k's Jacobian in {D_k} (6.3): θ̇_k ↦ the
            fingertip twist at D_k in {D_k}. Build it from a world-frame Jacobian with
            :func:`contact_frame_jacobian`.

    Raises:
        ShapeError: the number of Jacobians differs from the number of contacts, or one is not
            (6, n_k).
    """
    contacts = check_contacts(contacts)
    if len(finger_jacobians) != len(contacts):
        raise ShapeError(
            f"finger_jacobians must hold one (6, n_k) array per contact ({len(contacts)}), "
            f"got {len(finger_jacobians)}"
        )
    jacobians = []
    for index, jac in enumerate(finger_jacobians):
        array = np.asarray(jac, dtype=float)
        if array.ndim != 2 or array.shape[0] != 6:
            raise ShapeError(f"finger_jacobians[{index}] must have shape (6, n), got {array.shape}")
        jacobians.append(as_finite_array(array, (6, None), f"finger_jacobians[{index}]"))
    rows = sum(k.model.dimension for k in contacts)
    cols = sum(j.shape[1] for j in jacobians)
    result = np.zeros((rows, cols))  # (c, n_θ)
    row = col = 0
    for contact, jac in zip(contacts, jacobians, strict=True):
        c_k, n_k = contact.model.dimension, jac.shape[1]
        result[row : row + c_k, col : col + n_k] = jac[list(contact.model.wrench_rows)]
        row += c_k
        col += n_k
    return result


def object_wrench(grasp_matrix_world, contact_components) -> np.ndarray:
    """The net object wrench ``F_O = G (B_cᵀ F_C)`` of (6.12), (6,) [N, N·m], at O_O in {W}.

    Args:
        grasp_matrix_world: G, (6, c).
        contact_components: λ = ``B_cᵀ F_C``, the stacked transmitted components, (c,).
    """
    g = np.asarray(grasp_matrix_world, dtype=float)
    if g.ndim != 2 or g.shape[0] != 6:
        raise ShapeError(f"grasp_matrix_world must have shape (6, c), got {g.shape}")
    components = as_finite_array(contact_components, (g.shape[1],), "contact_components")
    return g @ components


def check_contacts(contacts) -> tuple[Contact, ...]:
    """The contacts as a tuple after checking that there is at least one and each is a
    :class:`~coop_envs.grasp.contacts.Contact`."""
    contacts = tuple(contacts)
    if not contacts:
        raise ValueError("a grasp needs at least one contact, got none")
    for index, contact in enumerate(contacts):
        if not isinstance(contact, Contact):
            raise TypeError(
                f"contacts[{index}] must be a Contact, got {type(contact).__name__}; "
                "build it with Contact(rotation=..., position=..., model=...)"
            )
    return contacts
