"""Tests of coop_envs.controllers.walking: validation, load split, standing and walking in MuJoCo
from the robot's own sensors only."""

from __future__ import annotations

import ast
import inspect
from types import SimpleNamespace

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import coop_envs.controllers.walking as walking
from coop_envs.controllers.walking import (
    ControllerConfigError,
    WalkingCommand,
    WalkingController,
    WalkingControllerConfig,
    _swing_jacobians,
    split_between_feet,
    swing_levelling_correction,
)
from coop_envs.robot import constants as C
from coop_envs.robot.ik import Pose
from coop_envs.robot.model import HumanoidModel
from coop_envs.sim.scene import Scene, SceneConfig
from coop_envs.sim.sensors import SensorReading, SensorReadout
from coop_envs.walking.footsteps import Foot, SupportPhase, mean_heading
from coop_envs.walking.support import signed_distance, support_polygon


@pytest.fixture(scope="module")
def humanoid() -> HumanoidModel:
    return HumanoidModel("hrp2_like")


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene(SceneConfig(n_robots=1, with_object=False))


def _soles(scene: Scene, data: mujoco.MjData) -> np.ndarray:
    sites = scene.robots[0].sole_sites
    rot = data.site_xmat[sites].reshape(2, 3, 3)
    return np.column_stack([data.site_xpos[sites, :2], np.arctan2(rot[:, 1, 0], rot[:, 0, 0])])


def _run(scene, humanoid, duration, command_at, record_readings=False, config=None):
    """Closed loop; the controller gets copies of the substep-averaged readings only."""
    data = scene.make_data("stand")
    readout = SensorReadout(scene)
    controller = WalkingController(humanoid, _soles(scene, data), config)
    index = scene.robots[0]
    reading = readout.read(data)
    previous_zmp = None
    log = {"readings": [], "outputs": [], "margins": [], "touchdowns": 0, "fell": False}
    log["touchdown_tilt"] = []  # [rad] the landing sole's tilt from flat at each planned touch-down
    log.update(com_error=[], zmp_error=[])
    waist0 = data.xpos[index.waist_body].copy()
    sole = controller.sole
    for k in range(round(duration / 0.005)):
        t = k * 0.005
        mine = SensorReading(*(np.array(field[0], copy=True) for field in reading))
        if record_readings:
            log["readings"].append(mine)
        out = controller.step(mine, command_at(t))
        if previous_zmp is not None and np.all(np.isfinite(out.diagnostics.zmp_measured)):
            log["zmp_error"].append(out.diagnostics.zmp_measured - previous_zmp)
        log["outputs"].append(out)
        log["touchdowns"] += int(out.diagnostics.touchdown)
        data.ctrl[index.position_actuators] = out.q_des
        data.ctrl[index.velocity_actuators] = out.qdot_des
        data.ctrl[index.torque_actuators] = out.tau_ff
        total = None
        for _ in range(scene.n_substeps):
            mujoco.mj_step(scene.model, data)
            sample = readout.read(data)
            total = (
                list(sample)
                if total is None
                else [a + b for a, b in zip(total, sample, strict=True)]
            )
        reading = SensorReading(*(a / scene.n_substeps for a in total))
        if out.diagnostics.touchdown:  # the last swing sample: the swing foot is not the stance
            landing = index.sole_sites[int(out.diagnostics.stance_foot.other)]
            cos_tilt = min(1.0, float(data.site_xmat[landing].reshape(3, 3)[2, 2]))
            log["touchdown_tilt"].append(float(np.arccos(cos_tilt)))
        # the controller's estimates (from the reading of the previous period) against the truth
        log["com_error"].append(out.diagnostics.com_estimated - data.subtree_com[index.waist_body])
        zmp = readout.zmp(data, reading)
        previous_zmp = zmp.zmp[0, :2] if zmp.valid[0] else None
        if zmp.valid[0]:
            polygon = support_polygon(_soles(scene, data), zmp.in_contact[0], sole)
            log["margins"].append(signed_distance(zmp.zmp[0, :2], polygon))
        if data.xpos[index.waist_body, 2] < 0.6 * waist0[2]:
            log["fell"] = True
            break
    log["displacement"] = data.xpos[index.waist_body, :2] - waist0[:2]
    log["final_feet"] = _soles(scene, data)
    log["initial_feet"] = controller.initial_feet
    return log


