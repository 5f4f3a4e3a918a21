"""Tests of coop_envs.walking.gait: the on-line walking pattern generator."""

import itertools
import re
import time

import numpy as np
import pytest

from coop_envs.walking.footsteps import Foot, Footstep, SupportPhase, footsteps_from_velocity
from coop_envs.walking.gait import GaitConfig, WalkingPatternGenerator
from coop_envs.walking.planner import FootstepPlanner
from coop_envs.walking.support import signed_distance, support_polygon

FEET = np.array([[0.0, -0.105, 0.0], [0.0, 0.105, 0.0]])
T = 0.005


def record(gait: WalkingPatternGenerator, samples: int, callback=None) -> dict:
    """Step the generator, copying every output field."""
    log: dict[str, list] = {}
    for _ in range(samples):
        sample = gait.step()
        for name, value in sample._asdict().items():
            log.setdefault(name, []).append(
                value.copy() if isinstance(value, np.ndarray) else value
            )
        if callback is not None:
            callback(gait, sample)
    return {
        name: np.array(values) if name not in ("phase", "stance_foot", "swing_foot") else values
        for name, values in log.items()
    }


def test_standing_without_footsteps():
    gait = WalkingPatternGenerator(FEET, com_position=(0.0, 0.0))
    log = record(gait, 400)
    np.testing.assert_allclose(log["com_position"], [[0.0, 0.0, 0.81]] * 400, atol=1e-12)
    assert set(log["phase"]) == {SupportPhase.DOUBLE}
    assert set(log["swing_foot"]) == {None}
    assert not log["touchdown"].any()
    np.testing.assert_allclose(
        log["feet_position"], [[[0.0, -0.105, 0.0], [0.0, 0.105, 0.0]]] * 400
    )
    assert not gait.walking
    assert gait.time == pytest.approx(2.0)


def test_straight_walk_references():
    gait = WalkingPatternGenerator(FEET)
    steps = footsteps_from_velocity(FEET, 0.2, 0.0, 6)
    gait.set_footsteps(steps)
    # the 1.6 s start delay fills the preview window: nothing is committed yet
    assert gait.walking and gait.committed_footsteps == [] and gait.pending_footsteps == steps
    log = record(gait, int(9.0 / T))
    assert not gait.walking
    # the start delay holds the ZMP at the mid-point for 1.6 s
    np.testing.assert_allclose(log["zmp_reference"][: int(1.6 / T) - 1], 0.0, atol=1e-15)
    touchdowns = np.flatnonzero(log["touchdown"])
    assert len(touchdowns) == len(steps)
    for index, step in zip(touchdowns, steps, strict=True):
        np.testing.assert_allclose(
            log["feet_position"][index, step.foot], [step.x, step.y, 0.0], atol=1e-15
        )
        np.testing.assert_allclose(log["feet_velocity"][index], 0.0, atol=1e-12)
    np.testing.assert_allclose(gait.feet_poses(), [steps[-1].pose, steps[-2].pose], atol=1e-15)
    # the cart-table ZMP of the CoM reference follows the ZMP reference within a few mm
    error = log["zmp_model"] - log["zmp_reference"]
    assert np.abs(error).max() < 0.008
    np.testing.assert_allclose(log["com_position"][-1], [0.96, 0.0, 0.81], atol=1e-3)
    single = np.array([p != SupportPhase.DOUBLE for p in log["phase"]])
    for row in np.flatnonzero(single):
        stance = log["stance_foot"][row]
        swing = log["swing_foot"][row]
        assert swing is stance.other and log["phase"][row] == stance
        # the stance foot stands still and carries the ZMP reference at its sole centre
        np.testing.assert_array_equal(log["feet_velocity"][row, stance], 0.0)
        np.testing.assert_allclose(log["zmp_reference"][row], log["feet_position"][row, stance, :2])
    assert log["feet_position"][:, :, 2].max() == pytest.approx(0.05, abs=1e-6)
    # feet move continuously: the velocity bound times one period bounds each sample's change
    jump = np.abs(np.diff(log["feet_position"], axis=0)).max()
    assert jump < 1.05 * np.abs(log["feet_velocity"]).max() * T


