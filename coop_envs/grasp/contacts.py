"""Contact models and their constraint bases ``B_c``, §6.2 and (6.4), (6.24), (6.28).

A contact k between a finger and the object lives in frame {D_k}: origin at the contact point
(or centre of pressure), z-axis along the surface normal *into the object*, x and y in the
tangent plane. The constraint basis ``B_c ∈ R^{6×c}`` selects the components of the contact
wrench ``[f; m]`` (in {D_k}) that the finger can transmit:

=====================  ===  ===================================  ================================
model                   c    transmitted components (B_c cols)    admissible set (friction cone)
=====================  ===  ===================================  ================================
FRICTIONLESS            1    f_z                                  f_z ≥ 0
POINT_WITH_FRICTION     3    f_x, f_y, f_z                        √(f_x² + f_y²) ≤ μ f_z   (3.9)
SOFT_FINGER             4    f_x, f_y, f_z, m_z                   as above and |m_z| ≤ γ f_z (3.11)
FIRM                    6    f_x, f_y, f_z, m_x, m_y, m_z         unconstrained (bilateral)
=====================  ===  ===================================  ================================

The soft-finger cone is the decoupled one the chapter writes out after (6.27); μ is the
(dimensionless) static friction coefficient, γ the torsional coefficient [m].
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from coop_envs._validation import as_finite_array
from coop_envs.spatial import check_rotation

__all__ = ["Contact", "ContactModel", "InvalidContactError"]


class InvalidContactError(ValueError):
    """A contact's model or friction coefficients are not usable."""


def _selection_basis(rows: tuple[int, ...]) -> np.ndarray:
    basis = np.zeros((6, len(rows)))  # (6, c)
    basis[list(rows), range(len(rows))] = 1.0
    basis.setflags(write=False)
    return basis


class ContactModel(enum.Enum):
    """The contact models of §6.2; the value is the name accepted by :meth:`parse`."""

    FRICTIONLESS = "frictionless"
    POINT_WITH_FRICTION = "point_with_friction"
    SOFT_FINGER = "soft_finger"
    FIRM = "firm"

    @property
    def wrench_rows(self) -> tuple[int, ...]:
        """Indices into ``[f_x, f_y, f_z, m_x, m_y, m_z]`` of the transmitted components."""
        return _WRENCH_ROWS[self]

    @property
    def dimension(self) -> int:
        """c, the number of transmitted wrench components (motion constraints)."""
        return len(_WRENCH_ROWS[self])

    @property
    def constraint_basis(self) -> np.ndarray:
        """``B_c``, (6, c), read-only: unit columns selecting the transmitted components."""
        return _BASES[self]

    @property
    def needs_friction(self) -> bool:
        """Whether the model's cone is defined by a friction coefficient μ > 0."""
        return self in (ContactModel.POINT_WITH_FRICTION, ContactModel.SOFT_FINGER)

    @classmethod
    def parse(cls, value) -> ContactModel:
        """Return ``value`` as a :class:`ContactModel`; accepts a member or its string value.

        Raises:
            InvalidContactError: the value names no model.
        """
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            for member in cls:
                if value.lower() in (member.value, member.name.lower()):
                    return member
        names = ", ".join(f"ContactModel.{m.name}" for m in cls)
        raise InvalidContactError(f"unknown contact model {value!r}; expected one of {names}")


_WRENCH_ROWS = {
    ContactModel.FRICTIONLESS: (2,),
    ContactModel.POINT_WITH_FRICTION: (0, 1, 2),
    ContactModel.SOFT_FINGER: (0, 1, 2, 5),
    ContactModel.FIRM: (0, 1, 2, 3, 4, 5),
}
_BASES = {model: _selection_basis(rows) for model, rows in _WRENCH_ROWS.items()}


@dataclass(frozen=True)
class Contact:
    """One finger–object contact, validated on construction.

    Attributes:
        rotation: ``R_Dk``, the orientation of {D_k} in {W}, (3, 3); its third column is the
            inward surface normal.
        position: ``r_Dk``, the vector from the object origin O_O to the contact point, in {W}
            [m], (3,).
        model: the :class:`ContactModel` (or its string value).
        mu: static friction coefficient μ [-]; must be > 0 for POINT_WITH_FRICTION and
            SOFT_FINGER, is ignored (but must be ≥ 0) otherwise.
        gamma: torsional friction coefficient γ [m] of |m_z| ≤ γ f_z; must be > 0 for
            SOFT_FINGER, is ignored (but must be ≥ 0) otherwise.

    Raises:
        InvalidRotationError: ``rotation`` is not in SO(3).
        ShapeError: ``rotation`` is not (3, 3) or ``position`` not (3,).
        InvalidContactError: unknown model, or μ/γ out of range for the model.
    """

    rotation: np.ndarray
    position: np.ndarray
    model: ContactModel
    mu: float = 0.0
    gamma: float = 0.0

    def __post_init__(self) -> None:
        rotation = check_rotation(self.rotation, "rotation").copy()
        position = as_finite_array(self.position, (3,), "position").copy()
        rotation.setflags(write=False)
        position.setflags(write=False)
        model = ContactModel.parse(self.model)
        mu = _coefficient(self.mu, "mu")
        gamma = _coefficient(self.gamma, "gamma")
        if model.needs_friction and not mu > 0.0:
            raise InvalidContactError(
                f"mu must be > 0 for a {model.value} contact, got {mu:g}; "
                "use ContactModel.FRICTIONLESS for a contact without friction"
            )
        if model is ContactModel.SOFT_FINGER and not gamma > 0.0:
            raise InvalidContactError(
                f"gamma must be > 0 [m] for a soft_finger contact, got {gamma:g}; "
                "use ContactModel.POINT_WITH_FRICTION for a contact without torsional friction"
            )
        for name, value in (("mu", mu), ("gamma", gamma)):
            if value < 0.0:
                raise InvalidContactError(f"{name} must be finite and ≥ 0, got {value:g}")
        object.__setattr__(self, "rotation", rotation)
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "model", model)
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "gamma", gamma)

    @property
    def normal(self) -> np.ndarray:
        """The inward unit normal z_Dk in {W}, (3,)."""
        return self.rotation[:, 2]

    @property
    def constraint_basis(self) -> np.ndarray:
        """``B_c`` of this contact's model, (6, c)."""
        return self.model.constraint_basis


def _coefficient(value, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidContactError(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(number):
        raise InvalidContactError(f"{name} must be finite and ≥ 0, got {number:g}")
    return number