# --------------------------------------------------------------------------- validation
def test_config_messages():
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(period=0.0)
    assert str(err.value) == "WalkingControllerConfig.period must be finite and > 0, got 0.0"
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(ik_iterations=0)
    assert str(err.value) == "WalkingControllerConfig.ik_iterations must be an integer ≥ 1, got 0"
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(single_support=0.7013)
    assert str(err.value) == (
        "WalkingControllerConfig.single_support = 0.7013 s must be a whole number of control "
        "periods (0.005 s)"
    )
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(dcm_gain=-1.0)
    assert str(err.value) == "WalkingControllerConfig.dcm_gain must be finite and ≥ 0, got -1.0"
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(transfer="cubic")
    assert (
        str(err.value)
        == "WalkingControllerConfig.transfer must be 'linear' or 'smooth', got 'cubic'"
    )


def test_command_messages():
    with pytest.raises(ControllerConfigError) as err:
        WalkingCommand(base_velocity=(0.1, 0.0), reference_pose=[0.0, 0.0, 0.0])
    assert str(err.value) == (
        "WalkingCommand needs exactly one of base_velocity (v [m/s], ω [rad/s]) and "
        "reference_pose ([x, y, ψ]); pass base_velocity=None with a reference_pose"
    )
    with pytest.raises(ControllerConfigError) as err:
        WalkingCommand(hand_targets=(None,))
    assert str(err.value) == (
        "WalkingCommand.hand_targets must be (right, left), each a Pose in {W} or None"
    )
    pose = Pose(np.zeros(3), np.eye(3))
    command = WalkingCommand(
        base_velocity=None, reference_pose=[1, 2, 0.1], hand_targets=(pose, None)
    )
    assert command.reference_pose.tolist() == [1.0, 2.0, 0.1]
    with pytest.raises(ControllerConfigError) as err:
        WalkingCommand(first_stance_side=[0.0, 0.0])
    assert str(err.value) == (
        "WalkingCommand.first_stance_side must be a non-zero (2,) direction in the ground "
        "plane, got [0, 0]"
    )
    with pytest.raises(ValueError, match=r"first_stance_side"):
        WalkingCommand(first_stance_side=[0.0, 1.0, 0.0])
    assert WalkingCommand(first_stance_side=(0, 2)).first_stance_side.tolist() == [0.0, 2.0]


def test_controller_rejects_bad_feet(humanoid):
    with pytest.raises(ControllerConfigError) as err:
        WalkingController(humanoid, np.zeros((2, 3)))
    assert str(err.value) == (
        "feet_poses: the soles are 0.000 m apart; expected the two feet side by side, 0.05–1 m "
        "apart (rows right, left)"
    )


def test_swing_levelling_config_messages():
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(swing_levelling=1)
    assert str(err.value) == "WalkingControllerConfig.swing_levelling must be a bool, got 1"
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(swing_levelling_release=0.0)
    assert str(err.value) == (
        "WalkingControllerConfig.swing_levelling_release must be finite and > 0, got 0.0"
    )
    with pytest.raises(ControllerConfigError) as err:
        WalkingControllerConfig(swing_levelling_ramp=0.7)
    assert str(err.value) == (
        "WalkingControllerConfig.swing_levelling_ramp = 0.7 s must be shorter than the single "
        "support (0.7 s): the correction must be complete before touch-down"
    )


