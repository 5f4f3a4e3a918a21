"""Force closure (6.21) and the Ferrari–Canny grasp quality ε, with linearised friction cones.

Cones. scipy has no second-order-cone solver, so the circular cone ``‖f_t‖ ≤ μ f_z`` is
replaced by a pyramid of m edges at angles ``2π i / m``:

* ``cone="inscribed"``: edges on the circular cone (tangential radius μ) — the pyramid lies
  *inside* the exact cone, so closure found with it is closure of the exact cone and its ε is a
  lower bound;
* ``cone="circumscribed"``: edges at radius ``μ / cos(π/m)`` — the pyramid *contains* the exact
  cone, so its ε is an upper bound and "not closed" with it is exact.

The exact answers are bracketed, ``ε_in(m) ≤ ε_exact ≤ ε_out(m)``, and the gap closes as
``O(μ/m²)`` (``1/cos(π/m) − 1 ≈ π²/(2m²)``). The soft-finger torsion bound ``|m_z| ≤ γ f_z``
is an interval and is exact in both. :func:`is_force_closed` without ``edges`` doubles m
from 8 until both pyramids agree (up to 1024 edges), which decides the exact-cone question
except within ~5e-6·μ of the boundary, where it returns False. A firm (bilateral) contact
contributes the unit L1 ball of its own ``[f; m/L]``.

Quality. With L1 normalisation (sum of the contacts' normal forces f_z = 1, one unit of L1
"effort" for a firm contact), the set of object wrenches the grasp can produce is the convex
hull W of the *primitive wrenches*: each contact's cone edges at f_z = 1 mapped to O_O by G.
Ferrari–Canny ``ε = min over facets of the distance from the origin`` — the radius of the
largest ball of object wrenches ``[f; m/L]`` resisted with unit total normal force — and 0 when
the origin is not interior (not force-closed). Moments are divided by a characteristic length L
[m] so forces [N] and moments [N·m] are commensurate; ε is in [N] per [N] of normal force,
i.e. dimensionless. The hull is built with Qhull; its cost grows quickly with the number of
primitives (two soft fingers: 0.04 s at 16 edges, 0.2 s at 32, 1.4 s at 64). The exact-cone
ε is ``min_{‖u‖=1} h(u)`` with the support function :func:`support_function`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from coop_envs._validation import as_finite_array
from coop_envs.grasp._positive_span import positively_spans
from coop_envs.grasp.contacts import Contact, ContactModel
from coop_envs.grasp.grasp_matrix import check_contacts, grasp_matrix

__all__ = [
    "CONES",
    "ferrari_canny_quality",
    "is_force_closed",
    "primitive_wrenches",
    "support_function",
]

CONES = ("inscribed", "circumscribed")
_REFINE_EDGES = (8, 16, 32, 64, 128, 256, 512, 1024)


def _check_edges(edges) -> int:
    if isinstance(edges, bool) or not isinstance(edges, (int, np.integer)) or edges < 3:
        raise ValueError(
            f"edges must be an integer ≥ 3 (edges of each friction pyramid), got {edges!r}"
        )
    return int(edges)


def _check_cone(cone) -> str:
    if cone not in CONES:
        raise ValueError(f"cone must be one of {CONES}, got {cone!r}")
    return cone


def _check_length(length_scale) -> float:
    value = float(length_scale)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"length_scale must be a finite length > 0 [m], got {value:g}")
    return value


def _generators(contact: Contact, edges: int, cone: str, length_scale: float) -> np.ndarray:
    """Contact k's cone generators in its B_c components at f_z = 1, (c_k, g_k)."""
    model = contact.model
    if model is ContactModel.FRICTIONLESS:
        return np.ones((1, 1))
    if model is ContactModel.FIRM:
        scale = np.array([1.0, 1.0, 1.0, length_scale, length_scale, length_scale])
        return np.hstack([np.diag(scale), -np.diag(scale)])  # (6, 12): ±[f; m/L] unit L1 ball
    angles = 2.0 * np.pi * np.arange(edges) / edges
    radius = contact.mu if cone == "inscribed" else contact.mu / np.cos(np.pi / edges)
    ring = np.vstack([radius * np.cos(angles), radius * np.sin(angles), np.ones(edges)])  # (3, m)
    if model is ContactModel.POINT_WITH_FRICTION:
        return ring
    twist = np.full((1, edges), contact.gamma)
    return np.hstack([np.vstack([ring, twist]), np.vstack([ring, -twist])])  # (4, 2m)


