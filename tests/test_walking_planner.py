"""Tests of coop_envs.walking.planner: the on-line footstep planner of §6.4.1."""

import itertools
import re

import numpy as np
import pytest

from coop_envs.walking.footsteps import Foot, StepLimits, planar_rotation
from coop_envs.walking.planner import (
    FootstepPlanner,
    PlannerConfig,
    predict_planar_pose,
    reference_pose_from_hands,
)

FEET = np.array([[0.0, -0.105, 0.0], [0.0, 0.105, 0.0]])


def walk(planner: FootstepPlanner, feet, target, max_steps: int = 60):
    """Execute the planner's first footstep at every touch-down, as the gait would."""
    feet = np.array(feet, dtype=float)
    walking, last, executed = False, None, []
    for _ in range(max_steps):
        steps = planner.plan(feet, target, walking, last)
        assert len(steps) <= planner.config.lookahead
        if not steps:
            return feet, executed
        step = steps[0]
        executed.append((feet[step.foot.other].copy(), step))
        feet[step.foot] = step.pose
        walking, last = True, step.foot
    raise AssertionError("the planner did not stop")


def test_reference_pose_from_hands():
    np.testing.assert_allclose(
        reference_pose_from_hands([0.4, -0.2, 1.0], [0.4, 0.2, 1.1]), [0.4, 0.0, 0.0]
    )
    # a robot facing +y has its left hand at −x
    np.testing.assert_allclose(
        reference_pose_from_hands([1.2, 0.5, 1.0], [0.8, 0.5, 1.0]), [1.0, 0.5, np.pi / 2]
    )
    with pytest.raises(ValueError, match=re.escape("right_hand and left_hand coincide")):
        reference_pose_from_hands([0.4, 0.0, 1.0], [0.4, 0.0, 0.8])


def test_from_grasp_records_offsets():
    reference = np.array([0.45, 0.02, 0.1])
    planner = FootstepPlanner.from_grasp(reference, FEET)
    np.testing.assert_allclose(planner.desired_feet(reference), FEET, atol=1e-15)
    errors = planner.errors(FEET, reference)
    np.testing.assert_allclose(errors.position, 0.0, atol=1e-15)
    # moving the reference frame by δ moves both desired feet by δ
    moved = planner.desired_feet(reference + np.array([0.1, -0.05, 0.0]))
    np.testing.assert_allclose(moved[:, :2] - FEET[:, :2], [[0.1, -0.05]] * 2)
    turned = planner.errors(FEET, reference + np.array([0.0, 0.0, 0.2]))
    np.testing.assert_allclose(turned.yaw, 0.2)


def test_starts_and_stops_at_thresholds_with_hysteresis():
    planner = FootstepPlanner(PlannerConfig(start_position=0.05, stop_position=0.02))
    assert planner.plan(FEET, [0.04, 0.0, 0.0], walking=False) == []
    assert len(planner.plan(FEET, [0.06, 0.0, 0.0], walking=False)) >= 1
    # while walking the lower stop threshold applies
    assert len(planner.plan(FEET, [0.03, 0.0, 0.0], walking=True, last_swing=Foot.LEFT)) >= 1
    assert planner.plan(FEET, [0.015, 0.0, 0.0], walking=True, last_swing=Foot.LEFT) == []
    assert planner.plan(FEET, [0.0, 0.0, 0.09], walking=False) == []
    assert len(planner.plan(FEET, [0.0, 0.0, 0.11], walking=False)) >= 1


def test_alternates_respects_limits_and_converges():
    limits = StepLimits()
    planner = FootstepPlanner(PlannerConfig(limits=limits))
    target = np.array([1.5, 0.4, 0.8])
    feet, executed = walk(planner, FEET, target)
    feet_order = [step.foot for _, step in executed]
    assert all(a != b for a, b in itertools.pairwise(feet_order))
    for stance, step in executed:
        relative = limits.to_stance(stance, step.pose)
        np.testing.assert_allclose(limits.clip(relative, step.foot), relative, atol=1e-12)
    errors = planner.errors(feet, target)
    assert np.all(errors.position < planner.config.stop_position)
    assert np.all(errors.yaw < planner.config.stop_yaw)
    # 1.5 m at ≤ 0.25 m per step needs ≥ 6 steps; the planner is not wasteful either
    assert 6 <= len(executed) <= 16


def test_turns_in_place():
    planner = FootstepPlanner()
    feet, executed = walk(planner, FEET, [0.0, 0.0, 1.2])
    np.testing.assert_allclose(feet[:, 2], 1.2, atol=0.05)
    np.testing.assert_allclose(0.5 * (feet[0, :2] + feet[1, :2]), 0.0, atol=0.02)
    assert len(executed) >= int(np.ceil(1.2 / 0.35))
    assert executed[0][1].foot is Foot.LEFT or executed[0][1].foot is Foot.RIGHT


