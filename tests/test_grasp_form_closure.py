"""Tests of coop_envs.grasp.form_closure: the square of (6.17)–(6.20) and other planar cases.

Gap functions are built from the geometry, not copied from the chapter: a fingertip locked at
world point c, touching an edge of the object with body-frame outward normal u at distance a
from O. The gap is measured along u, as in (6.17): the edge point ``c − ψ u`` must satisfy
``(R u)·(c − ψ u − t) = a``, so ``ψ = ((R u)·(c − t) − a) / ((R u)·u)``.
"""

import re

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.grasp import (
    Contact,
    ContactModel,
    Grasp,
    first_order_form_closure,
    form_closure_analysis,
    second_order_form_closure,
)

A = 0.1  # half-side of the square [m]


def planar_rotation(phi):
    return np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])


def square_gaps(config, offset=0.0):
    """ψ (4,) of the square with contacts rotated about O by 0, 90, 180, 270 degrees.

    offset = 0 is Fig. 6.3B (contacts at the edge midpoints (a, 0), (0, a), …); offset ≠ 0
    slides the contacts along their edges, alternately with and against the turn, so that
    their moments about O cancel (Fig. 6.3A-like).
    """
    x, y, phi = config
    t = np.array([x, y])
    gaps = []
    for k in range(4):
        turn = planar_rotation(k * np.pi / 2)
        u = turn @ [1.0, 0.0]
        c = turn @ [A, offset * (-1) ** k]
        ru = planar_rotation(phi) @ u
        gaps.append((ru @ (c - t) - A) / (ru @ u))
    return np.array(gaps)


def disc_gaps(config):
    """ψ (4,) of a disc of radius a touched at (±a, 0), (0, ±a): rotation changes nothing."""
    t = np.array(config[:2])
    points = A * np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    return np.linalg.norm(points - t, axis=1) - A


def jacobian_fd(func, n=3, h=1e-6):
    return np.array([(func(h * e) - func(-h * e)) / (2 * h) for e in np.eye(n)]).T  # (c, n)


def hessians_fd(func, n=3, h=1e-4):
    eye = np.eye(n)
    out = np.zeros((len(func(np.zeros(n))), n, n))
    for i in range(n):
        for j in range(n):
            ei, ej = h * eye[i], h * eye[j]
            out[:, i, j] = (func(ei + ej) - func(ei - ej) - func(ej - ei) + func(-ei - ej)) / (
                4 * h * h
            )
    return out


def test_square_gap_functions_reproduce_618():
    rng = np.random.default_rng(0)
    for x, y, phi in rng.uniform(-0.05, 0.05, size=(5, 3)):
        printed = np.array(
            [
                -x - y * np.tan(phi) - A / np.cos(phi) + A,
                x * np.tan(phi) - y - A / np.cos(phi) + A,
                x + y * np.tan(phi) - A / np.cos(phi) + A,
                -x * np.tan(phi) + y - A / np.cos(phi) + A,
            ]
        )  # (6.18)
        np.testing.assert_allclose(square_gaps((x, y, phi)), printed, atol=1e-14)


def test_square_first_order_approximation_is_619_and_leaves_rotation_free():
    jac = jacobian_fd(square_gaps)
    np.testing.assert_allclose(
        jac, [[-1, 0, 0], [0, -1, 0], [1, 0, 0], [0, 1, 0]], atol=1e-8
    )  # (6.19)
    assert not first_order_form_closure(jac)
    result = form_closure_analysis(jac)
    assert result.status == "first_order_mobile"
    np.testing.assert_allclose(np.abs(result.free_motion), [0, 0, 1], atol=1e-9)  # (0, 0, δφ)


