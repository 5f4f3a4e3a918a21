"""A few seconds of each team controller carrying the box in MuJoCo (§6.4.4–§6.4.6)."""

import ast
import inspect

import numpy as np
import pytest

import coop_envs.controllers.carry as carry_module
from baselines.evaluate import run_carry
from coop_envs.controllers.carry import CONTROLLERS, CarryConfig, carry_basis, feet_from_hands
from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore, robot_readings
from coop_envs.sim import Scene, SceneConfig, SensorReadout
from coop_envs.sim.scene import OBJECT_BODY
from coop_envs.spatial import wrenches_to_point
from coop_envs.walking.footsteps import SupportPhase


@pytest.fixture(scope="module")
def short_runs():
    # 3.5 s: the robots start walking at 2 s and the object moves for 1.5 s
    return {c: run_carry(2, c, 0.1, 3.5, seed=0, record=True) for c in CONTROLLERS}


# Seed 0, 3.5 s, measured on 6ca4784: symmetry / position only / leader–follower
# team force peak 18.8 / 26.2 / 110 N, spikes above 50 N 0 / 0 / 589, carried
# 0.1503 / 0.1501 / 0.039 m, object error max 4.5 / 5.4 / 111 mm, ZMP margin min
# 56 / 60 / 0.0 mm.
REFERENCE_DISTANCE = 0.15  # [m] 0.1 m/s for the 1.5 s after the start at 2 s


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_no_fall_and_finite_wrenches(short_runs, controller):
    run = short_runs[controller]
    assert run["controller"] == controller
    assert not run["unstable"]
    assert not run["fell"], run["robots_metrics"]
    assert np.all(np.isfinite(run["series"]["internal"]))
    assert run["sim_s"] == pytest.approx(3.5)


@pytest.mark.parametrize("controller", ["symmetry", "position_only"])
def test_symmetry_and_position_only_carry_along_the_reference(short_runs, controller):
    """Both hold the internal forces and carry the box the reference's distance; the bounds
    are the measured values (above) plus about 40 %."""
    run = short_runs[controller]
    team = run["internal"]["team"]
    assert team["peak_N"] < 36.0 and team["spikes"] == 0, team
    assert run["distance_carried_m"] == pytest.approx(REFERENCE_DISTANCE, abs=0.005)
    assert run["object_position_error_max_m"] < 0.008
    for robot in run["robots_metrics"]:
        assert robot["zmp_margin_min_m"] > 0.04, robot


def test_leader_follower_lags_and_builds_internal_force(short_runs):
    """The follower's hands give way to the object's pull and its steps follow them (§6.4.4):
    within 3.5 s it stands on the edge of its support and has carried a quarter of the
    distance, under internal forces several times those of the other two. A fault that ran
    another controller under this name fails here."""
    run = short_runs["leader_follower"]
    team = run["internal"]["team"]
    assert team["peak_N"] > 70.0 and team["spikes"] > 100, team
    assert run["distance_carried_m"] < 0.5 * REFERENCE_DISTANCE
    assert min(r["zmp_margin_min_m"] for r in run["robots_metrics"]) < 0.01


def test_symmetry_tracks_the_object_and_holds_internal_forces():
    # seed 1, measured on 6ca4784: object error max 4.50 mm, team force RMS 3.75 N, ZMP
    # margin min 56.2 mm; bounds: the measured values plus about 35 %
    result = run_carry(2, "symmetry", 0.1, 3.5, seed=1)
    assert result["object_position_error_max_m"] < 0.006
    assert result["internal"]["team"]["rms_N"] < 5.0
    for robot in result["robots_metrics"]:
        assert robot["zmp_margin_min_m"] > 0.04


def test_team_basis_split_recomposes_the_measured_wrenches():
    """Wrist F/T wrenches of two humanoids holding the box, mapped to O (6.38): the team basis
    splits them into F^A and F^I (6.65) and recomposes them exactly; F^A carries the weight."""
    scene = Scene(SceneConfig(n_robots=2))
    data = scene.make_data("grasp")
    readout = SensorReadout(scene)
    hold = readout.read(data).joint_pos
    for _ in range(60):  # 0.3 s holding the keyframe posture
        scene.set_servo(data, hold)
        reading = readout.step_averaged(data, scene.n_substeps)
    sites = np.concatenate([r.grasp_sites for r in scene.robots])
    obj = scene.model.body(OBJECT_BODY).id
    wrench_object = wrenches_to_point(
        data.site_xmat[sites].reshape(4, 3, 3),
        data.site_xpos[sites] - data.xpos[obj],
        reading.hand_wrench.reshape(4, 6),
    ).ravel()
    basis = carry_basis(2)
    applied, internal = basis.split(wrench_object)
    np.testing.assert_allclose(basis.compose(applied, internal), wrench_object, atol=1e-9)
    mass = scene.model.body(OBJECT_BODY).mass[0]
    assert applied[2] == pytest.approx(mass * 9.81, rel=0.02)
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
    with pytest.raises(ValueError, match=r"path must be one of \['straight', 'arc', 'waypoints'\]"):
        CarryConfig(path="spiral")
    with pytest.raises(ValueError, match=r"radius must be a finite number with \|R\| ≥ 0.5 m"):
        CarryConfig(path="arc", radius=0.1)
    with pytest.raises(ValueError, match=r"footsteps='path' follows straight paths only"):
        CarryConfig(path="arc", footsteps="path")
    with pytest.raises(ValueError, match=r"planner_steps must be an integer ≥ 1, got 0"):
        CarryConfig(planner_steps=0)
    with pytest.raises(
        ValueError,
        match=r"gait_phase must be one of \['planner', 'in_phase'\] or None \(the robot's own\), "
        r"got 'trot'",
    ):
        CarryConfig(gait_phase="trot")
    # None is the robot's own: the G1's teams step in phase, the generated robots' as planned
    assert CarryConfig().gait_phase_for("g1") == "in_phase"
    assert CarryConfig().gait_phase_for("hrp2_like") == "planner"
    assert CarryConfig(gait_phase="planner").gait_phase_for("g1") == "planner"


