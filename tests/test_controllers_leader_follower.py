"""Tests of the leader–follower arm laws of §6.4.4."""

import numpy as np
import pytest

from coop_envs.controllers.leader_follower import (
    ArmDampingLaw,
    ArmImpedanceLaw,
    DampingConfig,
    ImpedanceConfig,
    hand_wrench_world,
)
from coop_envs.spatial import so3_exp


def test_impedance_settles_at_the_static_compliance():
    law = ArmImpedanceLaw(2, ImpedanceConfig(stiffness=2000.0))
    error = np.zeros((2, 6))
    error[0, 0] = 20.0  # the hand pushes the object along +x 20 N harder than desired
    for _ in range(4000):
        offsets = law.step(error)
    # gives way along −x by F/K = 1 cm
    np.testing.assert_allclose(offsets.translation[0], [-0.01, 0, 0], atol=1e-6)
    np.testing.assert_allclose(offsets.translation[1], 0.0, atol=1e-12)


def test_damping_law_drifts_at_force_over_damping_and_is_bounded():
    config = DampingConfig(damping=300.0, period=0.005, max_offset=0.12)
    law = ArmDampingLaw(1, config)
    error = np.zeros((1, 6))
    error[0, 0] = -30.0  # the object pulls the hand along +x
    for _ in range(200):
        offsets = law.step(error)
    # 1 s at 30 N / 300 N·s/m = 0.1 m/s
    np.testing.assert_allclose(offsets.translation[0], [0.1, 0, 0], atol=1e-9)
    for _ in range(400):
        offsets = law.step(error)
    assert np.linalg.norm(offsets.translation[0]) == pytest.approx(0.12)
    law.shift([0.1, 0.0, 0.0])
    np.testing.assert_allclose(law.translation[0], [0.02, 0, 0], atol=1e-12)


def test_hand_wrench_world_rotates_both_parts():
    rotation = so3_exp([0.0, 0.0, np.pi / 2])
    world = hand_wrench_world(rotation[None], np.array([[1.0, 0, 0, 0, 2.0, 0]]))
    np.testing.assert_allclose(world[0], [0, 1, 0, -2, 0, 0], atol=1e-12)


def test_config_validation_messages():
    with pytest.raises(ValueError, match=r"ImpedanceConfig.stiffness must be positive, got -1.0"):
        ImpedanceConfig(stiffness=-1.0)
    with pytest.raises(ValueError, match=r"DampingConfig.max_offset must be positive, got 0.0"):
        DampingConfig(max_offset=0.0)
