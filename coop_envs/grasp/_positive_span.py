"""Whether a finite set of vectors positively spans R^n — the core test of both closures.

Vectors ``v_1 … v_N`` positively span R^n iff they span R^n and some *strictly* positive
combination vanishes, ``Σ α_i v_i = 0`` with all ``α_i > 0`` (Steinitz; equivalently, the
origin lies in the interior of their convex hull). First-order form closure (6.16) asks this
of the gap-Jacobian rows, force closure (6.21) of the primitive contact wrenches.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

# Relative tolerance on singular values when deciding that the vectors span R^n.
RANK_TOLERANCE = 1e-9
# Largest ratio between the weights of the vanishing combination: a combination that needs
# weights further apart than this is numerically on the boundary and counts as none.
WEIGHT_RATIO = 1e6


def rank(vectors: np.ndarray) -> int:
    """Numerical rank of an (n, N) matrix, singular values below 1e-9 of the largest dropped."""
    if vectors.size == 0:
        return 0
    singular = np.linalg.svd(vectors, compute_uv=False)
    if singular[0] == 0.0:
        return 0
    return int(np.sum(singular > RANK_TOLERANCE * singular[0]))


def positively_spans(vectors: np.ndarray) -> bool:
    """Whether the columns of ``vectors`` (n, N) positively span R^n.

    Columns are scaled to unit length first (positive scaling changes nothing) so that the LP
    ``find 1 ≤ α ≤ 1e6 with V α = 0`` is well conditioned; zero columns are dropped. The cap
    on α makes a vanishing combination that exists only with weights more than 1e6 apart (the
    origin within ~1e-6 of the hull boundary) count as none.
    """
    n = vectors.shape[0]
    norms = np.linalg.norm(vectors, axis=0)
    keep = norms > 0.0
    if not np.any(keep):
        return False
    unit = vectors[:, keep] / norms[keep]
    if rank(unit) < n:
        return False
    count = unit.shape[1]
    result = linprog(
        np.zeros(count),
        A_eq=unit,
        b_eq=np.zeros(n),
        bounds=[(1.0, WEIGHT_RATIO)] * count,
        method="highs",
    )
    return bool(result.status == 0)
