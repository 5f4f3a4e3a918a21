"""The batched state estimate (step 1 of the walking loop) and the batched load split."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest

from coop_envs.controllers.estimation import (
    EstimateRequest,
    anchored,
    estimate,
    hand_poses,
    measure_kinematics,
)
from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore, robot_readings
from coop_envs.walking.balance import DOUBLE_SUPPORT, load_shares
from coop_envs.walking.footsteps import SupportPhase


@pytest.fixture(scope="module")
def walking_robots():
    """Four robots of two teams, each at its own instant of a walk (the second team 0.5 s
    later), with their readings and a plan to anchor on."""
    robots = []
    for seed, periods in ((0, 420), (1, 520)):
        core = CarryCore(EnvConfig(n_robots=2), duration=4.0)
        core.reset(np.random.default_rng(seed))
        for _ in range(periods):
            core.control_step()
        readings = robot_readings(core.reading, 2)
        for walker, reading, diagnostics in zip(
            core.team.walkers, readings, core.record.diagnostics.walking, strict=True
        ):
            robots.append((walker, reading, diagnostics, core))
    return robots


def _requests(robots, stances):
    return [
        EstimateRequest(
            walker.estimator,
            diagnostics.zmp_planned,
            diagnostics.feet_planned,
            stance,
            reading.ground_wrench,
        )
        for (walker, reading, diagnostics, _), stance in zip(robots, stances, strict=True)
    ]


def _state(walker):
    est = walker.estimator
    return est.com_velocity.copy(), est.anchor_alpha.copy(), est.anchor_feet.copy()


def _restore(walker, state):
    est = walker.estimator
    est.com_velocity, est.anchor_alpha, est.anchor_feet = (x.copy() for x in state)


def test_a_batch_of_robots_equals_each_robot_alone_bit_for_bit(walking_robots):
    stances = [DOUBLE_SUPPORT, 0, 1, DOUBLE_SUPPORT]
    states = [_state(w) for w, *_ in walking_robots]
    alone = []
    for robot, stance in zip(walking_robots, stances, strict=True):
        walker, reading = robot[:2]
        measure_kinematics([walker.kinematics_request(reading)])
        hands = hand_poses([walker.estimator])
        (one,) = estimate(_requests([robot], [stance]))
        alone.append((hands, one, _state(walker)))
    for walker, state in zip((w for w, *_ in walking_robots), states, strict=True):
        _restore(walker, state)
    walkers = [w for w, *_ in walking_robots]
    measure_kinematics([w.kinematics_request(r) for w, r, *_ in walking_robots])
    positions, rotations = hand_poses([w.estimator for w in walkers])
    # rows out of the batch's order are gathered, not mixed up
    reordered = [walkers[k].estimator for k in (3, 1)]
    np.testing.assert_array_equal(hand_poses(reordered)[0], positions[[3, 1]])
    together = estimate(_requests(walking_robots, stances))
    for r, ((hands, one, state), batched) in enumerate(zip(alone, together, strict=True)):
        np.testing.assert_array_equal(positions[r], hands[0][0])
        np.testing.assert_array_equal(rotations[r], hands[1][0])
        for name in ("base_position", "waist_rotation", "com", "com_velocity", "ft_positions"):
            np.testing.assert_array_equal(getattr(batched, name), getattr(one, name), name)
        for field, value in zip(batched.zmp, one.zmp, strict=True):
            np.testing.assert_array_equal(field, value)
        for value, expected in zip(_state(walkers[r]), state, strict=True):
            np.testing.assert_array_equal(value, expected)


def test_the_anchored_base_velocity_stops_the_loaded_soles(walking_robots):
    """The base linear velocity of the estimate is the one for which the load-weighted sole
    velocity vanishes, Σ_k α_k v_k = 0 (Pinocchio's own frame velocities, checked here)."""
    kin_rows = [
        a.row()
        for a in measure_kinematics([w.kinematics_request(r) for w, r, *_ in walking_robots])
    ]
    kin = type(kin_rows[0])(*(np.stack(f) for f in zip(*kin_rows, strict=True)))
    alpha = np.array([[0.3, 0.7], [1.0, 0.0], [0.0, 1.0], [0.5, 0.5]])
    feet = np.array([d.feet_planned for *_, d, _ in walking_robots])
    at = anchored(kin, alpha, feet)
    for r, ((walker, reading, _, _), a) in enumerate(zip(walking_robots, alpha, strict=True)):
        model = walker.estimator.model
        data = model.createData()
        q = kin.q[r].copy()
        q[:3] = at.base_position[r]
        base_world = at.com_velocity[r] - kin.com_velocity[r]  # the base velocity added
        v = np.concatenate(
            [kin.waist_rotation[r].T @ base_world, reading.imu_gyro, reading.joint_vel]
        )
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        soles = [
            pin.getFrameVelocity(model, data, f, pin.LOCAL_WORLD_ALIGNED).linear
            for f in walker.estimator.sole_frames
        ]
        np.testing.assert_allclose(a[0] * soles[0] + a[1] * soles[1], 0.0, atol=1e-12)
        # and the anchored soles sit on their plan, weighted
        placed = [data.oMf[f].translation for f in walker.estimator.sole_frames]
        planned = np.column_stack([feet[r, :, :2], np.zeros(2)])
        np.testing.assert_allclose(a @ (np.array(placed) - planned), 0.0, atol=1e-12)


def test_the_estimated_com_follows_the_simulator(walking_robots):
    """The CoM of the estimate (encoders, IMU, anchored on the planned soles) against the
    simulator's, while walking: within a few millimetres."""
    measure_kinematics([w.kinematics_request(r) for w, r, *_ in walking_robots])
    stances = [
        DOUBLE_SUPPORT if d.phase == SupportPhase.DOUBLE else int(d.phase)
        for *_, d, _ in walking_robots
    ]
    assert DOUBLE_SUPPORT in stances and len(set(stances)) > 1  # both kinds of support
    together = estimate(_requests(walking_robots, stances))
    for (_, _, _, core), one, i in zip(walking_robots, together, (0, 1, 0, 1), strict=True):
        true = core.data.subtree_com[core.scene.robots[i].waist_body]
        assert np.abs(one.com - true).max() < 0.01, (one.com, true)


def test_load_shares_put_the_resultant_on_the_zmp():
    rng = np.random.default_rng(4)
    count = 40
    feet = rng.normal(0.0, 0.2, (count, 2, 2))
    t = rng.uniform(0.0, 1.0, count)
    zmp = feet[:, 0] + t[:, None] * (feet[:, 1] - feet[:, 0]) + rng.normal(0, 0.01, (count, 2))
    stance = np.where(rng.uniform(size=count) < 0.3, rng.integers(0, 2, count), DOUBLE_SUPPORT)
    alpha, cop = load_shares(zmp, feet, stance)
    np.testing.assert_allclose(alpha.sum(axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(np.einsum("rk,rki->ri", alpha, cop), zmp, atol=1e-12)
    single = stance != DOUBLE_SUPPORT
    assert np.all(alpha[single, stance[single]] == 1.0)
    np.testing.assert_array_equal(cop[single, 0], zmp[single])
    for r in range(count):  # each row is that robot alone, bit for bit
        one_alpha, one_cop = load_shares(zmp[r : r + 1], feet[r : r + 1], stance[r : r + 1])
        np.testing.assert_array_equal(one_alpha[0], alpha[r])
        np.testing.assert_array_equal(one_cop[0], cop[r])


def test_load_shares_clip_outside_the_segment():
    feet = np.array([[[0.0, -0.1], [0.0, 0.1]]])
    alpha, _ = load_shares(np.array([[0.0, 0.3]]), feet, [DOUBLE_SUPPORT])
    assert alpha[0].tolist() == [0.0, 1.0]


def test_the_estimate_needs_the_kinematics_first():
    core = CarryCore(EnvConfig(n_robots=2), duration=1.0)
    core.reset(np.random.default_rng(0))
    walker = core.team.walkers[0]
    walker.estimator.measured = None
    with pytest.raises(RuntimeError, match="measure_kinematics"):
        hand_poses([walker.estimator])


def _kinematics_by_pinocchio(estimator, request_q, request_v):
    """The fields of one robot's kinematics read as Pinocchio gives them (placements'
    ``homogeneous``, ``getFrameJacobian``), on data of its own."""
    model = estimator.model
    data = model.createData()
    pin.computeJointJacobians(model, data, request_q)
    pin.updateFramePlacements(model, data)
    pin.centerOfMass(model, data, request_q, request_v, False)
    placements = np.array([data.oMf[i].homogeneous for i in estimator.frames])
    jacobians = np.empty((1, 2, 3, model.nv - 3))
    for k, frame in enumerate(estimator.sole_frames):
        jacobians[0, k] = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3, 3:]
    velocity = np.matmul(jacobians, request_v[None, None, 3:, None])[0, ..., 0]
    return placements, data.oMi[1].homogeneous, data.com[0].copy(), data.vcom[0].copy(), velocity


def test_measured_kinematics_are_pinocchios_bit_for_bit(walking_robots):
    """The frames, the root, the CoM and the soles' velocities gathered through the views and
    the soles' Jacobians computed for all robots at once are Pinocchio's own, to the bit."""
    walkers = [w for w, *_ in walking_robots]
    answers = measure_kinematics([w.kinematics_request(r) for w, r, *_ in walking_robots])
    for walker, answer in zip(walkers, answers, strict=True):
        kin = answer.row()
        v = np.zeros(walker.estimator.model.nv)
        request = walker.kinematics_request(walking_robots[walkers.index(walker)][1])
        v[3:6], v[6:] = request.imu_gyro, request.joint_vel
        placements, root, com, com_velocity, velocity = _kinematics_by_pinocchio(
            walker.estimator, kin.q, v
        )
        for field, expected in (
            (kin.soles, placements[0:2, :3, 3]),
            (kin.ft_positions, placements[2:4, :3, 3]),
            (kin.ft_rotations, placements[2:4, :3, :3]),
            (kin.grasp_positions, placements[4:6, :3, 3]),
            (kin.grasp_rotations, placements[4:6, :3, :3]),
            (kin.waist_rotation, root[:3, :3]),
            (kin.waist_position, root[:3, 3]),
            (kin.com, com),
            (kin.com_velocity, com_velocity),
            (kin.sole_velocity, velocity),
        ):
            assert np.ascontiguousarray(field).tobytes() == np.ascontiguousarray(expected).tobytes()


def test_a_copy_given_data_of_its_own_reads_its_own_data(walking_robots):
    """A shallow copy of an estimator with a new ``data`` (as the observations' initial CoM
    makes) and a deep copy measure what the estimator measures, and leave its data alone."""
    walker, reading = walking_robots[1][:2]
    est = walker.estimator
    (answer,) = measure_kinematics([walker.kinematics_request(reading)])
    expected = [np.array(field) for field in answer.row()]
    shallow = copy.copy(est)
    shallow.data = est.model.createData()
    deep = copy.deepcopy(est)
    other, other_reading = walking_robots[2][:2]
    measure_kinematics([other.kinematics_request(other_reading)])  # est's data unchanged
    for twin in (shallow, deep):
        request = walker.kinematics_request(reading)._replace(estimator=twin)
        (again,) = measure_kinematics([request, other.kinematics_request(other_reading)])[:1]
        for field, value in zip(again.row(), expected, strict=True):
            assert np.array(field).tobytes() == value.tobytes()
    assert est.data is not shallow.data and est.views()[2] is not shallow.views()[2]