def test_in_phase_teams_start_walking_with_every_stance_foot_on_the_objects_plus_y_side():
    """Four robots, two facing +x and two facing −x: with ``gait_phase="in_phase"`` each
    robot's first single support stands on the foot on the object's +y side (the object's axes
    are {W}'s at the start of a straight path). Under the planner's own choice, two of the four
    stand on the −y side (measured at 7a0d784)."""
    config = EnvConfig(n_robots=4, carry_config=CarryConfig(gait_phase="in_phase"))
    core = CarryCore(config, duration=4.0)
    core.reset(np.random.default_rng(0))
    first_stance: dict[int, tuple] = {}
    while len(first_stance) < 4 and core.time < 4.0:
        record = core.control_step()
        for i, walking in enumerate(record.diagnostics.walking):
            if i not in first_stance and walking.phase != SupportPhase.DOUBLE:
                feet = walking.feet_planned
                first_stance[i] = (walking.stance_foot, feet[walking.stance_foot, 1], feet[:, 1])
    assert len(first_stance) == 4, f"not every robot started to walk by 4 s: {first_stance}"
    for i, (stance, stance_y, feet_y) in first_stance.items():
        assert stance_y == feet_y.max(), f"robot {i} stands on {stance.name} at y {feet_y}"


def test_references_turn_with_the_path_and_the_planner_previews_them():
    """On an arc the object's reference rotation turns by the path's heading, and the
    planner's prediction carries a frame rigidly with the object reference."""
    core = CarryCore(EnvConfig(n_robots=2, path="arc", path_radius=2.0), duration=1.0)
    core.reset(np.random.default_rng(0))
    team = core.team
    t = 6.0  # 0.4 m along the arc: ψ = 0.2 rad
    psi = 0.1 * (t - team.config.start_time) / 2.0
    rotation = team.object_rotation_reference(t)
    np.testing.assert_allclose(
        rotation @ team.object_rotation0.T,
        [[np.cos(psi), -np.sin(psi), 0.0], [np.sin(psi), np.cos(psi), 0.0], [0.0, 0.0, 1.0]],
        atol=1e-12,
    )
    obj = team.object_reference(t)
    frame = np.array([obj[0] - 0.6 * np.cos(psi), obj[1] - 0.6 * np.sin(psi), psi])  # behind
    ahead = team.reference_ahead(frame, t)
    later = team.object_reference(t + 3.0)
    psi_later = psi + 0.1 * 3.0 / 2.0
    expected = [later[0] - 0.6 * np.cos(psi_later), later[1] - 0.6 * np.sin(psi_later), psi_later]
    np.testing.assert_allclose(ahead(3.0), expected, atol=1e-12)


def test_feet_from_hands_wraps_the_heading_of_a_robot_facing_minus_x():
    """Robot B faces −x: its sole yaws sit near ±π and may straddle it (joint noise); the mean
    heading must stay near π, so the feet sit straight behind the hands (offset yaw ≈ 0)."""
    right, left = np.array([0.3, 0.2, 0.9]), np.array([0.3, -0.2, 0.9])  # facing −x
    for yaws in ([np.pi - 0.01, np.pi - 0.02], [np.pi - 0.01, -np.pi + 0.01]):
        feet = np.array([[0.6, 0.1, yaws[0]], [0.6, -0.1, yaws[1]]])
        offset = feet_from_hands(right, left, feet)
        np.testing.assert_allclose(offset[:2], [-0.3, 0.0], atol=1e-12)
        assert abs(offset[2]) < 0.02, yaws


def test_hands_measured_through_forward_kinematics_follow_the_true_grasp_frames():
    """The object pose of (6.83) comes from the hands' forward kinematics (encoders, IMU, the
    planned support as anchor): calibrated on the grasp plan at the first period, it then
    follows the simulator's grasp sites to within the base estimate's error while walking."""
    core = CarryCore(EnvConfig(n_robots=2), duration=4.0)
    core.reset(np.random.default_rng(3))
    team, data, sites = core.team, core.data, core.grasp_sites.ravel()
    positions, rotations = team.measure_hands(robot_readings(core.reading, 2))
    np.testing.assert_allclose(positions, team.hand_positions0, atol=1e-12)
    np.testing.assert_allclose(rotations, team.hand_rotations0, atol=1e-12)
    worst_position = worst_angle = 0.0
    for k in range(600):  # 3 s: the robots start walking at 2 s
        core.control_step()
        if k % 20:
            continue
        positions, rotations = team.measure_hands(robot_readings(core.reading, 2))
        true_rotations = data.site_xmat[sites].reshape(4, 3, 3)
        worst_position = max(worst_position, np.abs(positions - data.site_xpos[sites]).max())
        for measured, true in zip(rotations, true_rotations, strict=True):
            cos = (np.trace(measured.T @ true) - 1.0) / 2.0
            worst_angle = max(worst_angle, float(np.arccos(np.clip(cos, -1.0, 1.0))))
    assert worst_position < 4e-3, worst_position  # measured 2.1 mm (seed 3)
    assert worst_angle < 2e-3, worst_angle  # measured 1.4e-4 rad