# --------------------------------------------------------------------------- swing levelling
def test_swing_levelling_puts_the_sole_flat_from_a_tilted_waist(humanoid):
    """The body tilted about the stance ankle (docs/design.md, "Four humanoids: landing flat":
    the stance foot's damping offset, about 10 mrad) carries the swing sole with it: toe down
    and off its planned height. The correction of the six swing-leg joints puts the sole back
    at its planned height, roll and pitch in {W}; x, y and yaw stay with the leg."""
    model = humanoid.model
    data = model.createData()
    q = humanoid.q_half_sitting.copy()
    pin.framesForwardKinematics(model, data, q)
    sole_id = humanoid.frame_id(C.SOLE_SITES["left"])
    stance_id = humanoid.frame_id(C.SOLE_SITES["right"])
    waist_ref = data.oMi[1].copy()
    planned = data.oMf[sole_id].copy()  # the reference leg reaches the plan
    leg_reference = waist_ref.actInv(planned)
    # the real body: pitched 10 mrad and rolled 4 mrad about the stance ankle
    ankle = data.oMf[stance_id].translation + np.array([0.0, 0.0, 0.105])
    tilt_rotation = pin.rpy.rpyToMatrix(0.004, 0.010, 0.0)
    tilt = pin.SE3(tilt_rotation, ankle - tilt_rotation @ ankle)
    waist = tilt * waist_ref
    columns = [6 + C.ACTUATED_JOINTS.index(n) for n in C.LEG_JOINTS["left"]]
    jacobian = pin.computeFrameJacobian(model, data, q, sole_id, pin.LOCAL)[:, columns]
    dq = swing_levelling_correction(leg_reference, waist, planned, jacobian)

    def sole_from(waist_pose, q_joints):
        moved = q_joints.copy()
        moved[:7] = pin.SE3ToXYZQUAT(waist_pose)
        pin.framesForwardKinematics(model, data, moved)
        return data.oMf[sole_id].copy()

    uncorrected = sole_from(waist, q)
    corrected_q = q.copy()
    corrected_q[[c + 1 for c in columns]] += dq  # q has one more coordinate (the quaternion)
    corrected = sole_from(waist, corrected_q)
    # without the correction the sole is off by the tilt: toe down 10 mrad, about a mm high/low
    assert np.arccos(uncorrected.rotation[2, 2]) > 0.009
    assert abs(uncorrected.translation[2] - planned.translation[2]) > 5e-4
    # with it: flat and at the planned height to second order in the tilt
    assert np.arccos(min(1.0, corrected.rotation[2, 2])) < 2e-4
    assert abs(corrected.translation[2] - planned.translation[2]) < 2e-5
    # x, y and yaw are not corrected: they stay where the tilted leg puts them (within 0.1 mm)
    np.testing.assert_allclose(corrected.translation[:2], uncorrected.translation[:2], atol=1e-4)


# --------------------------------------------------------------------------- load split
def test_split_between_feet_reproduces_the_zmp():
    feet = np.array([[0.0, -0.1], [0.2, 0.1]])
    rng = np.random.default_rng(3)
    for _ in range(20):
        t = rng.uniform(0, 1)
        zmp = feet[0] + t * (feet[1] - feet[0]) + rng.normal(0, 0.01, 2)
        alpha, cop = split_between_feet(zmp, feet, None)
        assert alpha.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(alpha @ cop, zmp, atol=1e-12)
    alpha, cop = split_between_feet([0.01, 0.1], feet, Foot.LEFT)
    assert alpha.tolist() == [0.0, 1.0]
    np.testing.assert_allclose(cop[1], [0.01, 0.1])


# --------------------------------------------------------------------------- closed loop
def test_layering_no_simulator_imports():
    tree = ast.parse(inspect.getsource(walking))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)} | {
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
    }
    assert not any(name.startswith("coop_envs.sim") for name in imported)
    assert "mujoco" not in imported


def test_stands_with_margin(scene, humanoid):
    log = _run(scene, humanoid, 2.0, lambda t: WalkingCommand())
    assert not log["fell"]
    margins = np.array(log["margins"])[60:]  # after the 0.3 s landing of the keyframe
    assert margins.min() >= 0.03
    assert log["touchdowns"] == 0
    # the waist only moves as the CoM settles over the mid-point of the soles (≈ 1.3 cm back)
    assert np.linalg.norm(log["displacement"]) < 0.025


