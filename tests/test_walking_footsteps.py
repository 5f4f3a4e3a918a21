"""Tests of coop_envs.walking.footsteps: footstep data, step limits, the ZMP reference of a
sequence and the velocity-driven generator."""

import re

import numpy as np
import pytest

from coop_envs.walking.footsteps import (
    Foot,
    Footstep,
    StepLimits,
    SupportPhase,
    first_swing,
    footsteps_from_velocity,
    plan_segments,
    samples_in,
    wrap_angle,
    zmp_reference,
)

FEET = np.array([[0.0, -0.105, 0.0], [0.0, 0.105, 0.0]])


def test_footstep_validation_and_pose():
    step = Footstep(1, 0.2, 0.1, 0.3)
    assert step.foot is Foot.LEFT and step.foot.other is Foot.RIGHT
    np.testing.assert_array_equal(step.pose, [0.2, 0.1, 0.3])
    assert step.duration == pytest.approx(0.8)
    with pytest.raises(ValueError, match=re.escape("foot must be Foot.RIGHT (0) or Foot.LEFT (1)")):
        Footstep(2, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=re.escape("Footstep.x must be finite, got nan")):
        Footstep(Foot.LEFT, np.nan, 0.0, 0.0)
    with pytest.raises(ValueError, match=re.escape("Footstep durations must be positive")):
        Footstep(Foot.LEFT, 0.0, 0.0, 0.0, single_support=0.0)


def test_samples_in():
    assert samples_in(0.7, 0.005, "single_support") == 140
    with pytest.raises(
        ValueError,
        match=re.escape(
            "single_support 0.7013 s is not a whole number of control periods (0.005 s)"
        ),
    ):
        samples_in(0.7013, 0.005, "single_support")


def test_step_limits_clip_and_frames():
    limits = StepLimits()
    clipped = limits.clip([0.4, 0.05, 1.0], Foot.LEFT)
    np.testing.assert_allclose(clipped, [0.25, 0.17, 0.35])
    clipped = limits.clip([-0.4, 0.05, -1.0], Foot.RIGHT)  # a right foot must stay at −y
    np.testing.assert_allclose(clipped, [-0.15, -0.17, -0.35])
    np.testing.assert_allclose(limits.clip([0.1, -0.25, 0.1], Foot.RIGHT), [0.1, -0.25, 0.1])
    stance = np.array([1.0, 2.0, 0.7])
    relative = np.array([0.1, 0.21, 0.2])
    world = limits.to_world(stance, relative)
    np.testing.assert_allclose(limits.to_stance(stance, world), relative, atol=1e-12)
    expected_xy = stance[:2] + np.array(
        [0.1 * np.cos(0.7) - 0.21 * np.sin(0.7), 0.1 * np.sin(0.7) + 0.21 * np.cos(0.7)]
    )
    np.testing.assert_allclose(world[:2], expected_xy)
    with pytest.raises(
        ValueError, match=re.escape("StepLimits needs min_separation ≤ foot_separation")
    ):
        StepLimits(foot_separation=0.1)
    with pytest.raises(ValueError, match=re.escape("StepLimits.max_yaw must be finite and ≥ 0")):
        StepLimits(max_yaw=-0.1)


def test_zmp_reference_of_two_steps():
    steps = [Footstep(Foot.RIGHT, 0.2, -0.105, 0.0), Footstep(Foot.LEFT, 0.4, 0.105, 0.0)]
    ref = zmp_reference(FEET, steps, 0.005, final_double_support=0.2)
    assert ref.zmp.shape == (20 + 140 + 20 + 140 + 40, 2)
    # first double support: from the mid-point to the left (stance) sole, linearly
    np.testing.assert_allclose(ref.zmp[:20, 0], 0.0)
    np.testing.assert_allclose(ref.zmp[:20, 1], 0.105 * np.arange(1, 21) / 20)
    assert np.all(ref.phase[:20] == SupportPhase.DOUBLE)
    # single support on the left sole centre
    np.testing.assert_allclose(ref.zmp[20:160], [[0.0, 0.105]] * 140)
    assert np.all(ref.phase[20:160] == SupportPhase.LEFT)
    assert np.all(ref.stance_foot[:160] == Foot.LEFT)
    # transfer to the right footprint, single support there
    np.testing.assert_allclose(ref.zmp[179], [0.2, -0.105])
    np.testing.assert_allclose(ref.zmp[169], [0.1, 0.0])
    np.testing.assert_allclose(ref.zmp[180:320], [[0.2, -0.105]] * 140)
    assert np.all(ref.phase[180:320] == SupportPhase.RIGHT)
    # final double support to the mid-point of the final feet
    np.testing.assert_allclose(ref.zmp[-1], [0.3, 0.0])
    smooth = zmp_reference(FEET, steps, 0.005, transfer="smooth")
    np.testing.assert_allclose(smooth.zmp[9, 1], 0.105 * (3 * 0.5**2 - 2 * 0.5**3))
    with pytest.raises(
        ValueError, match=re.escape("transfer must be 'linear' or 'smooth', got 'cubic'")
    ):
        zmp_reference(FEET, steps, transfer="cubic")


