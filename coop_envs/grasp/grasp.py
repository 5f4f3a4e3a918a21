"""The :class:`Grasp`: p contacts on one rigid object, its matrices and closure measures, §6.2."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.grasp import force_closure
from coop_envs.grasp.contacts import Contact
from coop_envs.grasp.form_closure import first_order_form_closure
from coop_envs.grasp.grasp_matrix import check_contacts, grasp_matrix, hand_jacobian

__all__ = ["Grasp"]


class Grasp:
    """p contacts on one object; G, the hand Jacobian and closure are computed from them.

    Args:
        contacts: the :class:`Contact` s, in the order of the stacked contact components.
        length_scale: L [m], the characteristic length dividing moments in the quality measure;
            default the largest contact distance ``max_k ‖r_Dk‖`` (1 m if all are 0).

    Attributes:
        contacts: tuple of the contacts.
        grasp_matrix: G (6, c), read-only: ``F_O = G λ``, (6.9), (6.12).
        length_scale: L [m].

    Raises:
        ValueError: no contacts, or a non-positive ``length_scale``.
        TypeError: an element of ``contacts`` is not a :class:`Contact`.
    """

    def __init__(self, contacts: Sequence[Contact], length_scale: float | None = None) -> None:
        self.contacts = check_contacts(contacts)
        matrix = grasp_matrix(self.contacts)  # (6, c)
        matrix.setflags(write=False)
        self.grasp_matrix = matrix
        if length_scale is None:
            reach = max(float(np.linalg.norm(k.position)) for k in self.contacts)
            length_scale = reach if reach > 0.0 else 1.0
        self.length_scale = force_closure._check_length(length_scale)

    def __repr__(self) -> str:
        models = ", ".join(k.model.value for k in self.contacts)
        return f"Grasp([{models}], length_scale={self.length_scale:g})"

    @property
    def dimension(self) -> int:
        """c, the number of transmitted contact components (columns of G)."""
        return self.grasp_matrix.shape[1]

    @property
    def normal_gap_jacobian(self) -> np.ndarray:
        """∂ψ/∂X (p, 6) of the contacts taken as frictionless points, ψ_k the normal gap.

        Row k is ``z_Dkᵀ [E_3, −[r_Dk×]]``: the rate at which the object surface leaves the locked
        fingertip k along the inward normal, per object twist (δr, δφ) in {W}; it equals the
        frictionless ``Gᵀ``. Feed it to :func:`first_order_form_closure`.
        """
        normals = np.array([k.normal for k in self.contacts])  # (p, 3)
        positions = np.array([k.position for k in self.contacts])  # (p, 3)
        return np.hstack([normals, np.cross(positions, normals)])

    def contact_velocities(self, object_twist) -> np.ndarray:
        """``Gᵀ V_O`` (c,), (6.10): the object's transmitted velocity components at the contacts."""
        return self.grasp_matrix.T @ as_finite_array(object_twist, (6,), "object_twist")

    def object_wrench(self, contact_components) -> np.ndarray:
        """``F_O = G λ`` (6,) at O_O in {W}, (6.12); λ (c,) in the order of the B_c columns."""
        return self.grasp_matrix @ as_finite_array(
            contact_components, (self.dimension,), "contact_components"
        )

    def hand_jacobian(self, finger_jacobians: Sequence) -> np.ndarray:
        """The hand Jacobian ``B_cᵀ blockdiag(^{Dk}J)`` (c, Σ n_k), (6.9)."""
        return hand_jacobian(self.contacts, finger_jacobians)

    def primitive_wrenches(self, edges: int = 16, cone: str = "inscribed") -> np.ndarray:
        """The primitive wrenches ``[f; m/L]`` (6, N) whose hull defines the quality."""
        return force_closure.primitive_wrenches(self.contacts, edges, cone, self.length_scale)

    def is_force_closure(self, edges: int | None = None) -> bool:
        """Force closure (6.21); exact cones unless ``edges`` asks for the inscribed pyramid."""
        return force_closure.is_force_closed(self.contacts, edges, self.length_scale)

    def is_form_closure(self) -> bool:
        """First-order form closure (6.16) of the contacts taken as frictionless points."""
        return first_order_form_closure(self.normal_gap_jacobian)

    def quality(self, edges: int = 16, cone: str = "inscribed") -> float:
        """Ferrari–Canny ε (L1 normalisation, moments / L), 0.0 when not force-closed.

        The default inscribed 16-edge pyramid is within ``1 − cos(π/16) ≈ 1.9 %`` of the
        exact cone's tangential reach and never overstates ε.
        """
        return force_closure.ferrari_canny_quality(self.contacts, edges, cone, self.length_scale)

    def quality_bounds(self, edges: int = 16) -> tuple[float, float]:
        """``(ε_inscribed, ε_circumscribed)``: the exact-cone ε lies between them."""
        return (self.quality(edges, "inscribed"), self.quality(edges, "circumscribed"))

    def support_function(self, direction) -> float:
        """The exact-cone support function ``h(u)`` of the wrench set (6,) ↦ float."""
        return force_closure.support_function(self.contacts, direction, self.length_scale)
