"""Observation layout and values against their sources (sensors, simulator, controller)."""

import numpy as np
import pytest

from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.observations import (
    observation_bounds,
    observation_size,
    observation_structure,
    observe,
)


@pytest.mark.parametrize(("n", "size"), [(2, 137), (4, 161)])
def test_structure_is_contiguous(n, size):
    structure = observation_structure(n)
    assert observation_size(n) == size
    stop = 0
    for s in structure.values():
        assert s.start == stop
        stop = s.stop
    assert stop == size
    assert structure["internal_error"].stop - structure["internal_error"].start == 6 * (2 * n - 1)
    low, high = observation_bounds(n)
    assert low.shape == high.shape == (size,) and np.all(low < high)


@pytest.fixture(scope="module")
def stepped():
    core = CarryCore(EnvConfig(max_cycles=10))
    core.reset(np.random.default_rng(0))
    reset_obs = observe(core)
    assert np.all(reset_obs[:, observation_structure(2)["zmp_valid"]] == 1.0)
    for _ in range(3):
        core.control_step()
    return core, reset_obs, observe(core)


def test_values_match_sources(stepped):
    core, _, obs = stepped
    s = observation_structure(2)
    reading, record = core.reading, core.record
    for i in range(2):
        np.testing.assert_allclose(obs[i, s["joint_pos"]], reading.joint_pos[i], rtol=1e-6)
        np.testing.assert_allclose(obs[i, s["imu_quat"]], reading.imu_quat[i], rtol=1e-6)
        np.testing.assert_allclose(
            obs[i, s["hand_wrench"]], reading.hand_wrench[i].ravel(), rtol=1e-5, atol=1e-3
        )
        np.testing.assert_allclose(
            obs[i, s["internal_error"]], record.internal_error, rtol=1e-5, atol=1e-3
        )
        valid = bool(record.zmp.valid[i])
        assert obs[i, s["zmp_valid"]] == float(valid)
        margin = record.margins[i] if valid else 0.0
        assert obs[i, s["zmp_margin"]] == pytest.approx(margin, abs=1e-6)
        np.testing.assert_array_equal(obs[i, s["feet_contact"]], record.zmp.in_contact[i])
        assert obs[i, s["gait_phase"]].sum() == 1.0
    error = core.data.xpos[core.object_body] - record.object_reference
    np.testing.assert_allclose(obs[0, s["object_position_error"]], error, atol=1e-6)
    np.testing.assert_array_equal(
        obs[0, s["object_position_error"]], obs[1, s["object_position_error"]]
    )


def test_stance_frame_quantities(stepped):
    core, reset_obs, obs = stepped
    s = observation_structure(2)
    soles = core.sole_poses()
    separation = np.linalg.norm(soles[0, 1, :2] - soles[0, 0, :2])
    for o in (reset_obs, obs):
        for i in range(2):
            # double support, stance on the right sole: the left one is `separation` to its left
            np.testing.assert_allclose(o[i, s["swing_sole"]], [0.0, separation, 0.0], atol=2e-3)
            assert 0.6 < o[i, s["com"]][2] < 0.9  # the CoM height of an HRP-2 class robot [m]
            assert abs(o[i, s["com"]][1] - 0.5 * separation) < 0.05


def test_observations_lie_in_their_bounds(stepped):
    _, reset_obs, obs = stepped
    low, high = observation_bounds(2)
    for o in (reset_obs, obs):
        assert o.dtype == np.float32
        assert np.all((o >= low) & (o <= high))
