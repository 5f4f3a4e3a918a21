"""First- and second-order form closure from the gap functions ψ(X) ≥ 0, (6.13)–(6.20).

The object configuration is perturbed by ``dX ∈ R^n`` (n = 6 in space, 3 in the plane, any
coordinates the caller likes); the c gap functions are modelled to second order as
``ψ_j(dX) ≈ J_j dX + ½ dXᵀ H_j dX`` with ``ψ_j(0) = 0`` (every constraint touching, (6.14)).
The fingers are locked. ``J = ∂ψ/∂X`` is ``gap_jacobian`` (c, n), ``H_j`` is ``gap_hessians[j]``
(c, n, n; only the symmetric part matters).

First order, (6.16)
    The grasp is first-order form-closed iff ``J dX ≥ 0 ⇒ dX = 0``. By Gordan/Steinitz this holds
    iff the rows of J positively span R^n: rank J = n and ``Jᵀ λ = 0`` for some λ > 0
    (strictly). Decided by one linear programme. At least n + 1 constraints are needed.

Second order, (6.18)–(6.20) — the theory implemented (Rimon–Burdick second-order mobility)
    A motion is a curve ``X(t) = d t + ½ e t² + O(t³)``. It is *first-order admissible* iff
    ``J d ≥ 0``, i.e. d lies in the first-order free cone ``K = {d : J d ≥ 0}``. Constraints with
    ``J_j d > 0`` separate at once; for the active ones, ``A(d) = {j : J_j d = 0}``, the gap is
    ``ψ_j(X(t)) = ½ t² (J_j e + dᵀ H_j d) + O(t³)``. The curve is *second-order admissible* iff
    ``J_j e + q_j(d) ≥ 0`` for all j ∈ A(d), ``q_j(d) = dᵀ H_j d``. The grasp is second-order
    form-closed iff no d ∈ K∖{0} has a second-order admissible curve.

    By Farkas' lemma an e exists for a given d iff no ``λ ≥ 0`` supported on A(d) with
    ``J_Aᵀ λ = 0`` has ``λᵀ q(d) < 0``. Every such λ is an equilibrium multiplier of the whole
    grasp, ``Λ = {λ ≥ 0 : Jᵀ λ = 0}`` (frictionless contact forces that balance), and every
    λ ∈ Λ is supported on the contacts S that carry load in *some* equilibrium; on K those are
    always active (``J_S d = 0``). Hence, exactly:

        second-order form-closed  ⇔  ∀ d ∈ K∖{0}  ∃ λ ∈ Λ :  dᵀ (Σ_j λ_j H_j) d < 0,

    with ``K = {d : J_S d = 0, J_N d ≥ 0}`` (N: the contacts outside S). This is Rimon and
    Burdick's condition that the curvature form ``Σ λ_j H_j`` of the equilibrium be negative on
    the first-order free motions. Including the acceleration e is what makes the answer
    independent of the coordinates of X (substituting dX into (6.20) with e = 0, as the chapter
    does, gives the same verdict there because Σ_j J_j = 0 in that example).

    Algorithm: (1) LP for a relative-interior λ* ∈ Λ, giving S; S = ∅ means some d has
    ``J d > 0`` (the object lifts off every contact) — mobile. (2) P, an orthonormal basis of
    ``W = null J_S ⊇ K``. (3) Minimise ``f(λ) = λ_max(Pᵀ Σ λ_j H_j P)`` over ``λ ∈ Λ, Σ λ = 1``
    (convex, positively homogeneous; one point when Λ is a single ray, otherwise Kelley's
    cutting planes, whose cuts ``gᵀ λ ≤ τ`` with ``g_j = vᵀ Pᵀ H_j P v`` are exact because f is
    homogeneous). ``min f < 0`` *proves* closure: that λ makes the form negative on all of W.
    (4) Otherwise a witness is sought: an eigenvector direction ``d = ±P v`` in K with
    ``λᵀ q(d) ≥ 0`` for all λ ∈ Λ (an LP), and then e from ``J_A e ≥ −q_A`` (an LP) — proving
    second-order mobility.

    Limits, stated precisely:

    * the answer is about the *quadratic model*: a free direction on which the second-order
      terms vanish exactly (flat contacts, ``λᵀ q(d) = 0``) counts as mobile, although terms of
      order three and up, which this model does not have, might still block it;
    * "closed" verdicts are always proofs (up to the 1e-9 relative tolerance). A "mobile"
      verdict is a proof too (the returned d, e are a second-order admissible motion). When
      neither step succeeds — the free cone K is not a subspace (some contact carries no load
      in any equilibrium) and the positive curvature directions leave K, or Λ has several
      generators and the best single λ is not negative definite although each d may be blocked
      by a different λ — the result says ``"inconclusive"`` and
      :func:`second_order_form_closure` returns False (closure not established);
    * the fingers are rigid and locked, the object rigid (§6.2.4); contact with friction is
      not considered here (that is force closure, :mod:`.force_closure`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.optimize import linprog

from coop_envs._validation import ShapeError, as_finite_array
from coop_envs.grasp._positive_span import positively_spans

__all__ = [
    "FormClosureResult",
    "first_order_form_closure",
    "form_closure_analysis",
    "second_order_form_closure",
]

# Relative tolerance for signs of quadratic forms and residuals of linear constraints.
_TOLERANCE = 1e-9
_MAX_CUTS = 200


class FormClosureResult(NamedTuple):
    """The outcome of :func:`form_closure_analysis`.

    Attributes:
        status: ``"first_order_closed"``, ``"second_order_closed"``, ``"first_order_mobile"``
            (some d ≠ 0 has J d ≥ 0 and no Hessians were given, or J d > 0 breaks every
            contact), ``"second_order_mobile"`` or ``"inconclusive"``.
        closed: whether form closure (of the order in ``status``) is established.
        free_motion: d (n,), a free direction when mobile, else None.
        acceleration: e (n,) completing a second-order admissible curve, else None.
        multipliers: λ (c,), an equilibrium λ ∈ Λ (Σ λ = 1) certifying second-order closure,
            else None.
    """

    status: str
    closed: bool
    free_motion: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    multipliers: np.ndarray | None = None


def first_order_form_closure(gap_jacobian) -> bool:
    """Whether ``∂ψ/∂X dX ≥ 0 ⇒ dX = 0``, (6.16): the rows of J positively span R^n.

    Args:
        gap_jacobian: J = ∂ψ/∂X, (c, n).
    """
    jac = _check_jacobian(gap_jacobian)
    return positively_spans(jac.T)


def second_order_form_closure(gap_jacobian, gap_hessians) -> bool:
    """Whether the grasp is form-closed to first or second order, (6.18)–(6.20).

    See the module docstring for the theory and its limits; returns True only when closure
    is proven (``form_closure_analysis(...).closed``).

    Args:
        gap_jacobian: J, (c, n).
        gap_hessians: H, (c, n, n), with ``ψ_j(dX) ≈ J[j] @ dX + 0.5 * dX @ H[j] @ dX``.
    """
    return form_closure_analysis(gap_jacobian, gap_hessians).closed


def form_closure_analysis(gap_jacobian, gap_hessians=None) -> FormClosureResult:
    """Classify a grasp from its gap functions and return the certificate or the free motion.

    Without ``gap_hessians`` only the first-order test (6.16) is made.

    Raises:
        ShapeError: J is not 2-D or H is not (c, n, n).
        ValueError: J or H holds NaN or inf.
    """
    jac = _check_jacobian(gap_jacobian)
    count, dim = jac.shape
    if positively_spans(jac.T):
        return FormClosureResult("first_order_closed", True)
    row_norms = np.linalg.norm(jac, axis=1)
    unit = jac / np.where(row_norms > 0.0, row_norms, 1.0)[:, None]
    hess = None
    if gap_hessians is not None:
        hess = as_finite_array(gap_hessians, (count, dim, dim), "gap_hessians")
        hess = 0.5 * (hess + np.swapaxes(hess, 1, 2))
    # multipliers of the unit rows, mapped back to the rows of J
    equilibrium = _equilibrium(unit) / np.where(row_norms > 0.0, row_norms, 1.0)
    if hess is None or not np.any(equilibrium > 0.0):
        return FormClosureResult("first_order_mobile", False, free_motion=_free_motion(unit))
    return _second_order(jac, hess, equilibrium)


def _check_jacobian(gap_jacobian) -> np.ndarray:
    jac = np.asarray(gap_jacobian, dtype=float)
    if jac.ndim != 2 or jac.shape[0] < 1 or jac.shape[1] < 1:
        raise ShapeError(f"gap_jacobian must have shape (c, n) with c, n ≥ 1, got {jac.shape}")
    return as_finite_array(jac, (None, None), "gap_jacobian")


def _equilibrium(unit: np.ndarray) -> np.ndarray:
    """A relative-interior λ ≥ 0 of ``Ĵᵀ λ = 0`` (Ĵ: unit rows); λ_j > 0 exactly on S."""
    count, dim = unit.shape
    # variables [λ (c), t (c)]: max Σ t  s.t.  Jᵀ λ = 0,  t ≤ λ,  0 ≤ t ≤ 1
    objective = np.concatenate([np.zeros(count), -np.ones(count)])
    a_eq = np.hstack([unit.T, np.zeros((dim, count))])
    a_ub = np.hstack([-np.eye(count), np.eye(count)])
    result = linprog(
        objective,
        A_ub=a_ub,
        b_ub=np.zeros(count),
        A_eq=a_eq,
        b_eq=np.zeros(dim),
        bounds=[(0.0, 1e6)] * count + [(0.0, 1.0)] * count,
        method="highs",
    )
    return np.where(result.x[count:] > 0.5, result.x[:count], 0.0)


def _free_motion(unit: np.ndarray) -> np.ndarray:
    """A unit d ≠ 0 with J d ≥ 0, with J d > 0 where the rows admit it (maximal margin)."""
    count, dim = unit.shape
    # variables [d (n), s]: max s  s.t.  J d ≥ s,  −1 ≤ d ≤ 1,  s ≤ 1
    objective = np.concatenate([np.zeros(dim), [-1.0]])
    a_ub = np.hstack([-unit, np.ones((count, 1))])
    result = linprog(
        objective,
        A_ub=a_ub,
        b_ub=np.zeros(count),
        bounds=[(-1.0, 1.0)] * dim + [(None, 1.0)],
        method="highs",
    )
    if result.x[dim] > _TOLERANCE:
        return result.x[:dim] / np.linalg.norm(result.x[:dim])
    # K has no interior: the largest ±d_i over K ∩ box finds a nonzero element if K ≠ {0}
    for index in range(dim):
        for sign in (1.0, -1.0):
            objective = np.zeros(dim)
            objective[index] = -sign
            found = linprog(objective, A_ub=-unit, b_ub=np.zeros(count), bounds=[(-1.0, 1.0)] * dim)
            if found.status == 0 and -found.fun > _TOLERANCE:
                return found.x / np.linalg.norm(found.x)
    raise RuntimeError("no free motion found although the first-order test failed")


def _null_basis(matrix: np.ndarray, dim: int) -> np.ndarray:
    """An orthonormal basis (n, k) of the null space of ``matrix`` (m, n)."""
    if matrix.shape[0] == 0:
        return np.eye(dim)
    _, singular, vt = np.linalg.svd(matrix)
    rank = int(np.sum(singular > _TOLERANCE * max(singular[0], 1e-300)))
    return vt[rank:].T


def _second_order(jac: np.ndarray, hess: np.ndarray, equilibrium: np.ndarray) -> FormClosureResult:
    count, dim = jac.shape
    rows = np.flatnonzero(equilibrium > 0.0)
    basis = _null_basis(jac[rows], dim)  # (n, k), W = null J_S ⊇ K
    if basis.shape[1] == 0:
        # J_S has full rank yet failed the first-order test: numerically on its boundary
        return FormClosureResult("inconclusive", False)
    reduced = np.einsum("ia,jik,kb->jab", basis, hess[rows], basis)  # (|S|, k, k)
    scale = max(float(np.abs(reduced).max()), 1e-300)
    tol = _TOLERANCE * scale

    def largest(weights: np.ndarray) -> tuple[float, np.ndarray]:
        values, vectors = np.linalg.eigh(np.tensordot(weights, reduced, axes=1))
        return float(values[-1]), vectors[:, -1]

    # polytope of normalised equilibria on S:  J_Sᵀ λ = 0,  Σ λ = 1,  λ ≥ 0
    a_eq = np.vstack([jac[rows].T, np.ones((1, rows.size))])
    b_eq = np.concatenate([np.zeros(dim), [1.0]])
    weights = equilibrium[rows] / equilibrium[rows].sum()  # relative interior of the polytope
    best_value, best_vector = largest(weights)
    best_weights = weights
    vectors = [best_vector]
    cuts: list[np.ndarray] = []
    for _ in range(_MAX_CUTS):
        if best_value < -tol:
            break
        value, vector = largest(weights)
        if value < best_value:
            best_value, best_vector, best_weights = value, vector, weights
        cuts.append(np.einsum("a,jab,b->j", vector, reduced, vector))
        vectors.append(vector)
        # Kelley: min τ  s.t.  g_iᵀ λ − τ ≤ 0  (exact cuts: f is positively homogeneous)
        a_ub = np.hstack([np.array(cuts), -np.ones((len(cuts), 1))])
        result = linprog(
            np.concatenate([np.zeros(rows.size), [1.0]]),
            A_ub=a_ub,
            b_ub=np.zeros(len(cuts)),
            A_eq=np.hstack([a_eq, np.zeros((a_eq.shape[0], 1))]),
            b_eq=b_eq,
            bounds=[(0.0, 1.0)] * rows.size + [(None, None)],
            method="highs",
        )
        if result.status != 0:
            break
        lower = float(result.x[-1])
        weights = result.x[:-1]
        if best_value - lower <= tol or lower > tol:
            break
    if best_value < -tol:
        multipliers = np.zeros(count)
        multipliers[rows] = best_weights
        return FormClosureResult("second_order_closed", True, multipliers=multipliers)
    for vector in [best_vector, *vectors]:
        witness = _mobility_witness(jac, hess, rows, basis @ vector, a_eq, b_eq, tol)
        if witness is not None:
            d, e = witness
            return FormClosureResult("second_order_mobile", False, free_motion=d, acceleration=e)
    return FormClosureResult("inconclusive", False)


def _mobility_witness(jac, hess, rows, direction, a_eq, b_eq, tol):
    """(d, e) of a second-order admissible curve along ±direction, or None."""
    jac_scale = float(np.abs(jac).max())
    for sign in (1.0, -1.0):
        d = sign * direction / np.linalg.norm(direction)
        rates = jac @ d
        if np.any(rates < -_TOLERANCE * jac_scale * np.sqrt(jac.shape[1])):
            continue
        quadratic = np.einsum("a,jab,b->j", d, hess, d)  # (c,) q_j(d)
        worst = linprog(
            quadratic[rows], A_eq=a_eq, b_eq=b_eq, bounds=[(0.0, 1.0)] * rows.size, method="highs"
        )
        if worst.status != 0 or worst.fun < -tol:
            continue
        active = np.abs(rates) <= _TOLERANCE * jac_scale * np.sqrt(jac.shape[1])
        # e with J_A e ≥ −q_A: a feasibility LP with e free
        if np.any(active):
            found = linprog(
                np.zeros(jac.shape[1]),
                A_ub=-jac[active],
                b_ub=quadratic[active] + tol,
                bounds=[(None, None)] * jac.shape[1],
                method="highs",
            )
            if found.status != 0:
                continue
            acceleration = found.x
        else:
            acceleration = np.zeros(jac.shape[1])
        return d, acceleration
    return None