def test_first_foot_and_lookahead():
    planner = FootstepPlanner(PlannerConfig(lookahead=3))
    steps = planner.plan(FEET, [0.0, 0.2, 0.0], walking=False)
    assert steps[0].foot is Foot.LEFT  # stepping left: the left foot opens
    assert planner.plan(FEET, [0.0, -0.2, 0.0], walking=False)[0].foot is Foot.RIGHT
    steps = planner.plan(FEET, [0.6, 0.0, 0.0], walking=False, last_swing=Foot.LEFT)
    assert [s.foot for s in steps] == [Foot.RIGHT, Foot.LEFT, Foot.RIGHT]
    assert steps[0].x == pytest.approx(0.25) and steps[1].x == pytest.approx(0.5)
    only_right = np.array([[0.0, -0.105, 0.0], [0.3, 0.105, 0.0]])
    steps = planner.plan(only_right, [0.3, 0.0, 0.0], walking=False)
    assert [s.foot for s in steps] == [Foot.RIGHT]  # the look-ahead stops once converged


def test_a_given_first_swing_replaces_the_smaller_error_rule_only_when_starting():
    planner = FootstepPlanner(PlannerConfig(lookahead=3))
    # stepping left the left foot opens by the error rule; a given first swing overrides it
    steps = planner.plan(FEET, [0.0, 0.2, 0.0], walking=False, first_swing=Foot.RIGHT)
    assert [s.foot for s in steps][:2] == [Foot.RIGHT, Foot.LEFT]
    for given in Foot:
        steps = planner.plan(FEET, [0.6, 0.0, 0.0], walking=False, first_swing=given)
        assert steps[0].foot is given
    # walking, the foot after the last swing swings whatever is given
    steps = planner.plan(
        FEET, [0.6, 0.0, 0.0], walking=True, last_swing=Foot.LEFT, first_swing=Foot.LEFT
    )
    assert steps[0].foot is Foot.RIGHT


def test_config_validation():
    with pytest.raises(ValueError, match=re.escape("stop thresholds must not exceed the start")):
        PlannerConfig(stop_position=0.1, start_position=0.05)
    with pytest.raises(
        ValueError, match=re.escape("PlannerConfig.lookahead must be an integer ≥ 1")
    ):
        PlannerConfig(lookahead=0)
    with pytest.raises(
        ValueError, match=re.escape("PlannerConfig.start_yaw must be finite and > 0")
    ):
        PlannerConfig(start_yaw=float("nan"))


def test_predict_planar_pose_integrates_a_constant_twist():
    """Straight and circular motion against a fine Euler integration of the body twist."""
    pose, twist, duration = np.array([0.3, -0.2, 0.4]), np.array([0.1, 0.05, 0.2]), 2.5
    body = planar_rotation(pose[2]).T @ twist[:2]  # constant in the moving frame
    state = pose.copy()
    n = 200_000
    for _ in range(n):
        state[:2] += planar_rotation(state[2]) @ body * (duration / n)
        state[2] += twist[2] * duration / n
    np.testing.assert_allclose(predict_planar_pose(pose, twist, duration), state, atol=1e-5)
    np.testing.assert_allclose(
        predict_planar_pose(pose, [0.1, 0.05, 0.0], 2.0), [0.5, -0.1, 0.4], atol=1e-12
    )


def test_plan_with_a_predicted_reference_steps_toward_where_it_will_be():
    """With ``reference_ahead`` each footstep goes to the reference predicted at the end of its
    swing, and a moving reference keeps the plan going for all its look-ahead; §6.4.1 as
    printed (no prediction) stops at the current reference."""
    config = PlannerConfig(lookahead=3, stop_position=0.001, stop_yaw=0.001)
    planner = FootstepPlanner(config)
    lead = 1.8
    speed = 0.1

    def ahead(tau):
        return np.array([speed * tau, 0.0, 0.0])

    steps = planner.plan(FEET, [0.0, 0.0, 0.0], False, None, reference_ahead=ahead, lead_time=lead)
    assert len(steps) == 3
    period = config.single_support + config.double_support
    for j, step in enumerate(steps):
        landing = lead + config.single_support + j * period
        assert step.x == pytest.approx(speed * landing)  # within the step limits here
    assert planner.plan(FEET, [0.0, 0.0, 0.0], False) == []  # nothing to do without prediction
    with_far = planner.plan(FEET, [0.3, 0.0, 0.0], False)
    assert with_far and all(s.x <= 0.3 + 1e-12 for s in with_far)
