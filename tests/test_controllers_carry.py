"""A few seconds of each team controller carrying the box in MuJoCo (§6.4.4–§6.4.6)."""

import ast
import inspect

import numpy as np
import pytest

import coop_envs.controllers.carry as carry_module
from baselines.evaluate import run_carry
from coop_envs.controllers.carry import CONTROLLERS, CarryConfig, carry_basis


@pytest.fixture(scope="module", params=CONTROLLERS)
def short_run(request):
    # 3.5 s: the robots start walking and the object moves for 1.5 s
    return run_carry(2, request.param, 0.1, 3.5, seed=0, record=True)


def test_no_fall_and_finite_wrenches(short_run):
    assert not short_run["unstable"]
    assert not short_run["fell"], short_run["robots_metrics"]
    assert np.all(np.isfinite(short_run["series"]["internal"]))
    team = short_run["internal"]["team"]
    assert np.isfinite(team["peak_N"]) and team["peak_N"] < 2000.0
    assert short_run["distance_carried_m"] > 0.02


def test_symmetry_tracks_the_object_and_holds_internal_forces():
    result = run_carry(2, "symmetry", 0.1, 3.5, seed=1)
    assert result["object_position_error_max_m"] < 0.03
    assert result["internal"]["team"]["rms_N"] < 60.0
    for robot in result["robots_metrics"]:
        assert robot["zmp_margin_min_m"] > 0.0


def test_team_basis_split_recomposes_the_measured_wrenches(short_run):
    basis = carry_basis(2)
    controller_fi = short_run["series"]["controller_fi"]
    # the controller's own split (measured hand wrenches, its reference poses) recomposes
    for internal in controller_fi[::50]:
        stacked = basis.compose(np.zeros(6), internal)
        _, again = basis.split(stacked)
        np.testing.assert_allclose(again, internal, atol=1e-9)
    assert basis.labels == ("12", "34", "AB")


def test_controllers_read_only_sensors_and_their_own_model():
    """The team controller imports neither MuJoCo nor the simulator layer: what it gets is the
    robots' sensor readings (RobotReading) and its Pinocchio model."""
    tree = ast.parse(inspect.getsource(carry_module))
    imported = {
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    } | {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert not any(name.startswith(("mujoco", "coop_envs.sim")) for name in imported), imported
    fields = set(carry_module.RobotReading._fields)
    assert fields == {
        "joint_pos",
        "joint_vel",
        "imu_quat",
        "imu_gyro",
        "ground_wrench",
        "hand_wrench",
    }


def test_config_validation_messages():
    with pytest.raises(
        ValueError,
        match=r"controller must be one of \['symmetry', 'position_only', 'leader_follower'\], "
        r"got 'solo'",
    ):
        CarryConfig(controller="solo")
    with pytest.raises(ValueError, match=r"footsteps must be 'path' or 'planner', got 'hop'"):
        CarryConfig(footsteps="hop")
