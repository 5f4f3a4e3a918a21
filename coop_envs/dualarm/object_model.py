"""The grasp map of the two palms and the object dynamics (6.91)–(6.92).

Conventions: ``F_H = [F_Hr; F_Hl]`` (12,) stacks the wrenches the palms exert *on the object*,
each at its contact frame {H_j} and in its axes (the project's ``hand_wrench``, docs/design.md
"Conventions"). The chapter's (6.92) writes the reactions on the hands, hence its minus sign;
with ours the object's equation of motion reads

    C_cO F_H = M_O V̇_O + C_O + G_O,                                     (6.91), (6.92)
    M_O = diag(M_O E_3, I_O),  C_O = [0; ω × I_O ω],  G_O = [−M_O g; 0],

with g = (0, 0, −9.81) m/s², V̇_O = [v̇_O; ω̇_O] in {W} at the CoM and I_O = R I_body Rᵀ in {W}.
The contact map (6.3)–(6.8) of palm j is ``[[R_j, 0], [[r_j×] R_j, R_j]]`` with
r_j = p_Hj − p_O, so C_cO (6, 12) maps the palm wrenches to the net wrench at the CoM.

*Reduced* dynamics (end of §6.5): the inertia and the nonlinear wrench are ignored and the mass
is the one the wrist F/T sensors measured, ``F_O = [M̂_O (v̇_O − g); 0]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop_envs.spatial import GRAVITY, cross3, wrench_transform

__all__ = ["ObjectModel", "contact_map"]

_G = np.array([0.0, 0.0, -GRAVITY])


def contact_map(object_position, contact_positions, contact_rotations) -> np.ndarray:
    """C_cO (6, 12): palm wrenches in {H_j} at p_Hj → net wrench on the object at its CoM, {W}.

    The two wrench transforms (6.38) of :func:`~coop_envs.spatial.wrench_transform` side by side.

    Args:
        object_position: (3,) CoM in {W}.
        contact_positions: (2, 3) contact-frame origins in {W}.
        contact_rotations: (2, 3, 3) contact-frame orientations in {W}.
    """
    return np.hstack(
        [
            wrench_transform(contact_rotations[j], contact_positions[j] - object_position)
            for j in range(2)
        ]
    )


@dataclass(frozen=True)
class ObjectModel:
    """What the controller believes about the object.

    Attributes:
        mass: M_O [kg] (the nominal one; the real mass differs by the seed's factor).
        inertia: principal moments (3,) of I_O in the object frame [kg·m²].
        reduced: use the reduced dynamics (module doc) instead of the full (6.92).
    """

    mass: float
    inertia: tuple[float, float, float]
    reduced: bool = False

    def __post_init__(self) -> None:
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"mass must be a positive number of kg, got {self.mass}")
        if len(self.inertia) != 3 or not all(np.isfinite(i) and i > 0 for i in self.inertia):
            raise ValueError(f"inertia must be 3 positive moments [kg·m²], got {self.inertia}")

    def wrench(self, acceleration, omega, rotation, mass=None) -> np.ndarray:
        """F_O (6,) = M_O V̇_O + C_O + G_O at the CoM in {W} (6.92) (or its reduced form).

        Args:
            acceleration: V̇_O (6,) = [v̇; ω̇] in {W} [m/s², rad/s²].
            omega: ω_O (3,) in {W} [rad/s].
            rotation: (3, 3) object orientation in {W}.
            mass: the F/T estimate M̂_O for the reduced form (default: :attr:`mass`).
        """
        m = self.mass if mass is None else mass
        out = np.empty(6)
        out[:3] = m * (acceleration[:3] - _G)
        if self.reduced:
            out[3:] = 0.0
        else:
            inertia = rotation @ np.diag(self.inertia) @ rotation.T
            out[3:] = inertia @ acceleration[3:] + cross3(omega, inertia @ omega)
        return out
