"""Support polygon of rectangular soles and the ZMP margin of docs/design.md.

The support polygon is the convex hull of the soles in contact (single support: one rectangle;
double support: the hull of both). The ZMP margin is the signed distance from a point to the
polygon's boundary [m], positive inside: the ZMP stability margin reported per robot and episode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array

__all__ = ["SoleGeometry", "convex_hull", "signed_distance", "sole_corners", "support_polygon"]


@dataclass(frozen=True)
class SoleGeometry:
    """A rectangular sole centred on the foot frame's ground point.

    Attributes:
        length: along the foot's x axis [m] (HRP-2: 0.217).
        width: along the foot's y axis [m] (HRP-2: 0.138).
    """

    length: float = 0.217
    width: float = 0.138

    def __post_init__(self) -> None:
        for name in ("length", "width"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"SoleGeometry.{name} must be finite and > 0 m, got {value}")


def sole_corners(poses, sole: SoleGeometry | None = None) -> np.ndarray:
    """Corners of the soles at planar poses ``[x, y, ψ]``, counter-clockwise.

    Args:
        poses: (n, 3) or (3,) sole-centre poses in {W} [m, m, rad].

    Returns:
        (n, 4, 2) corners [m] ((4, 2) for a single (3,) pose).
    """
    sole = SoleGeometry() if sole is None else sole
    array = np.asarray(poses, dtype=float)
    single = array.ndim == 1
    p = as_finite_array(array[None] if single else array, (None, 3), "poses")
    half = 0.5 * np.array(
        [
            [sole.length, -sole.width],
            [sole.length, sole.width],
            [-sole.length, sole.width],
            [-sole.length, -sole.width],
        ]
    )  # (4, 2) in the sole frame
    cos, sin = np.cos(p[:, 2]), np.sin(p[:, 2])
    rot = np.stack([np.stack([cos, -sin], -1), np.stack([sin, cos], -1)], -2)  # (n, 2, 2)
    corners = p[:, None, :2] + np.einsum("nij,cj->nci", rot, half)
    return corners[0] if single else corners


def convex_hull(points) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain), collinear points dropped.

    Args:
        points: (n, 2), n ≥ 3 and not all collinear.

    Returns:
        (m, 2) hull vertices, counter-clockwise, starting at the lowest-x (then lowest-y) point.
    """
    pts = as_finite_array(points, (None, 2), "points")
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    # Python floats: the same IEEE arithmetic as on array elements, at a fraction of the cost
    pts = pts[order].tolist()

    def half_hull(sequence: list) -> list:
        chain: list = []
        for point in sequence:
            while len(chain) >= 2:
                o, a = chain[-2], chain[-1]
                cross = (a[0] - o[0]) * (point[1] - o[1]) - (a[1] - o[1]) * (point[0] - o[0])
                if cross > 1e-15:
                    break
                chain.pop()
            chain.append(point)
        return chain

    lower = half_hull(pts)
    upper = half_hull(pts[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    if hull.shape[0] < 3:
        raise ValueError("points must span an area: the convex hull of collinear points is empty")
    return hull


def support_polygon(poses, in_contact=(True, True), sole: SoleGeometry | None = None) -> np.ndarray:
    """The support polygon of the soles in contact, counter-clockwise vertices (m, 2) [m].

    Args:
        poses: (2, 3) planar poses of the right and left sole centres, or (n, 3) for n soles.
        in_contact: (n,) booleans, which soles touch the ground (at least one).
        sole: the sole rectangle; default HRP-2's.
    """
    p = as_finite_array(poses, (None, 3), "poses")
    contact = np.asarray(in_contact, dtype=bool)
    if contact.shape != (p.shape[0],):
        raise ShapeError(f"in_contact must have shape ({p.shape[0]},), got {contact.shape}")
    if not contact.any():
        raise ValueError("in_contact has no sole on the ground; the support polygon is empty")
    corners = sole_corners(p[contact], sole)  # (k, 4, 2)
    if corners.shape[0] == 1:
        return corners[0]
    return convex_hull(corners.reshape(-1, 2))


def signed_distance(points, polygon) -> np.ndarray:
    """Signed distance from points to the boundary of a convex polygon, positive inside [m].

    Args:
        points: (n, 2) or (2,) points [m].
        polygon: (m, 2) vertices of a convex polygon, counter-clockwise (as
            :func:`support_polygon` returns).

    Returns:
        (n,) distances (a float for a single (2,) point).

    Raises:
        ValueError: the polygon is not counter-clockwise (its signed area is ≤ 0).
    """
    array = np.asarray(points, dtype=float)
    single = array.ndim == 1
    q = as_finite_array(array[None] if single else array, (None, 2), "points")
    v = as_finite_array(polygon, (None, 2), "polygon")
    if v.shape[0] < 3:
        raise ShapeError(f"polygon must have at least 3 vertices, got {v.shape[0]}")
    edge = np.concatenate((v[1:], v[:1])) - v  # (m, 2): to the next vertex
    area = 0.5 * np.sum(v[:, 0] * edge[:, 1] - v[:, 1] * edge[:, 0])
    if area <= 0.0:
        raise ValueError(
            f"polygon must be counter-clockwise with positive area, got signed area {area:.3g} m²"
        )
    rel_x = q[:, :1] - v[:, 0]  # (n, m)
    rel_y = q[:, 1:] - v[:, 1]
    edge_x, edge_y = edge[:, 0], edge[:, 1]  # (m,)
    t = np.clip((rel_x * edge_x + rel_y * edge_y) / (edge_x * edge_x + edge_y * edge_y), 0.0, 1.0)
    gap_x = rel_x - t * edge_x  # from the closest point on each edge
    gap_y = rel_y - t * edge_y
    distance = np.sqrt((gap_x * gap_x + gap_y * gap_y).min(axis=1))
    inside = ((edge_x * rel_y - edge_y * rel_x) >= 0.0).all(axis=1)
    result = np.where(inside, distance, -distance)
    return float(result[0]) if single else result