def test_square_second_order_approximation_is_620_and_closes():
    hess = hessians_fd(square_gaps)
    # (6.20): ψ₁ ≈ −δx − δy δφ − (a/2) δφ², …; ½ dXᵀ H dX carries the quadratic terms
    expected = np.zeros((4, 3, 3))
    for j, (ix, sign) in enumerate([(1, -1), (0, 1), (1, 1), (0, -1)]):
        expected[j, ix, 2] = expected[j, 2, ix] = sign
        expected[j, 2, 2] = -A
    np.testing.assert_allclose(hess, expected, atol=1e-6)
    jac = jacobian_fd(square_gaps)
    assert second_order_form_closure(jac, hess)
    result = form_closure_analysis(jac, hess)
    assert result.status == "second_order_closed"
    lam = result.multipliers
    assert np.all(lam >= 0) and np.isclose(lam.sum(), 1.0)
    np.testing.assert_allclose(jac.T @ lam, 0.0, atol=1e-9)  # an equilibrium
    weighted = np.tensordot(lam, hess, axes=1)
    assert weighted[2, 2] < 0.0  # negative curvature on the free rotation


def test_offset_square_is_first_order_closed():
    jac = jacobian_fd(lambda dx: square_gaps(dx, offset=0.4 * A))
    assert first_order_form_closure(jac)
    assert form_closure_analysis(jac).status == "first_order_closed"
    assert second_order_form_closure(jac, np.zeros((4, 3, 3)))
    # three contacts can never immobilise a planar body to first order (needs n + 1 = 4)
    assert not first_order_form_closure(jac[:3])


def test_disc_is_second_order_mobile_with_a_valid_witness():
    jac = jacobian_fd(disc_gaps)
    hess = hessians_fd(disc_gaps)
    result = form_closure_analysis(jac, hess)
    assert result.status == "second_order_mobile"
    assert not second_order_form_closure(jac, hess)
    d, e = result.free_motion, result.acceleration
    np.testing.assert_allclose(np.abs(d), [0, 0, 1], atol=1e-6)
    quadratic = np.einsum("a,jab,b->j", d, hess, d)
    assert np.all(jac @ d >= -1e-9)
    assert np.all(jac @ e + quadratic >= -1e-8)


def test_square_with_outward_curvature_is_second_order_mobile():
    # mirror image of (6.20): the quadratic terms open the gaps, so rotation is admissible
    jac = jacobian_fd(square_gaps)
    hess = -hessians_fd(square_gaps)
    result = form_closure_analysis(jac, hess)
    assert result.status == "second_order_mobile"
    d, e = result.free_motion, result.acceleration
    quadratic = np.einsum("a,jab,b->j", d, hess, d)
    assert np.all(jac @ e + quadratic >= -1e-8)


def test_lift_off_is_first_order_mobile_at_any_order():
    jac = np.array([[1.0, 0.0], [0.0, 1.0]])  # the object can leave both constraints
    result = form_closure_analysis(jac, np.zeros((2, 2, 2)))
    assert result.status == "first_order_mobile"
    assert np.all(jac @ result.free_motion > 0)


def test_second_order_is_invariant_to_the_coordinates_of_the_motion():
    # reparametrise dX = M dY + ½ quadratic term: J' = J M, H'_j = Mᵀ H_j M + J_j·(curvature)
    rng = np.random.default_rng(4)
    jac = jacobian_fd(square_gaps)
    hess = hessians_fd(square_gaps)
    mixing = np.eye(3) + 0.3 * rng.normal(size=(3, 3))
    curvature = rng.normal(size=(3, 3, 3))
    curvature = 0.5 * (curvature + np.swapaxes(curvature, 1, 2))  # dX_i ∋ ½ dYᵀ C_i dY
    jac_y = jac @ mixing
    hess_y = np.einsum("ai,jab,bk->jik", mixing, hess, mixing) + np.einsum(
        "ja,aik->jik", jac, curvature
    )
    assert second_order_form_closure(jac_y, hess_y)


def _pinned_x(first, third):
    """J pins x from both sides with three rows (Λ is two-dimensional); y, φ are free."""
    jac = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    hess = np.zeros((3, 3, 3))
    hess[0] = np.diag([0.0, *first])
    hess[2] = np.diag([0.0, *third])
    return jac, hess


