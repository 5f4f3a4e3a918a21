"""Wrench distribution under contact wrench cones: two small dense QPs solved with DAQP.

**Hands** (Fig. 6.32, the wrench distribution of §6.5.2 "in accordance with (3.66)"): the palm
wrenches ``x = F_H`` (12,), each in its contact frame {H_j}, solve

    min_x ½ ‖C_cO x − F_O‖²_Wo + ½ w ‖x − F_H^ref‖²
    s.t.  A_cwc x_j ≤ 0,  f_z,j ≥ f_min          (j = right, left; :mod:`~coop_envs.dualarm.cone`)

with F_O the wrench the object dynamics (6.91)–(6.92) demands and
``F_H^ref = C_cO⁺ F_O + F_int^ref``, the minimum-norm distribution plus the squeeze (6.94) in
N(C_cO). With a zero squeeze the cones alone add the internal force friction needs, so the
contacts sit on the cone boundary; the squeeze is the margin (docs/dualarm.md).

Both QPs build A_cwc for the pyramid inscribed in the Coulomb cone of the μ they are given
(μ/√2 per axis, :func:`~coop_envs.dualarm.cone.inscribed_pyramid`), so the corner forces they
plan lie inside the elliptic cone MuJoCo simulates, whatever the tangent axes.

**Feet** (the balance part of Fig. 6.31): the ground wrenches ``λ`` (12,) at the sole centres,
each in its sole frame, must balance the floating base, ``B λ = b`` with ``B`` the base rows of
``J_feetᵀ`` (world-axes wrenches) and ``b`` the base rows of ``M a + h + J_Hᵀ F_H``:

    min_λ ½ ‖B λ − b‖²_Wb + ½ ε ‖λ‖²   s.t.  A_cwc λ_k ≤ 0,  f_z,k ≥ f_min.

Solver: DAQP (Arnström, Bemporad and Axehill, "A dual active-set solver for embedded quadratic
programming using recursive LDLᵀ updates", IEEE TAC 2022): a dense dual active-set method made
for small QPs solved at a high rate, warm-startable, with two-sided constraints, tens of µs on
these 12-variable problems; the sparse solvers (OSQP, Clarabel) pay a factorisation overhead
that buys nothing at this size, and ADMM (OSQP) returns a low-accuracy cone boundary.
"""

from __future__ import annotations

import daqp
import numpy as np

from coop_envs.dualarm.cone import inscribed_pyramid, rectangle_cwc

__all__ = ["ContactWrenchQP", "WrenchQPError"]


class WrenchQPError(RuntimeError):
    """The QP solver failed (infeasible cones or numerical trouble); the message has its flag."""


class ContactWrenchQP:
    """``min ½ ‖A x − b‖²_W + ½ w ‖x − x_ref‖²`` over two 6D contact wrenches in their cones.

    Args:
        mu: the Coulomb friction coefficient the controller assumes (the QP bounds the corner
            forces by its inscribed pyramid, μ/√2 per axis).
        half_x, half_y: contact rectangle half sizes [m].
        min_normal: f_min [N], the least normal force of a contact.
    """

    def __init__(self, mu: float, half_x: float, half_y: float, min_normal: float) -> None:
        cone = rectangle_cwc(inscribed_pyramid(mu), half_x, half_y)  # (16, 6)
        n = cone.shape[0]
        self._a = np.zeros((2 * n + 2, 12))
        self._a[:n, :6] = cone
        self._a[n : 2 * n, 6:] = cone
        self._a[2 * n, 2] = self._a[2 * n + 1, 8] = -1.0  # −f_z ≤ −f_min
        self._upper = np.zeros(2 * n + 2)
        self._upper[2 * n :] = -min_normal
        self._lower = np.full(2 * n + 2, -1e30)
        self.n_constraints = 2 * n + 2

    def solve(self, a_mat, b_vec, weight, x_ref, reg: float) -> np.ndarray:
        """The optimal x (12,).

        Args:
            a_mat: (k, 12), b_vec (k,): the task ``A x ≈ b``.
            weight: (k,) diagonal of W.
            x_ref: (12,) the regularisation target; reg: its weight w.

        Raises:
            WrenchQPError: DAQP did not return an optimal solution.
        """
        aw = a_mat.T * weight  # (12, k)
        hess = aw @ a_mat + reg * np.eye(12)
        grad = -(aw @ b_vec) - reg * x_ref
        x, _, flag, _ = daqp.solve(hess, grad, self._a, self._upper, self._lower)
        if flag < 1:
            raise WrenchQPError(f"DAQP exit flag {flag} (≤ 0: infeasible or failed)")
        return np.asarray(x)