def test_zmp_stays_inside_the_support_polygon():
    gait = WalkingPatternGenerator(FEET)
    gait.set_footsteps(footsteps_from_velocity(FEET, 0.15, 0.25, 8))
    log = record(gait, int(10.0 / T))
    margins_ref, margins_model = [], []
    for row in range(0, len(log["phase"]), 5):
        poses = np.column_stack([log["feet_position"][row, :, :2], log["feet_yaw"][row]])
        phase = log["phase"][row]
        contact = [True, True] if phase == SupportPhase.DOUBLE else [phase == 0, phase == 1]
        polygon = support_polygon(poses, contact)
        margins_ref.append(signed_distance(log["zmp_reference"][row], polygon))
        margins_model.append(signed_distance(log["zmp_model"][row], polygon))
    assert min(margins_ref) > 0.06  # at the sole centre: at least half the sole width 0.069
    assert min(margins_model) > 0.05
    # the feet turned by the commanded yaw: 8 steps of 0.25 · 0.8 rad
    np.testing.assert_allclose(gait.feet_poses()[:, 2], 8 * 0.2, atol=1e-12)
    rotation = log["feet_rotation"][-1, 0]
    assert np.arctan2(rotation[1, 0], rotation[0, 0]) == pytest.approx(1.6)


def test_online_planner_follows_a_moving_target_without_touching_the_window():
    gait = WalkingPatternGenerator(FEET)
    planner = FootstepPlanner()
    changes = []

    def plan(generator: WalkingPatternGenerator, sample) -> None:
        if sample.touchdown or not generator.walking:
            target = np.array([0.1 * min(generator.time, 10.0), 0.0, 0.0])
            window = sample.zmp_window.copy()
            steps = planner.plan(
                generator.committed_feet_poses(),
                target,
                generator.walking,
                generator.committed_last_swing,
            )
            generator.set_footsteps(steps)
            changes.append(np.abs(generator.zmp_window() - window).max())

    log = record(gait, int(20.0 / T), plan)
    assert max(changes) == 0.0  # the plan never changed inside the preview window
    np.testing.assert_allclose(
        gait.feet_poses(), [[1.0, -0.105, 0.0], [1.0, 0.105, 0.0]], atol=0.02
    )
    assert not gait.walking
    assert np.abs(log["zmp_model"] - log["zmp_reference"]).max() < 0.01
    swings = [log["swing_foot"][i] for i in np.flatnonzero(log["touchdown"])]
    assert len(swings) >= 4 and all(a is not b for a, b in itertools.pairwise(swings))


def test_replace_append_and_stop():
    gait = WalkingPatternGenerator(FEET, GaitConfig(commit_horizon=0.0))
    steps = footsteps_from_velocity(FEET, 0.2, 0.0, 6, close=False)
    gait.set_footsteps(steps)
    assert gait.pending_footsteps == steps  # nothing committed but the start delay
    record(gait, int(2.2 / T))  # into the first swing (1.8 s to 2.5 s)
    assert gait.committed_footsteps == steps[:1]
    gait.set_footsteps(steps[1:3])
    extra = Footstep(Foot.LEFT, 0.64, 0.105, 0.0)
    gait.append_footsteps([extra])
    assert gait.pending_footsteps == [*steps[1:3], extra]
    log = record(gait, int(5.0 / T))
    assert log["touchdown"].sum() == 4  # the first step (finishing), two replaced, the extra
    np.testing.assert_allclose(gait.feet_poses(), [steps[2].pose, extra.pose])
    # stop: an empty list ends the walk after the step in progress
    gait.set_footsteps(footsteps_from_velocity(gait.feet_poses(), 0.2, 0.0, 6))
    record(gait, int(2.0 / T))
    gait.set_footsteps([])
    log = record(gait, int(3.0 / T))
    assert log["touchdown"].sum() == 1 and not gait.walking


def test_reset_com_and_validation():
    gait = WalkingPatternGenerator(FEET)
    gait.reset_com((0.01, 0.0))
    np.testing.assert_allclose(gait.preview.state[0], [0.01, 0.0])
    with pytest.raises(
        ValueError, match=re.escape("GaitConfig.commit_horizon must be None or a finite time ≥ 0 s")
    ):
        GaitConfig(commit_horizon=-1.0)
    with pytest.raises(
        ValueError, match=re.escape("start_delay 1.6013 s is not a whole number of control periods")
    ):
        GaitConfig(start_delay=1.6013)
    with pytest.raises(TypeError, match=re.escape("footsteps[0] must be a Footstep, got list")):
        gait.set_footsteps([[0, 0.1, 0.0, 0.0]])


def test_cost_per_control_step():
    gait = WalkingPatternGenerator(FEET)
    gait.set_footsteps(footsteps_from_velocity(FEET, 0.2, 0.0, 12))
    samples = int(8.0 / T)
    start = time.perf_counter()
    for _ in range(samples):
        gait.step()
    cost = (time.perf_counter() - start) / samples * 1e6
    print(f"walking pattern generator: {cost:.1f} µs per control step")
    assert cost < 1000.0  # generous: CI machines vary; about 20 µs measured on the dev machine


