"""Tests of coop_envs.grasp.force_closure: (6.21)–(6.30), cone linearisation and ε."""

import re

import numpy as np
import pytest
from scipy.optimize import linprog, minimize
from scipy.spatial import ConvexHull

from coop_envs.grasp import (
    Contact,
    ContactModel,
    Grasp,
    ferrari_canny_quality,
    is_force_closed,
    primitive_wrenches,
    support_function,
)
from coop_envs.spatial import so3_exp

R = 0.05  # half-width of the box of Fig. 6.6 [m]
R_D1 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # (6.22)
R_D2 = np.array([[0.0, 0.0, -1.0], [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])


def box_grasp(model, mu=0.5, gamma=0.005):
    """Two fingers on opposite faces of a box, Fig. 6.6 (Murray–Li–Sastry Example 5.2)."""
    return Grasp(
        [
            Contact(R_D1, [-R, 0.0, 0.0], model, mu=mu, gamma=gamma),
            Contact(R_D2, [R, 0.0, 0.0], model, mu=mu, gamma=gamma),
        ]
    )


def frame(normal, tangent_hint, azimuth=0.0):
    """{D} with z = normal and ``tangent_hint``'s tangential part at ``azimuth`` from x_D."""
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    tangent = np.asarray(tangent_hint, dtype=float)
    tangent = tangent - (tangent @ normal) * normal
    tangent /= np.linalg.norm(tangent)
    x_axis = so3_exp(-azimuth * normal) @ tangent
    return np.column_stack([x_axis, np.cross(normal, x_axis), normal])


def sphere_grasp(mu, radius=0.05):
    """Three point contacts with friction, 120° apart on the equator of a sphere."""
    contacts = []
    for k in range(3):
        angle = 2 * np.pi * k / 3
        point = radius * np.array([np.cos(angle), np.sin(angle), 0.0])
        contacts.append(
            Contact(frame(-point, [0.0, 0.0, 1.0]), point, ContactModel.POINT_WITH_FRICTION, mu=mu)
        )
    return Grasp(contacts)


def tilted_pair(tan_alpha, mu=0.5, azimuth=np.pi / 8):
    """Two soft fingers on the x axis, normals tilted by α from the line joining them."""
    alpha = np.arctan(tan_alpha)
    n1 = [np.cos(alpha), 0.0, np.sin(alpha)]
    n2 = [-np.cos(alpha), 0.0, np.sin(alpha)]
    return Grasp(
        [
            Contact(frame(n1, [1.0, 0, 0], azimuth), [-R, 0, 0], "soft_finger", mu=mu, gamma=0.005),
            Contact(frame(n2, [-1.0, 0, 0], azimuth), [R, 0, 0], "soft_finger", mu=mu, gamma=0.005),
        ]
    )


@pytest.mark.parametrize("mu", [0.1, 0.5, 1.5])
def test_box_case_study_630(mu):
    soft = box_grasp(ContactModel.SOFT_FINGER, mu)
    point = box_grasp(ContactModel.POINT_WITH_FRICTION, mu)
    frictionless = box_grasp(ContactModel.FRICTIONLESS, mu)
    assert soft.is_force_closure() and soft.quality() > 0.0
    assert not point.is_force_closure() and point.quality() == 0.0
    assert not frictionless.is_force_closure() and frictionless.quality() == 0.0
    # why point contacts fail: no primitive wrench has a moment about x_O
    np.testing.assert_array_equal(point.primitive_wrenches()[3], 0.0)
    assert not soft.is_form_closure()  # "it is clear that the grasp … is not form-closed"


def test_firm_contacts_are_force_closed():
    grasp = box_grasp(ContactModel.FIRM)
    assert grasp.is_force_closure()
    lower, upper = grasp.quality_bounds(4)
    assert lower == pytest.approx(upper)  # nothing is linearised for bilateral contacts
    # the closest facet's normal u* attains h(u*) = ε for the exact (here polyhedral) set
    facets = ConvexHull(grasp.primitive_wrenches().T).equations
    closest = facets[np.argmax(facets[:, -1])]
    assert grasp.support_function(closest[:6]) == pytest.approx(lower, rel=1e-9)
    rng = np.random.default_rng(3)
    for u in rng.normal(size=(50, 6)):
        assert grasp.support_function(u / np.linalg.norm(u)) >= lower - 1e-12
    assert Grasp(grasp.contacts[:1]).is_force_closure()  # one bilateral grasp suffices


def test_soft_box_external_wrench_is_balanced_inside_the_cones():
    grasp = box_grasp(ContactModel.SOFT_FINGER)
    wrenches = grasp.primitive_wrenches(edges=32)  # (6, N), moments / L
    rng = np.random.default_rng(1)
    for external in rng.normal(size=(5, 6)):
        target = -external.copy()
        target[3:] /= grasp.length_scale
        found = linprog(np.zeros(wrenches.shape[1]), A_eq=wrenches, b_eq=target, bounds=(0, None))
        assert found.status == 0  # (6.21): G (B_cᵀ F_C) = −F_e with F_C in FC


@pytest.mark.parametrize(
    "grasp_factory", [lambda mu: box_grasp("soft_finger", mu), sphere_grasp], ids=["box", "sphere"]
)
def test_quality_is_monotone_in_mu(grasp_factory):
    qualities = [grasp_factory(mu).quality(edges=8) for mu in (0.1, 0.2, 0.4, 0.8)]
    assert all(q > 0.0 for q in qualities)
    assert np.all(np.diff(qualities) >= -1e-12)
    assert qualities[-1] > qualities[0]


def test_sphere_quality_strictly_increases_with_mu():
    qualities = [sphere_grasp(mu).quality(edges=8) for mu in (0.1, 0.2, 0.4)]
    assert np.all(np.diff(qualities) > 1e-6)


@pytest.mark.parametrize(
    "grasp", [box_grasp("soft_finger", 0.5, 0.05), sphere_grasp(0.3)], ids=["box", "sphere"]
)
def test_linearised_quality_converges_to_the_exact_cone(grasp):
    # measured (L = 0.05 m): box ε_in 0.2425, 0.3105, 0.3276, 0.3319 (m = 4…32), ε_out 1/3;
    # sphere ε_in 0.1531, 0.1622, 0.1645, 0.1648, ε_out 0.2187, 0.1770, 0.1680, 0.1657
    edges = (4, 8, 16, 32)
    bounds = np.array([grasp.quality_bounds(m) for m in edges])  # (4, 2)
    lower, upper = bounds.T
    assert np.all(np.diff(lower) >= -1e-9)  # inscribed pyramids grow towards the cone
    assert np.all(upper >= lower - 1e-9)
    gaps = upper - lower
    assert gaps[-1] <= 1e-2 * upper[-1]
    # O(1/m²): the gap shrinks about fourfold per doubling of the edges once resolved
    assert gaps[-1] <= 0.35 * gaps[-2]
    # the exact ε = min over unit u of the exact support function, ≥ the inscribed bound
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(400, 6))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    sampled = min(grasp.support_function(u) for u in directions)
    assert sampled >= lower[-1] - 1e-9
    # and a local minimum of h(u)/‖u‖ from the closest inscribed facet, an upper bound of the
    # exact ε, falls inside the 32-edge bracket (sphere: 0.16538 in [0.16484, 0.16572])
    facets = ConvexHull(grasp.primitive_wrenches(16).T).equations
    start = facets[np.argmax(facets[:, -1]), :6]
    found = minimize(
        lambda u: grasp.support_function(u) / np.linalg.norm(u),
        start,
        method="Nelder-Mead",
        options={"xatol": 1e-9, "fatol": 1e-12, "maxiter": 5000},
    )
    assert lower[-1] - 1e-9 <= found.fun <= upper[-1] + 1e-6