def primitive_wrenches(
    contacts: Sequence[Contact],
    edges: int = 16,
    cone: str = "inscribed",
    length_scale: float = 1.0,
) -> np.ndarray:
    """The primitive object wrenches ``[f; m/L]`` at O_O in {W}, (6, N): G times cone edges.

    Args:
        contacts: the grasp's contacts.
        edges: m, edges of each linearised friction cone (≥ 3).
        cone: ``"inscribed"`` or ``"circumscribed"`` pyramid.
        length_scale: L [m], the moment rows are divided by it.
    """
    contacts = check_contacts(contacts)
    edges = _check_edges(edges)
    cone = _check_cone(cone)
    length_scale = _check_length(length_scale)
    g = grasp_matrix(contacts)  # (6, c)
    columns = []
    start = 0
    for contact in contacts:
        width = contact.model.dimension
        columns.append(
            g[:, start : start + width] @ _generators(contact, edges, cone, length_scale)
        )
        start += width
    wrenches = np.hstack(columns)
    wrenches[3:] /= length_scale
    return wrenches


def is_force_closed(
    contacts: Sequence[Contact], edges: int | None = None, length_scale: float = 1.0
) -> bool:
    """Force closure (6.21): every external wrench is balanced by contact forces in the cones.

    Equivalent to the primitive wrenches positively spanning R^6 (one LP). With ``edges`` the
    inscribed m-edge pyramids decide (conservative: True implies exact-cone closure); without,
    the exact cones decide by refinement (module docstring).
    """
    if edges is not None:
        return positively_spans(primitive_wrenches(contacts, edges, "inscribed", length_scale))
    for count in _REFINE_EDGES:
        if positively_spans(primitive_wrenches(contacts, count, "inscribed", length_scale)):
            return True
        if not positively_spans(primitive_wrenches(contacts, count, "circumscribed", length_scale)):
            return False
    return False


def ferrari_canny_quality(
    contacts: Sequence[Contact],
    edges: int = 16,
    cone: str = "inscribed",
    length_scale: float = 1.0,
) -> float:
    """Ferrari–Canny ε with L1 normalisation: distance from the origin to the hull boundary.

    0.0 when the grasp is not force-closed with these pyramids. The inscribed value is a lower
    and the circumscribed an upper bound of the exact-cone ε (module docstring).
    """
    wrenches = primitive_wrenches(contacts, edges, cone, length_scale)  # (6, N)
    if not positively_spans(wrenches):
        return 0.0
    try:
        hull = ConvexHull(wrenches.T)
    except QhullError:
        # nearly coplanar primitives (many cone edges) can defeat exact merging in 6-D; joggling
        # the input by ~1e-11 of its extent always gives a simplicial hull
        hull = ConvexHull(wrenches.T, qhull_options="QJ")
    # equations: unit outward normal n and offset b with n·x + b ≤ 0 inside
    return float(max(0.0, np.min(-hull.equations[:, -1])))


def support_function(contacts: Sequence[Contact], direction, length_scale: float = 1.0) -> float:
    """Exact-cone support function ``h(u) = max_{w ∈ W} u·w`` of the L1 wrench set W.

    With ``a_k = G_kᵀ S u`` (S scales moments by 1/L) contact k contributes
    ``a_z + μ ‖a_xy‖ (+ γ |a_mz|)`` for cones with friction, ``a_z`` frictionless and
    ``max(‖a_f‖_∞, L ‖a_m‖_∞)`` firm; h is the largest. The exact ε is ``min_{‖u‖=1} h(u)``,
    so any ``h(u)/‖u‖`` bounds it from above.
    """
    contacts = check_contacts(contacts)
    length_scale = _check_length(length_scale)
    u = as_finite_array(direction, (6,), "direction")
    scaled = np.concatenate([u[:3], u[3:] / length_scale])
    a = grasp_matrix(contacts).T @ scaled  # (c,)
    best = -np.inf
    start = 0
    for contact in contacts:
        part = a[start : start + contact.model.dimension]
        start += contact.model.dimension
        model = contact.model
        if model is ContactModel.FRICTIONLESS:
            value = part[0]
        elif model is ContactModel.FIRM:
            value = max(np.abs(part[:3]).max(), length_scale * np.abs(part[3:]).max())
        else:
            value = part[2] + contact.mu * np.hypot(part[0], part[1])
            if model is ContactModel.SOFT_FINGER:
                value += contact.gamma * abs(part[3])
        best = max(best, float(value))
    return best
