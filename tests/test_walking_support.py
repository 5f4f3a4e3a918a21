"""Tests of coop_envs.walking.support against hand-computed margins."""

import re

import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.walking.support import (
    SoleGeometry,
    convex_hull,
    signed_distance,
    sole_corners,
    support_polygon,
)

HALF_L, HALF_W = 0.1085, 0.069  # HRP-2 sole 0.217 × 0.138 m


def test_single_sole_inside_outside_corner():
    polygon = support_polygon([[0.0, 0.0, 0.0], [5.0, 5.0, 0.0]], [True, False])
    assert polygon.shape == (4, 2)
    points = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0], [0.0, -0.1], [0.2085, 0.169]])
    expected = [HALF_W, HALF_L - 0.1, -(0.2 - HALF_L), -(0.1 - HALF_W), -np.hypot(0.1, 0.1)]
    np.testing.assert_allclose(signed_distance(points, polygon), expected, atol=1e-12)
    assert signed_distance([HALF_L, 0.0], polygon) == pytest.approx(0.0, abs=1e-15)


def test_rotated_sole():
    polygon = sole_corners([1.0, 2.0, np.pi / 2])  # the sole's length now lies along y
    np.testing.assert_allclose(polygon.min(0), [1.0 - HALF_W, 2.0 - HALF_L])
    assert signed_distance([1.0, 2.1], polygon) == pytest.approx(HALF_L - 0.1)
    assert signed_distance([1.1, 2.0], polygon) == pytest.approx(HALF_W - 0.1)
    tilted = sole_corners([0.0, 0.0, np.pi / 4])
    # a point on the sole's x axis at 0.2 m: outside by 0.2 − HALF_L
    point = 0.2 * np.array([np.cos(np.pi / 4), np.sin(np.pi / 4)])
    assert signed_distance(point, tilted) == pytest.approx(-(0.2 - HALF_L))


def test_double_support_side_by_side_and_staggered():
    polygon = support_polygon([[0.0, -0.105, 0.0], [0.0, 0.105, 0.0]])
    assert polygon.shape == (4, 2)  # inner corners drop out of the hull
    assert signed_distance([0.0, 0.0], polygon) == pytest.approx(HALF_L)
    assert signed_distance([0.0, 0.15], polygon) == pytest.approx(0.105 + HALF_W - 0.15)
    staggered = support_polygon([[0.0, -0.105, 0.0], [0.2, 0.105, 0.0]])
    assert staggered.shape == (6, 2)
    # the slanted edge from (0.1085, −0.174) to (0.3085, 0.036), direction (0.2, 0.21)
    slanted = ((0.1085 - 0.1) * 0.21 + 0.174 * 0.2) / np.hypot(0.2, 0.21)
    assert signed_distance([0.1, 0.0], staggered) == pytest.approx(slanted, rel=1e-12)


def test_vectorised_matches_single_points_and_hull_is_ccw():
    rng = np.random.default_rng(3)
    polygon = support_polygon([[0.0, -0.1, 0.2], [0.15, 0.12, -0.3]], sole=SoleGeometry(0.2, 0.1))
    edges = np.roll(polygon, -1, axis=0) - polygon
    cross = (
        edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1]
        - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    )
    assert np.all(cross > 0.0)  # strictly convex, counter-clockwise
    points = rng.uniform(-0.4, 0.4, size=(200, 2))
    batch = signed_distance(points, polygon)
    singles = [signed_distance(p, polygon) for p in points]
    np.testing.assert_allclose(batch, singles)
    assert (batch > 0).any() and (batch < 0).any()
    # a distance is 1-Lipschitz in the point
    moved = signed_distance(points + np.array([0.01, 0.0]), polygon)
    assert np.all(np.abs(moved - batch) <= 0.01 + 1e-12)


def test_convex_hull_drops_interior_and_collinear_points():
    square = [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.5, 0.0], [1.0, 0.5]]
    np.testing.assert_allclose(convex_hull(square), [[0, 0], [1, 0], [1, 1], [0, 1]])
    with pytest.raises(ValueError, match=re.escape("points must span an area")):
        convex_hull([[0, 0], [1, 1], [2, 2]])


def test_bad_input_messages():
    polygon = sole_corners([0.0, 0.0, 0.0])
    with pytest.raises(
        ValueError, match=re.escape("polygon must be counter-clockwise with positive area")
    ):
        signed_distance([0.0, 0.0], polygon[::-1])
    with pytest.raises(ValueError, match=re.escape("in_contact has no sole on the ground")):
        support_polygon([[0.0, 0.0, 0.0], [0.0, 0.2, 0.0]], [False, False])
    with pytest.raises(ShapeError, match=re.escape("in_contact must have shape (2,), got (3,)")):
        support_polygon([[0.0, 0.0, 0.0], [0.0, 0.2, 0.0]], [True, True, False])
    with pytest.raises(ValueError, match=re.escape("SoleGeometry.width must be finite and > 0 m")):
        SoleGeometry(width=0.0)