def test_support_function_matches_the_polytope_for_edges_along_the_direction():
    grasp = sphere_grasp(0.4)
    rng = np.random.default_rng(2)
    for u in rng.normal(size=(5, 6)):
        exact = grasp.support_function(u)
        inner = np.max(u @ grasp.primitive_wrenches(512, "inscribed"))
        outer = np.max(u @ grasp.primitive_wrenches(512, "circumscribed"))
        assert inner - 1e-12 <= exact <= outer + 1e-12
        assert outer - inner < 1e-4 * np.linalg.norm(u)


def test_exact_decision_refines_the_pyramid_near_the_cone_boundary():
    inside = tilted_pair(0.48)  # tan α < μ = 0.5, but beyond the 8-edge inscribed pyramid
    outside = tilted_pair(0.52)
    assert not inside.is_force_closure(edges=8)
    assert inside.is_force_closure()
    assert not outside.is_force_closure()
    assert not outside.is_force_closure(edges=64)
    lower, upper = inside.quality_bounds(8)
    assert lower == 0.0 < upper


def test_quality_depends_on_the_length_scale_as_documented():
    contacts = box_grasp("soft_finger").contacts
    wrenches = primitive_wrenches(contacts, 8, "inscribed", 0.2)
    reference = primitive_wrenches(contacts, 8, "inscribed", 0.1)
    np.testing.assert_allclose(wrenches[:3], reference[:3])
    np.testing.assert_allclose(2.0 * wrenches[3:], reference[3:])
    assert ferrari_canny_quality(contacts, 8, length_scale=0.2) != pytest.approx(
        ferrari_canny_quality(contacts, 8, length_scale=0.1)
    )
    assert is_force_closed(contacts, length_scale=0.2)
    assert support_function(contacts, np.ones(6), 0.1) > 0.0


def test_bad_inputs_are_rejected():
    contacts = box_grasp("soft_finger").contacts
    message = "edges must be an integer ≥ 3 (edges of each friction pyramid), got 2"
    with pytest.raises(ValueError, match=re.escape(message)):
        primitive_wrenches(contacts, edges=2)
    with pytest.raises(ValueError, match=re.escape("got 4.5")):
        ferrari_canny_quality(contacts, edges=4.5)
    with pytest.raises(
        ValueError,
        match=re.escape("cone must be one of ('inscribed', 'circumscribed'), got 'outer'"),
    ):
        primitive_wrenches(contacts, cone="outer")
    with pytest.raises(
        ValueError, match=re.escape("length_scale must be a finite length > 0 [m], got 0")
    ):
        is_force_closed(contacts, length_scale=0.0)
    with pytest.raises(ValueError, match=re.escape("direction must have shape (6,), got (3,)")):
        support_function(contacts, np.ones(3))
