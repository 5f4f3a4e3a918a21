"""The virtual linkage model of internal forces, (6.50)–(6.61).

A virtual linkage joins every pair of grasp points i, j with a bar along
``e_ij = (r_Hj − r_Hi)/‖r_Hj − r_Hi‖`` (6.53); the bar's internal force ``f_ij^int e_ij``
(6.54) acts on grasp point i (and ``f_ij^int e_ji`` on j). Stacking all pairs, (6.55)::

    f_H^I = V_L f^int        # (3p,) = (3p, pC2) (pC2,)

With the resultant (6.50)–(6.51) the grasp description matrix of (6.56) is::

    𝔾 = [[T_fᵀ,   T_mᵀ  ],   # (6, 6p)    resultant wrench at O
         [V_L^+,  0     ],   # (pC2, 6p)  internal-force magnitudes
         [0,      E_3p  ]]   # (3p, 6p)   grasp moments

and (6.57) gives the hand forces and moments ``[f_H; m_H] = 𝔾^+ [f^A; m^A; f^int; m_H]``.
V_L need not have full rank: three grasp points on an equilateral triangle give rank 3 (6.59),
four on a square rank 5 < 6 (6.61). :func:`virtual_linkage` reports the ranks and the
self-stress (the magnitudes V_L maps to zero); :func:`solve_virtual_linkage` refuses a
rank-deficient linkage with :class:`RankDeficientLinkageError`.

Pairs are ordered as the chapter does: the ring 12, 23, …, p1 first, then the remaining pairs
in lexicographic order (p = 3: 12, 23, 31; p = 4: 12, 23, 34, 41, 13, 24).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array
from coop_envs.cooperation.load_sharing import check_arm_count

__all__ = [
    "RankDeficientLinkageError",
    "VirtualLinkage",
    "force_transmission_matrices",
    "grasp_description_matrix",
    "linkage_pairs",
    "solve_virtual_linkage",
    "virtual_linkage",
    "virtual_linkage_matrix",
]

# Grasp points closer than this [m] have no defined e_ij.
_MIN_DISTANCE = 1e-9


class RankDeficientLinkageError(ValueError):
    """V_L or 𝔾 lacks full rank, so (6.57) cannot realise arbitrary internal forces.

    Attributes:
        rank: the rank found; expected: the rank needed.
    """

    def __init__(self, message: str, rank: int, expected: int):
        super().__init__(message)
        self.rank = rank
        self.expected = expected


class VirtualLinkage(NamedTuple):
    """The virtual linkage of p grasp points.

    Attributes:
        pairs: the linked pairs (i, j), 0-based, in column order of V_L.
        labels: ``"12"``, ``"23"``, …: 1-based names of the pairs.
        V_L: (3p, pC2), (6.55).
        rank: rank of V_L; full rank is pC2.
        self_stress: (pC2, pC2 − rank) orthonormal basis of the magnitudes f^int that V_L maps
            to zero (empty when V_L has full rank).
        G: the grasp description matrix 𝔾 of (6.56), (pC2 + 3p + 6, 6p).
        G_rank: rank of 𝔾; (6.57) determines the hand wrenches only when it is 6p.
    """

    pairs: tuple[tuple[int, int], ...]
    labels: tuple[str, ...]
    V_L: np.ndarray
    rank: int
    self_stress: np.ndarray
    G: np.ndarray
    G_rank: int

    @property
    def is_full_rank(self) -> bool:
        """Whether both V_L (rank pC2) and 𝔾 (rank 6p) have full column rank."""
        return self.rank == self.V_L.shape[1] and self.G_rank == self.G.shape[1]


def linkage_pairs(p: int) -> tuple[tuple[int, int], ...]:
    """All pC2 pairs of p grasp points in the chapter's order: ring first, then the rest."""
    p = check_arm_count(p, 2)
    ring = [(0, 1)] if p == 2 else [(i, (i + 1) % p) for i in range(p)]
    ring_set = {frozenset(pair) for pair in ring}
    rest = [(i, j) for i in range(p) for j in range(i + 1, p) if frozenset((i, j)) not in ring_set]
    return tuple(ring + rest)


