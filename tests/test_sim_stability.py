"""Tests of coop_envs.sim.stability: NaN and MuJoCo's silent-reset warnings are reported."""

import mujoco
import numpy as np
import pytest

from coop_envs.sim import Scene, SceneConfig
from coop_envs.sim.stability import INSTABILITY_WARNINGS, unstable_reason


@pytest.fixture(scope="module")
def scene():
    return Scene(SceneConfig(n_robots=1, with_object=False))


def test_a_settled_state_is_stable(scene):
    assert unstable_reason(scene.make_data("stand")) is None


def test_nan_is_reported(scene):
    data = scene.make_data("stand")
    data.qacc[3] = np.nan
    assert unstable_reason(data) == "NaN or inf in qpos/qacc"


@pytest.mark.parametrize("warning", INSTABILITY_WARNINGS, ids=lambda w: w.name)
def test_each_silent_reset_warning_is_reported(scene, warning):
    data = scene.make_data("stand")
    data.warning[warning].number = 1
    assert unstable_reason(data) == f"MuJoCo warning {warning.name}"


def test_huge_velocity_is_caught_after_mujoco_resets(scene):
    data = scene.make_data("stand")
    data.qvel[:] = 1e30
    mujoco.mj_step(scene.model, data)
    assert unstable_reason(data) == "MuJoCo warning mjWARN_BADQVEL"