def test_random_online_changes_keep_the_window_and_continuity():
    rng = np.random.default_rng(7)
    gait = WalkingPatternGenerator(FEET)
    previous_window = gait.zmp_window().copy()
    for _ in range(1500):
        if rng.random() < 0.02:
            feet = gait.committed_feet_poses()
            count = int(rng.integers(0, 4))
            steps = footsteps_from_velocity(
                feet, rng.uniform(-0.1, 0.25), rng.uniform(-0.3, 0.3), count, close=count > 0
            )
            window = gait.zmp_window().copy()
            gait.set_footsteps(steps)
            np.testing.assert_array_equal(gait.zmp_window(), window)
        sample = gait.step()
        # the window only shifts: what was seen one period ago is still planned
        np.testing.assert_array_equal(sample.zmp_window[:-1], previous_window[1:])
        previous_window = sample.zmp_window.copy()
        assert np.all(np.isfinite(sample.com_position))


def test_time_to_new_swing_counts_the_committed_part_and_the_start_delay():
    config = GaitConfig()
    gait = WalkingPatternGenerator(FEET, config)
    gait.step()
    standing = config.start_delay + config.start_double_support
    assert gait.time_to_new_swing(0.1) == pytest.approx(standing)
    gait.set_footsteps([Footstep(Foot.LEFT, 0.1, 0.105, 0.0, 0.7, 0.1)])
    # only the start delay is committed yet: a new footstep would still replace the first one
    assert gait.time_to_new_swing(0.1) == pytest.approx(standing, abs=T)
    for _ in range(40):  # 0.2 s: the start double support and the swing enter the window
        gait.step()
    # the new footstep follows the committed swing, with its own double support
    swing_end = standing + 0.7 - 0.2
    assert gait.time_to_new_swing(0.1) == pytest.approx(swing_end + 0.1, abs=2 * T)


def test_timing_counts_down_to_each_lift_off_and_touch_down():
    gait = WalkingPatternGenerator(FEET)
    steps = footsteps_from_velocity(FEET, 0.2, 0.0, 6)
    gait.set_footsteps(steps)
    timing = gait.timing()
    assert timing.next_footstep == steps[0]
    lift_offs = touch_downs = 0
    previous, previous_swing = timing, None
    for _ in range(int(8.0 / T)):
        sample = gait.step()
        timing = gait.timing()
        assert 0.0 <= timing.phase_fraction < 1.0
        for foot in (Foot.RIGHT, Foot.LEFT):
            # the sample after "lift-off in one period" has the foot in the air, for the first time
            if previous.lift_off[foot] == pytest.approx(T):
                assert sample.swing_foot == foot and previous_swing != foot
                lift_offs += 1
            # touch-down at 0 s is the swing's last sample, where the planner is called
            landing = timing.touch_down[foot] == pytest.approx(0.0, abs=1e-12)
            assert landing == (sample.touchdown and sample.swing_foot == foot)
            touch_downs += landing
            # between events the clocks run down one period per sample
            if np.isfinite(previous.touch_down[foot]) and previous.touch_down[foot] > 0.0:
                assert timing.touch_down[foot] == pytest.approx(previous.touch_down[foot] - T)
        if sample.swing_foot is not None:
            assert timing.next_footstep.foot == sample.swing_foot
        previous, previous_swing = timing, sample.swing_foot
    assert lift_offs == touch_downs == len(steps)
    # standing at the end: nothing planned
    assert np.all(np.isinf(timing.lift_off)) and np.all(np.isinf(timing.touch_down))
    assert timing.next_footstep is None and timing.phase_fraction == 0.0


def test_planned_ahead_is_what_the_generator_then_does():
    gait = WalkingPatternGenerator(FEET)
    gait.set_footsteps(footsteps_from_velocity(FEET, 0.2, 0.0, 4))
    for _ in range(150):  # into the first swing
        gait.step()
    ahead = np.array([1, 10, 40, 80])
    com, zmp = gait.planned_ahead(ahead)
    log = record(gait, int(ahead.max()))
    np.testing.assert_allclose(com, log["com_position"][ahead - 1, :2], atol=1e-12)
    np.testing.assert_allclose(zmp, log["zmp_reference"][ahead - 1], atol=1e-12)
    # far beyond the plan the reference holds its last value and the CoM comes to rest on it
    com, zmp = gait.planned_ahead([2000])
    np.testing.assert_allclose(com[0], zmp[0], atol=1e-4)
    with pytest.raises(ValueError, match="≥ 1"):
        gait.planned_ahead([0, 1])
    with pytest.raises(ValueError, match="integers"):
        gait.planned_ahead([0.5])