def test_several_equilibria_need_the_cutting_plane_search():
    # neither row alone nor the equal mixture bends both free directions inwards; only
    # multipliers with λ₃/λ₁ in (0.5, 0.75) do, which Kelley's method has to find
    jac, hess = _pinned_x((-3.0, 1.0), (4.0, -2.0))
    result = form_closure_analysis(jac, hess)
    assert result.status == "second_order_closed"
    lam = result.multipliers
    assert 0.5 < lam[2] / lam[0] < 0.75
    np.testing.assert_allclose(jac.T @ lam, 0.0, atol=1e-12)
    reduced = np.tensordot(lam, hess, axes=1)[1:, 1:]
    assert np.linalg.eigvalsh(reduced).max() < 0.0


def test_flat_free_direction_is_second_order_mobile():
    jac, hess = _pinned_x((1.0, 0.0), (1.0, 0.0))
    result = form_closure_analysis(jac, hess)
    assert result.status == "second_order_mobile"
    assert abs(result.free_motion[0]) < 1e-12


def test_direction_wise_blocking_without_one_common_multiplier_is_inconclusive():
    # every d except (0, 1, ±1) is blocked by one row or the other, and those are flat:
    # no single λ is negative definite, so the test does not claim either way
    jac, hess = _pinned_x((-1.0, 1.0), (1.0, -1.0))
    result = form_closure_analysis(jac, hess)
    assert result.status == "inconclusive" and not result.closed
    assert not second_order_form_closure(jac, hess)


def test_unloaded_contact_restricts_the_free_cone_to_one_sense():
    # a fifth contact that only opens for positive rotation carries no load in any
    # equilibrium; the free motions form the half-line δφ ≥ 0
    jac = np.vstack([jacobian_fd(square_gaps), [0.0, 0.0, 1.0]])
    hess = np.concatenate([hessians_fd(square_gaps), np.zeros((1, 3, 3))])
    assert form_closure_analysis(jac, hess).status == "second_order_closed"
    result = form_closure_analysis(jac, -hess)
    assert result.status == "second_order_mobile"
    assert result.free_motion[2] > 0.0


def test_frictionless_form_closure_is_dual_to_frictionless_force_closure():
    rng = np.random.default_rng(5)
    verdicts = []
    for _ in range(12):
        contacts = []
        for _ in range(int(rng.integers(7, 14))):
            face = rng.integers(6)
            axis, sign = face % 3, 1.0 if face < 3 else -1.0
            point = rng.uniform(-0.05, 0.05, size=3)
            point[axis] = sign * 0.05
            normal = np.zeros(3)
            normal[axis] = -sign  # into the cube
            rot = _frame_with_z(normal)
            contacts.append(Contact(rot, point, ContactModel.FRICTIONLESS))
        grasp = Grasp(contacts)
        form = first_order_form_closure(grasp.normal_gap_jacobian)
        assert form == grasp.is_force_closure()
        assert (grasp.quality() > 0.0) == form
        verdicts.append(form)
    assert any(verdicts) and not all(verdicts)


def _frame_with_z(normal):
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, normal)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(normal, x), normal])


def test_bad_inputs_are_rejected():
    with pytest.raises(
        ShapeError, match=re.escape("gap_jacobian must have shape (c, n) with c, n ≥ 1, got (4,)")
    ):
        first_order_form_closure(np.zeros(4))
    with pytest.raises(
        ShapeError, match=re.escape("gap_hessians must have shape (4, 3, 3), got (4, 3)")
    ):
        second_order_form_closure(np.eye(4, 3), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="gap_jacobian must be finite, got NaN or inf"):
        first_order_form_closure(np.full((4, 3), np.nan))


def test_free_motion_is_found_when_the_free_cone_has_no_interior():
    # x pinned from both sides, y only from below: K = {(0, t), t ≥ 0}, null(J) = {0}
    jac = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    result = form_closure_analysis(jac)
    assert result.status == "first_order_mobile"
    np.testing.assert_allclose(result.free_motion, [0.0, 1.0], atol=1e-12)