def test_walking_free_the_first_stance_foot_follows_the_commanded_side(scene, humanoid):
    """A straight start swings the right foot first; with ``first_stance_side`` toward −y the
    stance is the right foot (further along −y), so the left one swings first."""

    def first_stance(command_at):
        log = _run(scene, humanoid, 2.5, command_at)
        phases = [o.diagnostics.phase for o in log["outputs"]]
        return next(SupportPhase(p) for p in phases if p != SupportPhase.DOUBLE)

    def walk(side):
        return lambda t: WalkingCommand(
            base_velocity=(0.1 if t > 0.2 else 0.0, 0.0), first_stance_side=side
        )

    assert first_stance(walk(None)) == SupportPhase.LEFT
    assert first_stance(walk((0.0, -1.0))) == SupportPhase.RIGHT


def test_outputs_depend_on_the_sensor_readings_only(scene, humanoid):
    """Replaying the recorded readings to a fresh controller, with no simulator at all, gives
    the same commands: nothing but the readings (and the start pose) enters the controller."""
    command = lambda t: WalkingCommand(base_velocity=(0.1 if t > 0.2 else 0.0, 0.0))  # noqa: E731
    log = _run(scene, humanoid, 0.6, command, record_readings=True)
    replay = WalkingController(humanoid, log["initial_feet"])
    for k, reading in enumerate(log["readings"]):
        frozen = SensorReading(*(np.array(f, copy=True) for f in reading))
        for field in frozen:
            field.setflags(write=False)
        out = replay.step(frozen, command(k * 0.005))
        np.testing.assert_array_equal(out.q_des, log["outputs"][k].q_des)
        np.testing.assert_array_equal(out.tau_ff, log["outputs"][k].tau_ff)
    # a reading perturbed in its ankle F/T changes the desired ZMP and the ankle commands
    perturbed = log["readings"][-1]._replace(
        ground_wrench=log["readings"][-1].ground_wrench + np.array([0, 0, 0, 20.0, 0, 0])
    )
    twin = WalkingController(humanoid, log["initial_feet"])
    for k, reading in enumerate(log["readings"][:-1]):
        twin.step(reading, command(k * 0.005))
    out = twin.step(perturbed, command(len(log["readings"]) * 0.005))
    assert not np.array_equal(out.q_des, log["outputs"][-1].q_des)


def test_hand_targets_move_the_hands_in_the_reference(scene, humanoid):
    data = scene.make_data("stand")
    reading = SensorReadout(scene).read(data)
    mine = SensorReading(*(field[0] for field in reading))
    controller = WalkingController(humanoid, _soles(scene, data))
    controller.step(mine)
    humanoid.forward(controller.reference_configuration)
    position, rotation = humanoid.frame_pose("grasp_right")
    target = Pose(position + np.array([0.03, 0.0, 0.02]), rotation)
    for _ in range(10):
        out = controller.step(mine, WalkingCommand(hand_targets=(target, None)))
    humanoid.forward(controller.reference_configuration)
    np.testing.assert_allclose(humanoid.frame_pose("grasp_right")[0], target.position, atol=1e-4)
    assert np.all(np.isfinite(out.q_des)) and out.diagnostics.ik_error < 1e-4


def test_walks_forward(scene, humanoid):
    log = _run(scene, humanoid, 5.0, lambda t: WalkingCommand(base_velocity=(0.1, 0.0)))
    assert not log["fell"]
    assert log["touchdowns"] >= 3
    assert log["displacement"][0] > 0.1
    assert abs(log["displacement"][1]) < 0.05
    assert np.array(log["margins"])[60:].min() > 0.0
    # the state estimate from encoders + IMU + the planned footprints stays within a centimetre
    # of the simulator's CoM (the period's lag at 0.1 m/s is 0.5 mm)
    com_error = np.linalg.norm(np.array(log["com_error"])[60:], axis=1)
    assert com_error.max() < 0.015
    # its ZMP from the F/T with its own FK matches the read-out's with the simulator's FK
    zmp_error = np.linalg.norm(np.array(log["zmp_error"])[60:], axis=1)
    assert np.median(zmp_error) < 0.002
    timings = log["outputs"][-1].diagnostics.timings
    assert timings.total >= timings.ik > 0.0


