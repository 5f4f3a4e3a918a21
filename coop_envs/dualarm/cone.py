"""Contact wrench cones of rectangular surface contacts, and margins.

The reference chapter cites the contact wrench cone (3.66) of its Chapter 3, which is not in our
reference text. We use the closed form of Caron, Pham and Nakamura, "Stability of surface
contacts for humanoid robots: closed-form formulae of the contact wrench cone for rectangular
support areas" (ICRA 2015), for a rectangle of half sizes X (along x) and Y (along y), friction
μ (friction pyramid at the corners), and the wrench ``w = [f; τ]`` that the contact transmits,
at the rectangle's centre and in the contact frame (z the normal, into the body that receives
``w``):

    |f_x| ≤ μ f_z,   |f_y| ≤ μ f_z,                         (friction)
    |τ_x| ≤ Y f_z,   |τ_y| ≤ X f_z,                         (centre of pressure in the rectangle)
    τ_min ≤ τ_z ≤ τ_max,                                    (torsion)
    τ_min = −μ(X + Y) f_z + |Y f_x − μ τ_x| + |X f_y − μ τ_y|,
    τ_max = +μ(X + Y) f_z − |Y f_x + μ τ_x| − |X f_y + μ τ_y|.

Expanding the absolute values gives the 16 rows of :func:`rectangle_cwc`, ``A w ≤ 0``.

**Which μ.** Those rows bound each corner force by a pyramid of μ on each tangent axis, whose
corners reach ‖f_t‖ = √2 μ f_z, while MuJoCo simulates the Coulomb (elliptic) cone
‖f_t‖ ≤ μ f_z (``dualarm/scene.py``). The QPs therefore build the cone with
:func:`inscribed_pyramid`, μ/√2 per axis: a force inside that pyramid is inside the Coulomb
cone of μ whatever the directions of the tangent axes, so every wrench the QP plans is one
the simulated corners can transmit (docs/dualarm.md "Friction cone: the inscribed pyramid").
``tests/test_dualarm_cone.py`` checks them against wrenches of random corner forces inside the
pyramids (every such wrench must satisfy all rows).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["friction_margin", "inscribed_pyramid", "rectangle_cwc"]


def inscribed_pyramid(mu: float) -> float:
    """μ/√2: the per-axis friction of the largest pyramid inside the Coulomb cone of ``mu``.

    ``|f_x|, |f_y| ≤ (μ/√2) f_z`` gives ``‖f_t‖ ≤ μ f_z`` (module doc, "Which μ").
    """
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"mu must be a positive finite number, got {mu}")
    return mu / math.sqrt(2.0)


def rectangle_cwc(mu: float, half_x: float, half_y: float) -> np.ndarray:
    """The (16, 6) matrix A of the contact wrench cone ``A [f; τ] ≤ 0`` (module doc)."""
    for name, value in (("mu", mu), ("half_x", half_x), ("half_y", half_y)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive finite number, got {value}")
    x, y = half_x, half_y
    rows = [
        [1, 0, -mu, 0, 0, 0],
        [-1, 0, -mu, 0, 0, 0],
        [0, 1, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
        [0, 0, -y, 1, 0, 0],
        [0, 0, -y, -1, 0, 0],
        [0, 0, -x, 0, 1, 0],
        [0, 0, -x, 0, -1, 0],
    ]
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            # τ_min ≤ τ_z:  −μ(X+Y) f_z + s1 (Y f_x − μ τ_x) + s2 (X f_y − μ τ_y) − τ_z ≤ 0
            rows.append([s1 * y, s2 * x, -mu * (x + y), -s1 * mu, -s2 * mu, -1.0])
            # τ_z ≤ τ_max:  τ_z − μ(X+Y) f_z + s1 (Y f_x + μ τ_x) + s2 (X f_y + μ τ_y) ≤ 0
            rows.append([s1 * y, s2 * x, -mu * (x + y), s1 * mu, s2 * mu, 1.0])
    return np.array(rows, dtype=float)


def friction_margin(wrench, mu: float) -> np.ndarray:
    """Distance to the Coulomb cone of contact wrenches, ``μ f_z − ‖(f_x, f_y)‖`` [N].

    ``wrench``: (..., 6) in the contact frame; positive inside the (circular) friction cone,
    negative when the tangential force exceeds what friction can hold (sliding).
    """
    w = np.asarray(wrench, dtype=float)
    return mu * w[..., 2] - np.hypot(w[..., 0], w[..., 1])
