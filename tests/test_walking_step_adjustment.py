"""Tests of the step adjustment: the DCM error predicted at the touch-down, and a walker that
moves its landing in the air after a push (coop_envs.walking.step_adjustment)."""

import numpy as np
import pytest

from baselines.walk import run_walk
from coop_envs.controllers.walking import ControllerConfigError, WalkingControllerConfig
from coop_envs.robot.g1 import source
from coop_envs.walking.step_adjustment import touchdown_dcm_error

OMEGA = np.sqrt(9.81 / 0.665)


def test_the_prediction_is_the_pendulums_dcm_with_the_zmp_held():
    """ξ̇ = ω (ξ − p) integrated finely, the reference's ZMP at p_ref and the robot's at
    p_ref + u, against the closed form u + (e − u) e^{ωT}."""
    rng = np.random.default_rng(0)
    e0 = rng.normal(scale=0.03, size=(5, 2))
    u = rng.normal(scale=0.02, size=(5, 2))
    time_left = rng.uniform(0.0, 0.6, size=5)
    got = touchdown_dcm_error(e0, u, np.full(5, OMEGA), time_left)
    for r in range(5):
        xi, xi_ref, p_ref = e0[r].copy(), np.zeros(2), np.array([0.01, -0.02])
        xi_ref += p_ref
        xi += p_ref
        steps = 20000
        dt = time_left[r] / steps
        for _ in range(steps):  # midpoint rule on the linear ODE
            xi += dt * OMEGA * ((xi + 0.5 * dt * OMEGA * (xi - p_ref - u[r])) - p_ref - u[r])
            xi_ref += dt * OMEGA * ((xi_ref + 0.5 * dt * OMEGA * (xi_ref - p_ref)) - p_ref)
        np.testing.assert_allclose(got[r], xi - xi_ref, atol=1e-7)


def test_config_messages():
    with pytest.raises(ControllerConfigError, match="step_adjustment must be a bool"):
        WalkingControllerConfig(step_adjustment=1)
    with pytest.raises(ControllerConfigError, match=r"step_adjustment_gain must be in \(0, 1\]"):
        WalkingControllerConfig(step_adjustment_gain=0.0)
    with pytest.raises(ControllerConfigError, match="step_adjustment_cutoff"):
        WalkingControllerConfig(step_adjustment_cutoff=-0.1)
    with pytest.raises(ControllerConfigError, match="step_adjustment_deadband"):
        WalkingControllerConfig(step_adjustment_deadband=-0.001)


@pytest.mark.skipif(not source.installed(), reason="needs the g1 extra")
def test_a_pushed_g1_lands_its_swing_foot_further_along_the_push():
    """Seed 2 of a 13 s walk pushes the G1 at 3.73 s toward −1.87 rad, 0.13 s into a single
    support; the ZMP saturates on the 75.6 mm sole. With the adjustment that swing lands along
    the push (by about 68 mm); without it every footprint is the planner's."""
    runs = {}
    for enabled in (False, True):
        config = WalkingControllerConfig.for_robot("g1", step_adjustment=enabled)
        runs[enabled] = run_walk(
            speed=0.1, duration=13.0, seed=2, config=config, robot="g1", record=True
        )
    push = runs[True]["push"]
    assert push["time_s"] == pytest.approx(3.732, abs=1e-3)
    for run in runs.values():
        assert not run["fell"]
    before = runs[False]["series"]["touchdowns"]
    after = runs[True]["series"]["touchdowns"]
    assert len(before) == len(after)
    moved = np.linalg.norm(after[:, :, :2] - before[:, :, :2], axis=2)  # (touch-downs, feet)
    landing = np.flatnonzero(moved.max(axis=1) > 1e-3)
    assert landing.size >= 1  # and none before the push: the nominal gait keeps its footsteps
    first = landing[0]
    assert np.all(moved[:first] < 1e-3)
    foot = int(np.argmax(moved[first]))
    shift = after[first, foot, :2] - before[first, foot, :2]
    direction = np.array([np.cos(push["direction_rad"]), np.sin(push["direction_rad"])])
    assert 0.02 < np.linalg.norm(shift) < 0.1
    assert shift @ direction > 0.9 * np.linalg.norm(shift)