def _walking_gait(steps: int = 4) -> WalkingPatternGenerator:
    gait = WalkingPatternGenerator(FEET, com_position=(0.0, 0.0))
    gait.set_footsteps(footsteps_from_velocity(FEET, 0.2, 0.0, steps, close=True))
    return gait


def _until_swing(gait: WalkingPatternGenerator, left: int) -> tuple[Footstep, int]:
    """Step until the swing under way has ``left`` samples to go."""
    for _ in range(4000):
        swing = gait.swing_in_progress()
        if swing is not None and swing[1] == left:
            return swing
        gait.step()
    raise AssertionError("no swing reached")


def test_a_landing_left_in_place_reproduces_the_plan():
    moved, kept = _walking_gait(), _walking_gait()
    step, _ = _until_swing(moved, 60)
    _until_swing(kept, 60)
    moved.move_landing(step.x, step.y)
    a, b = record(moved, 900), record(kept, 900)
    for name in a:
        if isinstance(a[name], np.ndarray):
            np.testing.assert_array_equal(a[name], b[name], err_msg=name)
        else:
            assert a[name] == b[name], name


def test_moving_the_landing_keeps_the_foot_continuous_and_replans_after_it():
    gait = _walking_gait()
    step, left = _until_swing(gait, 60)
    before = gait.feet_poses()
    delta = np.array([0.03, 0.04])
    gait.move_landing(step.x + delta[0], step.y + delta[1])
    assert gait.swing_in_progress()[0].pose[:2] == pytest.approx(step.pose[:2] + delta)
    positions, velocities, accelerations, zmp, touchdown = [], [], [], [], []
    for _ in range(left + 40):
        sample = gait.step()
        positions.append(sample.feet_position[step.foot].copy())
        velocities.append(sample.feet_velocity[step.foot].copy())
        accelerations.append(sample.feet_acceleration[step.foot].copy())
        zmp.append(sample.zmp_reference.copy())
        touchdown.append(sample.touchdown)
    positions = np.array(positions)
    # the touch-down time is unchanged, at the new footprint, at rest
    assert touchdown.index(True) == left - 1
    np.testing.assert_allclose(positions[left - 1, :2], step.pose[:2] + delta, atol=1e-12)
    np.testing.assert_allclose(velocities[left - 1], 0.0, atol=1e-9)
    # continuous from the sample before the move: the first step is a swing step's size
    assert np.linalg.norm(positions[0, :2] - before[step.foot, :2]) < 0.01
    # the velocity is what the positions do (finite differences), the blend included
    fd = np.diff(positions[:left, :2], axis=0) / T
    mid = 0.5 * (np.array(velocities)[1:left, :2] + np.array(velocities)[: left - 1, :2])
    np.testing.assert_allclose(fd, mid, atol=2e-3)
    # after the touch-down the double support's ZMP reference ramps to the moved foot
    np.testing.assert_allclose(zmp[left + 19], step.pose[:2] + delta, atol=1e-9)
    later = gait.feet_poses()[step.foot]
    np.testing.assert_allclose(later[:2], step.pose[:2] + delta, atol=1e-12)


def test_move_landing_needs_a_swing_and_a_finite_point():
    gait = WalkingPatternGenerator(FEET, com_position=(0.0, 0.0))
    assert gait.swing_in_progress() is None
    with pytest.raises(RuntimeError, match="swing under way"):
        gait.move_landing(0.0, 0.0)
    gait = _walking_gait()
    _until_swing(gait, 30)
    with pytest.raises(ValueError, match="finite"):
        gait.move_landing(float("nan"), 0.0)


def test_moving_the_last_landing_moves_the_final_transfer_to_the_new_mid_point():
    gait = _walking_gait(steps=2)

    def in_last_swing() -> bool:
        swing = gait.swing_in_progress()
        last = not gait.pending_footsteps and len(gait.committed_footsteps) == 1
        return swing is not None and last and swing[1] == 50  # 50 samples to go

    while not in_last_swing():
        gait.step()
    step, left = gait.swing_in_progress()
    gait.move_landing(step.x + 0.02, step.y - 0.01)
    log = record(gait, left + 200)
    feet = gait.feet_poses()
    np.testing.assert_allclose(
        feet[step.foot, :2], step.pose[:2] + np.array([0.02, -0.01]), atol=1e-12
    )
    np.testing.assert_allclose(log["zmp_reference"][-1], feet[:, :2].mean(axis=0), atol=1e-12)
    assert not gait.walking
