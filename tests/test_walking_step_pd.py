"""Tests of coop_envs.walking.step_pd: the leader–follower step law (6.90) and its clipping."""

import re

import numpy as np
import pytest

from coop_envs.walking.footsteps import Foot, StepLimits
from coop_envs.walking.step_pd import StepPDConfig, step_pd

STANCE = np.array([1.0, 0.5, 0.3])


def test_zero_displacement_steps_beside_the_stance_foot():
    command = step_pd(STANCE, Foot.LEFT, np.zeros(3), np.zeros(3))
    relative = StepLimits().to_stance(STANCE, command.footstep.pose)
    np.testing.assert_allclose(relative, [0.0, 0.21, 0.0], atol=1e-12)
    assert not command.clipped.any()


def test_pd_law_6_90():
    config = StepPDConfig(kp=(0.8, 0.5, 1.0), kd=(0.2, 0.1, 0.0))
    delta = np.array([0.1, -0.02, 0.1])
    rate = np.array([0.2, 0.1, 0.5])
    command = step_pd(STANCE, Foot.RIGHT, delta, rate, config)
    expected = np.array([0.8 * 0.1 + 0.2 * 0.2, 0.5 * -0.02 + 0.1 * 0.1, 0.1])
    np.testing.assert_allclose(command.unclipped, expected)
    np.testing.assert_allclose(command.step, expected, atol=1e-15)
    relative = config.limits.to_stance(STANCE, command.footstep.pose)
    np.testing.assert_allclose(relative, expected + np.array([0.0, -0.21, 0.0]), atol=1e-12)
    assert command.footstep.foot is Foot.RIGHT
    assert command.footstep.single_support == 0.7


def test_clipping_to_step_limits():
    limits = StepLimits()
    command = step_pd(STANCE, Foot.LEFT, [1.0, -0.3, -2.0], np.zeros(3))
    np.testing.assert_array_equal(command.clipped, [True, True, True])
    np.testing.assert_allclose(
        command.step, [limits.max_forward, limits.min_separation - 0.21, -limits.max_yaw]
    )
    relative = limits.to_stance(STANCE, command.footstep.pose)
    np.testing.assert_allclose(limits.clip(relative, Foot.LEFT), relative, atol=1e-12)


def test_config_validation():
    with pytest.raises(ValueError, match=re.escape("StepPDConfig.kp must be 3 finite gains ≥ 0")):
        StepPDConfig(kp=(1.0, 1.0))
    with pytest.raises(ValueError, match=re.escape("StepPDConfig.kd must be 3 finite gains ≥ 0")):
        StepPDConfig(kd=(1.0, -1.0, 0.0))
    with pytest.raises(ValueError, match=re.escape("hand_displacement must be finite")):
        step_pd(STANCE, Foot.LEFT, [np.inf, 0.0, 0.0], np.zeros(3))
