"""Tests of coop_envs.walking.swing: boundary conditions, apex height, finite differences."""

import re

import numpy as np
import pytest

from coop_envs.walking.swing import SwingConfig, swing_trajectory

START = np.array([0.0, -0.105, 0.0, 0.0])
END = np.array([0.32, -0.08, 0.0, 0.3])


def test_boundary_conditions_soft_lift_off_and_touch_down():
    sample = swing_trajectory(START, END, 0.7, [0.0, 1.0])
    np.testing.assert_allclose(sample.position[0], START[:3], atol=1e-15)
    np.testing.assert_allclose(sample.position[1], END[:3], atol=1e-15)
    np.testing.assert_allclose(sample.yaw, [0.0, 0.3])
    np.testing.assert_allclose(sample.velocity, 0.0, atol=1e-15)
    np.testing.assert_allclose(sample.acceleration, 0.0, atol=1e-13)
    np.testing.assert_allclose(sample.yaw_rate, 0.0, atol=1e-15)


def test_apex_is_the_clearance():
    tau = np.linspace(0.0, 1.0, 2001)
    for clearance in (0.05, 0.07):
        sample = swing_trajectory(START, END, 0.7, tau, SwingConfig(clearance))
        assert sample.position[:, 2].max() == pytest.approx(clearance, rel=1e-12)
        assert tau[np.argmax(sample.position[:, 2])] == pytest.approx(0.5)
        assert sample.position[:, 2].min() >= 0.0


def test_derivatives_match_finite_differences():
    duration = 0.7
    tau = np.linspace(0.0, 1.0, 7001)
    dt = duration * (tau[1] - tau[0])
    sample = swing_trajectory(START, END, duration, tau)
    velocity_fd = np.gradient(sample.position, dt, axis=0, edge_order=2)
    acceleration_fd = np.gradient(sample.velocity, dt, axis=0, edge_order=2)
    yaw_rate_fd = np.gradient(sample.yaw, dt, edge_order=2)
    np.testing.assert_allclose(sample.velocity, velocity_fd, atol=1e-5)
    np.testing.assert_allclose(sample.acceleration, acceleration_fd, atol=1e-3)
    np.testing.assert_allclose(sample.yaw_rate, yaw_rate_fd, atol=1e-5)
    # horizontal motion is monotonic along the straight line (no overshoot)
    assert np.all(np.diff(sample.position[:, 0]) >= 0.0)


def test_yaw_takes_the_short_way_and_rotations_are_about_z():
    start = np.array([0.0, 0.0, 0.0, 3.0])
    end = np.array([0.1, 0.0, 0.0, -3.0])
    sample = swing_trajectory(start, end, 0.7, np.linspace(0.0, 1.0, 101))
    travelled = np.sum(np.abs(np.diff(np.unwrap(sample.yaw))))
    assert travelled == pytest.approx(2 * np.pi - 6.0)
    assert np.all(sample.yaw_rate >= 0.0)  # from 3 rad up through π to −3 rad
    rot = sample.rotation
    np.testing.assert_allclose(
        rot @ rot.transpose(0, 2, 1), np.broadcast_to(np.eye(3), rot.shape), atol=1e-15
    )
    np.testing.assert_allclose(np.arctan2(rot[:, 1, 0], rot[:, 0, 0]), sample.yaw, atol=1e-12)
    np.testing.assert_allclose(rot[:, :, 2], [[0.0, 0.0, 1.0]] * 101)


def test_bad_input_messages():
    with pytest.raises(
        ValueError, match=re.escape("tau must lie in [0, 1], got values in [-0.1, 0.5]")
    ):
        swing_trajectory(START, END, 0.7, [-0.1, 0.5])
    with pytest.raises(
        ValueError, match=re.escape("duration must be a positive time in s, got 0.0")
    ):
        swing_trajectory(START, END, 0.0, [0.5])
    with pytest.raises(
        ValueError, match=re.escape("SwingConfig.clearance must be finite and ≥ 0 m")
    ):
        SwingConfig(-0.01)
    with pytest.raises(ValueError, match=re.escape("start must have shape (4,), got (3,)")):
        swing_trajectory(START[:3], END, 0.7, [0.5])