def test_plan_segments_first_double_support_and_type_check():
    steps = [Footstep(Foot.RIGHT, 0.2, -0.105, 0.0)]
    segments = plan_segments(FEET, steps, 0.005, first_double_support=0.5)
    assert [s.samples for s in segments] == [100, 140, 20]
    assert segments[1].swing_foot is Foot.RIGHT
    np.testing.assert_allclose(segments[1].swing_start, FEET[0])
    assert plan_segments(FEET, [], 0.005) == []
    with pytest.raises(TypeError, match=re.escape("footsteps[0] must be a Footstep, got tuple")):
        plan_segments(FEET, [(0, 0.2, 0.0, 0.0)], 0.005)


def test_straight_steps_from_velocity():
    steps = footsteps_from_velocity(FEET, 0.2, 0.0, 6)
    assert len(steps) == 7
    assert [s.foot for s in steps] == [Foot.RIGHT, Foot.LEFT] * 3 + [Foot.RIGHT]
    xs = np.array([s.x for s in steps])
    np.testing.assert_allclose(xs[:6], 0.16 * np.arange(1, 7))  # L = v (0.7 + 0.1)
    assert xs[6] == pytest.approx(xs[5])  # closing step: feet side by side
    np.testing.assert_allclose([s.y for s in steps], [-0.105, 0.105] * 3 + [-0.105])
    fast = footsteps_from_velocity(FEET, 1.0, 0.0, 3, close=False)
    np.testing.assert_allclose([s.x for s in fast], [0.25, 0.5, 0.75])  # clipped to max_forward
    back = footsteps_from_velocity(FEET, -1.0, 0.0, 2, close=False)
    np.testing.assert_allclose([s.x for s in back], [-0.15, -0.3])
    with pytest.raises(
        ValueError, match=re.escape("steps must be a non-negative integer, got 1.5")
    ):
        footsteps_from_velocity(FEET, 0.1, 0.0, 1.5)


def test_turning_steps_from_velocity_respect_limits():
    limits = StepLimits()
    steps = footsteps_from_velocity(FEET, 0.1, 0.3, 10)
    assert steps[0].foot is Foot.LEFT  # a left turn opens with the left foot
    yaws = np.array([s.yaw for s in steps])
    np.testing.assert_allclose(np.diff(yaws[:10]), 0.24)  # ω (0.7 + 0.1)
    feet = FEET.copy()
    for step in steps:
        relative = limits.to_stance(feet[step.foot.other], step.pose)
        np.testing.assert_allclose(limits.clip(relative, step.foot), relative, atol=1e-12)
        feet[step.foot] = step.pose
    # ends with the feet side by side at the final heading, 0.21 m apart
    assert feet[0, 2] == pytest.approx(feet[1, 2])
    across = feet[1, :2] - feet[0, :2]
    assert np.linalg.norm(across) == pytest.approx(0.21)
    assert across @ [np.cos(feet[0, 2]), np.sin(feet[0, 2])] == pytest.approx(0.0, abs=1e-12)
    spin = footsteps_from_velocity(FEET, 0.0, 5.0, 2, close=False)
    np.testing.assert_allclose([s.yaw for s in spin], [0.35, 0.7])  # clipped to max_yaw


def test_first_swing_puts_the_stance_foot_further_along_the_side():
    side = np.array([0.0, 1.0])
    facing_plus_x = np.array([[0.0, -0.1, 0.0], [0.0, 0.1, 0.0]])  # right foot at −y
    facing_minus_x = np.array([[0.0, 0.1, np.pi], [0.0, -0.1, np.pi]])  # right foot at +y
    # the stance foot is the one on the +y side: the other swings
    assert first_swing(facing_plus_x, side) is Foot.RIGHT
    assert first_swing(facing_minus_x, side) is Foot.LEFT
    assert first_swing(facing_plus_x, -3.0 * side) is Foot.LEFT  # any length, either sign
    # a robot rotated by 30°: the projection, not the y coordinate, decides
    yaw = np.deg2rad(30.0)
    lateral = np.array([-np.sin(yaw), np.cos(yaw)])
    feet = np.array([[*(-0.1 * lateral), yaw], [*(0.1 * lateral), yaw]])
    assert first_swing(feet, lateral) is Foot.RIGHT
    assert first_swing(feet, -lateral) is Foot.LEFT
    # no side, or feet level along it (a robot facing along it): no choice
    assert first_swing(facing_plus_x, None) is None
    facing_plus_y = np.array([[0.1, 0.0, np.pi / 2], [-0.1, 0.004, np.pi / 2]])
    assert first_swing(facing_plus_y, side) is None


def test_wrap_angle():
    np.testing.assert_allclose(
        wrap_angle([np.pi + 0.1, -np.pi - 0.1, 0.3]), [-np.pi + 0.1, np.pi - 0.1, 0.3]
    )
