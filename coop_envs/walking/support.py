"""Support polygon of rectangular soles and the ZMP margin of docs/design.md.

The support polygon is the convex hull of the soles in contact (single support: one rectangle;
double support: the hull of both). The ZMP margin is the signed distance from a point to the
polygon's boundary [m], positive inside: the ZMP stability margin reported per robot and episode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop_envs._validation import ShapeError, as_finite_array

__all__ = [
    "SoleGeometry",
    "convex_hull",
    "signed_distance",
    "sole_corners",
    "support_polygon",
    "zmp_margin",
]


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


def _corner_rows(poses: np.ndarray, sole: SoleGeometry) -> list[list[float]]:
    """Corners of the soles at the (k, 3) poses as Python floats, counter-clockwise per sole
    (4k rows ``[x, y]``). Corner c of a sole at ``[x, y, ψ]`` is ``(x, y) + R(ψ) h_c`` with h_c
    the half-extents; the trigonometry is numpy's, the rest plain IEEE arithmetic."""
    length, width = 0.5 * sole.length, 0.5 * sole.width
    halves = ((length, -width), (length, width), (-length, width), (-length, -width))
    rows = []
    for (x, y, _), c, s in zip(
        poses.tolist(), np.cos(poses[:, 2]).tolist(), np.sin(poses[:, 2]).tolist(), strict=True
    ):
        for hx, hy in halves:
            rows.append([x + (c * hx + -s * hy), y + (s * hx + c * hy)])
    return rows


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
    corners = np.array(_corner_rows(p, sole)).reshape(-1, 4, 2)
    return corners[0] if single else corners


def _hull_rows(points: list[list[float]]) -> list[list[float]]:
    """Andrew's monotone chain on Python floats: the CCW hull, collinear points dropped."""
    # Python floats: the same IEEE arithmetic as on array elements, at a fraction of the cost
    pts = sorted(points)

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
    return lower[:-1] + upper[:-1]


def convex_hull(points) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain), collinear points dropped.

    Args:
        points: (n, 2), n ≥ 3 and not all collinear.

    Returns:
        (m, 2) hull vertices, counter-clockwise, starting at the lowest-x (then lowest-y) point.
    """
    pts = as_finite_array(points, (None, 2), "points")
    hull = np.array(_hull_rows(pts.tolist()))
    if hull.shape[0] < 3:
        raise ValueError("points must span an area: the convex hull of collinear points is empty")
    return hull


def _polygon_rows(poses: np.ndarray, in_contact, sole: SoleGeometry) -> list[list[float]]:
    corners = _corner_rows(poses[np.asarray(in_contact, dtype=bool)], sole)
    return corners if len(corners) == 4 else _hull_rows(corners)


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
    sole = SoleGeometry() if sole is None else sole
    polygon = _polygon_rows(p, contact, sole)
    if len(polygon) < 3:
        raise ValueError("points must span an area: the convex hull of collinear points is empty")
    return np.array(polygon)


def _distance_rows(x: float, y: float, vertices: list[list[float]]) -> float:
    """Signed distance from (x, y) to the CCW polygon's boundary, positive inside (floats)."""
    best = float("inf")
    inside = True
    m = len(vertices)
    for k in range(m):
        vx, vy = vertices[k]
        wx, wy = vertices[k + 1 if k + 1 < m else 0]
        ex, ey = wx - vx, wy - vy
        rx, ry = x - vx, y - vy
        t = (rx * ex + ry * ey) / (ex * ex + ey * ey)
        t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
        gx, gy = rx - t * ex, ry - t * ey
        best = min(best, gx * gx + gy * gy)
        if ex * ry - ey * rx < 0.0:
            inside = False
    distance = float(np.sqrt(best))
    return distance if inside else -distance


def zmp_margin(point, poses, in_contact, sole: SoleGeometry) -> float:
    """Signed distance [m] from ``point`` (2,) to the support polygon of the soles at ``poses``
    (n, 3) in contact: :func:`signed_distance` of :func:`support_polygon`, for a control loop
    (no checks: finite arrays of the right shapes and at least one sole in contact)."""
    return _distance_rows(float(point[0]), float(point[1]), _polygon_rows(poses, in_contact, sole))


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
    vertices = v.tolist()
    result = np.array([_distance_rows(x, y, vertices) for x, y in q.tolist()])
    return float(result[0]) if single else result
