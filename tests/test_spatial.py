"""Tests of coop_envs.spatial: group axioms, round trips, limits, transforms and bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coop_envs._validation import ShapeError
from coop_envs.spatial import (
    InvalidRotationError,
    check_rotation,
    cross3,
    pose_error,
    skew,
    small_displacement,
    so3_exp,
    so3_exp_many,
    so3_log,
    so3_log_many,
    twist_transform,
    vee,
    wrench_transform,
    wrenches_to_point,
)

finite = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False)
vectors = st.tuples(finite, finite, finite).map(np.array)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def axis_angle(axis, angle) -> np.ndarray:
    """Rodrigues written independently of so3_exp, for cross-checks."""
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@given(vectors, vectors)
def test_skew_is_cross_product(v, w):
    np.testing.assert_allclose(skew(v) @ w, np.cross(v, w), atol=1e-12)


@given(vectors)
def test_vee_inverts_skew(v):
    np.testing.assert_array_equal(vee(skew(v)), v)


def test_vee_rejects_non_skew_matrix():
    with pytest.raises(ValueError, match=r"matrix must be skew-symmetric \(M = −Mᵀ\)"):
        vee(np.eye(3))


@settings(max_examples=200)
@given(vectors)
def test_exp_is_a_rotation_and_log_inverts_it(v):
    norm = np.linalg.norm(v)
    phi = v if norm < np.pi - 1e-6 else v / norm * (np.pi - 1e-6) * 0.999
    rotation = so3_exp(phi)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(so3_log(rotation), phi, atol=1e-9)


def test_log_of_identity_is_exactly_zero():
    np.testing.assert_array_equal(so3_log(np.eye(3)), np.zeros(3))


@pytest.mark.parametrize("angle", [1e-12, 1e-9, 1e-6, 1e-5, 9.9e-5, 1e-4, 1.01e-4, 1e-3])
def test_log_near_identity_is_exact(angle):
    axis = np.array([0.3, -0.5, 0.8])
    axis /= np.linalg.norm(axis)
    rotation = axis_angle(axis, angle)
    np.testing.assert_allclose(so3_log(rotation), angle * axis, rtol=1e-9, atol=1e-18)


@pytest.mark.parametrize("gap", [0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-4, 9.9e-4, 1.1e-3, 1e-2])
def test_log_near_pi_recovers_axis_and_angle(gap):
    rng = np.random.default_rng(7)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = np.pi - gap
        phi = so3_log(axis_angle(axis, angle))
        assert np.linalg.norm(phi) == pytest.approx(angle, abs=1e-9)
        if gap > 0:
            np.testing.assert_allclose(phi, angle * axis, atol=1e-8)
        else:  # at π both ±π n are logarithms
            distances = [np.linalg.norm(phi - np.pi * axis), np.linalg.norm(phi + np.pi * axis)]
            assert min(distances) < 1e-8
        np.testing.assert_allclose(so3_exp(phi), axis_angle(axis, angle), atol=1e-9)


def test_log_matches_chapter_formula_6_35_in_the_regular_range():
    rng = np.random.default_rng(3)
    for _ in range(50):
        r = random_rotation(rng)
        t = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
        magnitude = np.arctan2(np.linalg.norm(t), np.trace(r) - 1)
        if magnitude > np.pi - 1e-2:
            continue
        np.testing.assert_allclose(so3_log(r), magnitude * t / np.linalg.norm(t), atol=1e-12)


def test_check_rotation_rejects_reflection_and_scaling():
    with pytest.raises(InvalidRotationError, match=r"det R = -1; expected an orthonormal matrix"):
        check_rotation(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidRotationError, match=r"rotation is not a rotation matrix"):
        check_rotation(2 * np.eye(3))
    with pytest.raises(ShapeError, match=r"rotation must have shape \(3, 3\), got \(3,\)"):
        check_rotation(np.ones(3))
    with pytest.raises(ValueError, match="rotation must be finite, got NaN or inf"):
        check_rotation(np.full((3, 3), np.nan))


def test_so3_log_rejects_non_rotation():
    with pytest.raises(InvalidRotationError):
        so3_log(np.ones((3, 3)))


def test_small_displacement_6_31_to_6_36():
    rotation = axis_angle([0, 0, 1], 0.2)
    rotation_new = axis_angle([1, 1, 0], 0.3) @ rotation
    dx = small_displacement([1, 2, 3], rotation, [1.5, 2, 2], rotation_new)
    np.testing.assert_allclose(dx[:3], [0.5, 0, -1])
    np.testing.assert_allclose(dx[3:], 0.3 * np.array([1, 1, 0]) / np.sqrt(2), atol=1e-12)


def test_pose_error_is_body_frame_version_of_small_displacement():
    rng = np.random.default_rng(11)
    rotation, rotation_des = random_rotation(rng), random_rotation(rng)
    world = small_displacement(np.zeros(3), rotation, np.ones(3), rotation_des)
    body = pose_error(np.zeros(3), rotation, np.ones(3), rotation_des)
    np.testing.assert_allclose(body[:3], world[:3])
    np.testing.assert_allclose(body[3:], rotation.T @ world[3:], atol=1e-10)
    np.testing.assert_allclose(rotation @ so3_exp(body[3:]), rotation_des, atol=1e-10)


def test_twist_transform_matches_rigid_body_velocity_by_finite_differences():
    """(6.2): the contact-frame twist equals the time derivative of the moving contact point."""
    rng = np.random.default_rng(5)
    rotation_d, offset = random_rotation(rng), rng.normal(size=3)
    twist = rng.normal(size=6)  # [v_O; ω_O] in {W}
    h = 1e-6

    def contact_point(t):  # the body point that sits at O + offset at t = 0
        return twist[:3] * t + so3_exp(twist[3:] * t) @ offset

    velocity_world = (contact_point(h) - contact_point(-h)) / (2 * h)
    twist_d = twist_transform(rotation_d, offset) @ twist
    np.testing.assert_allclose(twist_d[:3], rotation_d.T @ velocity_world, atol=1e-8)
    np.testing.assert_allclose(twist_d[3:], rotation_d.T @ twist[3:], atol=1e-12)


def test_wrench_transform_is_power_dual_of_twist_transform():
    """(6.11), (6.38): Vᵀ F is the same at O in {W} and at H in {H}."""
    rng = np.random.default_rng(9)
    rotation_h, offset = random_rotation(rng), rng.normal(size=3)
    wrench_h, twist_o = rng.normal(size=6), rng.normal(size=6)
    wrench_o = wrench_transform(rotation_h, offset) @ wrench_h
    twist_h = twist_transform(rotation_h, offset) @ twist_o
    assert twist_o @ wrench_o == pytest.approx(twist_h @ wrench_h, rel=1e-12)
    np.testing.assert_allclose(wrench_o[:3], rotation_h @ wrench_h[:3], atol=1e-12)
    np.testing.assert_allclose(
        wrench_o[3:], rotation_h @ wrench_h[3:] + np.cross(offset, rotation_h @ wrench_h[:3])
    )


def test_wrenches_to_point_matches_per_wrench_transform():
    rng = np.random.default_rng(2)
    rotations = np.stack([random_rotation(rng) for _ in range(5)])
    offsets, wrenches = rng.normal(size=(5, 3)), rng.normal(size=(5, 6))
    expected = np.stack(
        [wrench_transform(r, o) @ w for r, o, w in zip(rotations, offsets, wrenches, strict=True)]
    )
    np.testing.assert_allclose(wrenches_to_point(rotations, offsets, wrenches), expected)
    with pytest.raises(ShapeError, match=r"offsets must have shape \(5, 3\), got \(4, 3\)"):
        wrenches_to_point(rotations, offsets[:4], wrenches)
    with pytest.raises(ShapeError, match=r"rotations must have shape \(p, 3, 3\), got \(3, 3\)"):
        wrenches_to_point(rotations[0], offsets, wrenches)


def test_batched_exp_and_log_match_the_single_versions():
    rng = np.random.default_rng(4)
    axes = rng.normal(size=(40, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate(
        [
            [0.0, 1e-9, 5e-5, 2e-4],
            rng.uniform(0, np.pi, 32),
            np.pi - np.array([1e-9, 1e-5, 5e-4, 2e-3]),
        ]
    )
    phis = axes * angles[:, None]
    rotations = so3_exp_many(phis)
    for phi, rotation in zip(phis, rotations, strict=True):
        np.testing.assert_allclose(rotation, so3_exp(phi), atol=1e-14)
    logs = so3_log_many(rotations)
    for log, rotation in zip(logs, rotations, strict=True):
        np.testing.assert_allclose(log, so3_log(rotation), atol=1e-12)
    np.testing.assert_allclose(logs, phis, atol=1e-8)
    with pytest.raises(ShapeError, match=r"rotations must have shape \(n, 3, 3\), got \(3, 3\)"):
        so3_log_many(np.eye(3))


def test_cross3_is_np_cross_bit_for_bit():
    rng = np.random.default_rng(4)
    for shape_a, shape_b in (((3,), (3,)), ((5, 3), (5, 3)), ((5, 3), (3,)), ((2, 4, 3), (4, 3))):
        a = rng.normal(size=shape_a) * 10.0 ** rng.integers(-8, 8, size=shape_a)
        b = rng.normal(size=shape_b)
        got = cross3(a, b)
        assert got.shape == np.cross(a, b).shape
        np.testing.assert_array_equal(got, np.cross(a, b))


def test_rotation_check_rejects_a_reflection():
    with pytest.raises(InvalidRotationError, match=r"det R = -1;"):
        check_rotation(np.diag([1.0, 1.0, -1.0]))