def _pair_label(i: int, j: int) -> str:
    sep = "" if max(i, j) < 9 else ","
    return f"{i + 1}{sep}{j + 1}"


def _check_positions(positions) -> np.ndarray:
    r = np.asarray(positions, dtype=float)
    if r.ndim != 2 or r.shape[1] != 3 or r.shape[0] < 2:
        raise ShapeError(f"positions must have shape (p, 3) with p ≥ 2, got {r.shape}")
    return as_finite_array(r, (None, 3), "positions")


def _check_pairs(p: int, pairs) -> tuple[tuple[int, int], ...]:
    if pairs is None:
        return linkage_pairs(p)
    checked = []
    for k, pair in enumerate(pairs):
        try:
            i, j = (int(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(
                f"pairs[{k}] must be a pair (i, j) of arm indices, got {pair!r}"
            ) from None
        if not (0 <= i < p and 0 <= j < p) or i == j:
            raise ValueError(
                f"pairs[{k}] = {pair!r} must join two different grasp points in 0 … {p - 1}"
            )
        checked.append((i, j))
    if len({frozenset(pair) for pair in checked}) != len(checked):
        raise ValueError(f"pairs must not repeat a pair of grasp points, got {checked}")
    return tuple(checked)


def virtual_linkage_matrix(positions, pairs=None) -> np.ndarray:
    """V_L of (6.55), (6.58), (6.60): column k holds e_ij at point i and e_ji = −e_ij at j.

    Args:
        positions: r_Hj, the grasp points [m], (p, 3), any common origin.
        pairs: the linked pairs (i, j), 0-based; by default all pairs in :func:`linkage_pairs`
            order.

    Returns:
        (3p, number of pairs); with the default pairs (3p, p(p − 1)/2).

    Raises:
        ShapeError: positions is not (p, 3) with p ≥ 2.
        ValueError: two linked grasp points coincide, or a pair is invalid.
    """
    r = _check_positions(positions)
    p = r.shape[0]
    pair_array = np.array(_check_pairs(p, pairs), dtype=int).reshape(-1, 2)
    diff = r[pair_array[:, 1]] - r[pair_array[:, 0]]  # (n, 3)
    dist = np.linalg.norm(diff, axis=1)
    close = np.flatnonzero(dist < _MIN_DISTANCE)
    if close.size:
        i, j = pair_array[close[0]]
        raise ValueError(
            f"grasp points {i} and {j} coincide ({dist[close[0]]:.3g} m apart); "
            "e_ij of (6.53) is undefined"
        )
    e = diff / dist[:, None]  # (n, 3)
    n = pair_array.shape[0]
    v = np.zeros((p, 3, n))
    columns = np.arange(n)
    v[pair_array[:, 0], :, columns] = e
    v[pair_array[:, 1], :, columns] = -e
    return v.reshape(3 * p, n)


def force_transmission_matrices(positions) -> tuple[np.ndarray, np.ndarray]:
    """``(T_fᵀ, T_mᵀ)`` of (6.51), each (6, 3p): ``F^A = T_fᵀ f_H + T_mᵀ m_H`` (6.50).

    Args:
        positions: the grasp points relative to O, ``r_Hj − r_O`` in {W} [m], (p, 3). The moment
            of f_Hj about O is ``(r_Hj − r_O) × f_Hj``; the chapter's ``−[r_j×]`` uses the
            opposite vector r_j from the grasp point to O.
    """
    r = _check_positions(positions)
    p = r.shape[0]
    t_f = np.zeros((6, 3 * p))
    t_m = np.zeros((6, 3 * p))
    skew = np.zeros((p, 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -r[:, 2], r[:, 1], -r[:, 0]
    skew -= skew.transpose(0, 2, 1)
    t_f[:3] = np.tile(np.eye(3), (1, p))
    t_f[3:] = skew.transpose(1, 0, 2).reshape(3, 3 * p)
    t_m[3:] = np.tile(np.eye(3), (1, p))
    return t_f, t_m


def grasp_description_matrix(positions, pairs=None) -> np.ndarray:
    """The grasp description matrix 𝔾 of (6.56), (n + 3p + 6, 6p) for n linked pairs."""
    r = _check_positions(positions)
    p = r.shape[0]
    v_l = virtual_linkage_matrix(r, pairs)
    n = v_l.shape[1]
    t_f, t_m = force_transmission_matrices(r)
    g = np.zeros((6 + n + 3 * p, 6 * p))
    g[:6, : 3 * p] = t_f
    g[:6, 3 * p :] = t_m
    g[6 : 6 + n, : 3 * p] = np.linalg.pinv(v_l)
    g[6 + n :, 3 * p :] = np.eye(3 * p)
    return g


def virtual_linkage(positions, pairs=None) -> VirtualLinkage:
    """V_L, 𝔾, their ranks and the self-stress of the grasp points, (6.55)–(6.61)."""
    r = _check_positions(positions)
    p = r.shape[0]
    checked = _check_pairs(p, pairs)
    v_l = virtual_linkage_matrix(r, checked)
    _, singular_values, vt = np.linalg.svd(v_l)
    tolerance = max(v_l.shape) * np.finfo(float).eps * max(singular_values[0], 1.0)
    rank = int(np.sum(singular_values > tolerance))
    g = grasp_description_matrix(r, checked)
    return VirtualLinkage(
        pairs=checked,
        labels=tuple(_pair_label(i, j) for i, j in checked),
        V_L=v_l,
        rank=rank,
        self_stress=vt[rank:].T.copy(),
        G=g,
        G_rank=int(np.linalg.matrix_rank(g)),
    )


def solve_virtual_linkage(
    positions, wrench_applied, internal_magnitudes, moments, pairs=None
) -> tuple[np.ndarray, np.ndarray]:
    """The hand forces and moments of (6.57): ``[f_H; m_H] = 𝔾^+ [f^A; m^A; f^int; m_H]``.

    Args:
        positions: grasp points relative to O in {W} [m], (p, 3).
        wrench_applied: ``[f^A; m^A]`` at O in {W} [N, N·m], (6,).
        internal_magnitudes: f^int, one per linked pair [N], (n,).
        moments: m_Hj, the moment each hand applies [N·m], (p, 3).
        pairs: linked pairs; default all, in :func:`linkage_pairs` order.

    Returns:
        ``(f_H, m_H)``, each (p, 3).

    Raises:
        RankDeficientLinkageError: V_L has rank below the number of pairs (dependent internal
            forces, e.g. the square of (6.61)) or 𝔾 below 6p (hand forces not determined).
    """
    linkage = virtual_linkage(positions, pairs)
    p = linkage.V_L.shape[0] // 3
    n = linkage.V_L.shape[1]
    if linkage.rank < n:
        stress = linkage.self_stress[:, 0]
        stress = stress / stress[np.argmax(np.abs(stress))]
        shown = ", ".join(
            f"f{label} {c:+.3f}" for label, c in zip(linkage.labels, stress, strict=True)
        )
        raise RankDeficientLinkageError(
            f"V_L has rank {linkage.rank} < {n} linked pairs: the internal forces of these "
            f"{p} grasp points are dependent (6.61); the magnitudes ∝ ({shown}) produce no "
            "hand force. Link fewer pairs or use an internal-wrench basis (6.65) instead",
            rank=linkage.rank,
            expected=n,
        )
    if linkage.G_rank < 6 * p:
        raise RankDeficientLinkageError(
            f"the grasp description matrix 𝔾 has rank {linkage.G_rank} < 6p = {6 * p}: "
            "(6.57) does not determine the hand forces of these grasp points",
            rank=linkage.G_rank,
            expected=6 * p,
        )
    applied = as_finite_array(wrench_applied, (6,), "wrench_applied")
    magnitudes = as_finite_array(internal_magnitudes, (n,), "internal_magnitudes")
    hand_moments = as_finite_array(moments, (p, 3), "moments")
    rhs = np.concatenate([applied, magnitudes, hand_moments.ravel()])
    solution = np.linalg.pinv(linkage.G) @ rhs  # (6p,)
    return solution[: 3 * p].reshape(p, 3), solution[3 * p :].reshape(p, 3)