def test_swing_levelling_lands_the_foot_flat(scene, humanoid):
    """Walking backward, the foot damping's stance-ankle offset tilts the body and the swing
    foot lands tilted (measured: 0.10° and 0.14° at the two touch-downs of 4 s); with the swing
    levelling, the default, it lands flat (0.006°). With four humanoids the same tilt, 0.6°,
    put the ZMP on a toe edge (docs/design.md, "Four humanoids: landing flat")."""
    command = lambda t: WalkingCommand(base_velocity=(-0.1 if t > 0.2 else 0.0, 0.0))  # noqa: E731
    before = _run(
        scene, humanoid, 4.0, command, config=WalkingControllerConfig(swing_levelling=False)
    )
    levelled = _run(scene, humanoid, 4.0, command)
    assert not before["fell"] and not levelled["fell"]
    assert len(before["touchdown_tilt"]) == len(levelled["touchdown_tilt"]) == 2
    assert min(before["touchdown_tilt"]) > np.radians(0.07)
    assert max(levelled["touchdown_tilt"]) < np.radians(0.02)


def test_reference_pose_mode_steps_to_the_reference(scene, humanoid):
    data = scene.make_data("stand")
    feet = _soles(scene, data)
    target = np.array([feet[:, 0].mean() + 0.15, 0.0, 0.0])
    log = _run(
        scene,
        humanoid,
        4.5,
        lambda t: WalkingCommand(base_velocity=None, reference_pose=target),
    )
    assert not log["fell"]
    assert log["touchdowns"] >= 2
    np.testing.assert_allclose(log["final_feet"][:, 0], target[0], atol=0.03)


def test_mean_heading_has_no_jump_at_pi():
    assert mean_heading([3.1, -3.1]) == pytest.approx(-np.pi)
    assert mean_heading([0.1, 0.3]) == pytest.approx(0.2)
    assert mean_heading([-3.0, 2.9]) == pytest.approx(2.9 + 0.5 * (2 * np.pi - 5.9))


def test_the_swing_soles_local_jacobians_are_pinocchios_bit_for_bit(humanoid):
    """servo_commands' swing-levelling Jacobians, for many robots at once, are
    ``pin.getFrameJacobian(…, LOCAL)`` on the leg's columns, bit for bit (the sign of zero
    included), at random measured postures."""
    rng = np.random.default_rng(7)
    feet = np.array([[0.0, -0.1, 0.0], [0.0, 0.1, 0.0]])
    walkers = [WalkingController(humanoid, feet) for _ in range(6)]
    model = humanoid.model
    samples = []
    for r, walker in enumerate(walkers):
        q = pin.randomConfiguration(
            model, model.lowerPositionLimit.clip(-3, 3), model.upperPositionLimit.clip(-3, 3)
        )
        q[:3] = rng.normal(size=3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        data = walker.estimator.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        samples.append(SimpleNamespace(swing_foot=r % 2))
    rows = [0, 1, 3, 4, 5]
    jacobians = _swing_jacobians(walkers, samples, rows)
    for j, i in enumerate(rows):
        walker, k = walkers[i], samples[i].swing_foot
        expected = pin.getFrameJacobian(
            model, walker.estimator.data, walker._sole_ids[k], pin.LOCAL
        )[:, walker._leg_columns[k]]
        np.testing.assert_array_equal(jacobians[j], expected)
        np.testing.assert_array_equal(np.signbit(jacobians[j]), np.signbit(expected))
    assert _swing_jacobians(walkers, samples, []).shape == (0, 6, 6)
