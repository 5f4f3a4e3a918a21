"""Tests of coop_envs.robot.model: Pinocchio agrees with MuJoCo on one file."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from coop_envs.robot import constants as C
from coop_envs.robot.model import HumanoidModel, UnknownFrameError

FRAMES = (C.IMU_SITE, *C.SOLE_SITES.values(), *C.GRASP_SITES.values(), *C.FT_SITES)
TOL = 1e-8


@pytest.fixture(scope="module", params=["hrp2_like", "hoap2_like"])
def robot(request):
    return HumanoidModel(request.param)


def _random_state(model: mujoco.MjModel, rng):
    qpos = np.zeros(model.nq)
    qpos[:3] = rng.normal(size=3)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)
    qpos[7:] = rng.uniform(model.jnt_range[1:, 0], model.jnt_range[1:, 1])
    return qpos, rng.normal(size=model.nv), rng.normal(size=model.nv)


def test_frames_com_and_jacobians_agree_with_mujoco(robot):
    m = robot.mj_model
    data = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    for _ in range(10):
        qpos, qvel, _ = _random_state(m, rng)
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(m, data)
        robot.forward(robot.q_from_mujoco(qpos), robot.v_from_mujoco(qpos, qvel))
        # MuJoCo Jacobians are w.r.t. qvel (base linear velocity in {W}); Pinocchio's w.r.t. v
        dqvel_dv = np.eye(m.nv)
        dqvel_dv[:3, :3] = data.xmat[1].reshape(3, 3)
        for name in FRAMES:
            sid = m.site(name).id
            position, rotation = robot.frame_pose(name)
            np.testing.assert_allclose(position, data.site_xpos[sid], atol=TOL)
            np.testing.assert_allclose(rotation, data.site_xmat[sid].reshape(3, 3), atol=TOL)
            jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, data, jacp, jacr, sid)
            np.testing.assert_allclose(
                robot.frame_jacobian(name), np.vstack([jacp, jacr]) @ dqvel_dv, atol=TOL
            )
        np.testing.assert_allclose(robot.com(), data.subtree_com[0], atol=TOL)
        jac_com = np.zeros((3, m.nv))
        mujoco.mj_jacSubtreeCom(m, data, jac_com, 0)
        np.testing.assert_allclose(robot.com_jacobian(), jac_com @ dqvel_dv, atol=TOL)


def test_jacobian_matches_finite_differences(robot):
    rng = np.random.default_rng(1)
    qpos, _, _ = _random_state(robot.mj_model, rng)
    q = robot.q_from_mujoco(qpos)
    robot.forward(q)
    jac = robot.frame_jacobian("grasp_right")
    p0, r0 = robot.frame_pose("grasp_right")
    eps = 1e-7
    numeric = np.zeros_like(jac)
    for k in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[k] = eps
        robot.forward(pin.integrate(robot.model, q, dv))
        p1, r1 = robot.frame_pose("grasp_right")
        numeric[:3, k] = (p1 - p0) / eps
        numeric[3:, k] = pin.log3(r1 @ r0.T) / eps
    np.testing.assert_allclose(jac, numeric, atol=1e-5)


def test_coordinate_conversions_round_trip(robot):
    rng = np.random.default_rng(2)
    qpos, qvel, _ = _random_state(robot.mj_model, rng)
    q = robot.q_from_mujoco(qpos)
    np.testing.assert_array_equal(q[3:7], qpos[[4, 5, 6, 3]])
    np.testing.assert_allclose(robot.q_to_mujoco(q), qpos, atol=1e-15)
    v = robot.v_from_mujoco(qpos, qvel)
    np.testing.assert_allclose(robot.v_to_mujoco(qpos, v), qvel, atol=1e-14)
    # batched: (5, 35) at once
    batch = np.stack([qpos] * 5)
    np.testing.assert_allclose(robot.v_from_mujoco(batch, np.stack([qvel] * 5))[3], v)


def test_inverse_dynamics_equals_mj_inverse(robot):
    m = robot.mj_model
    data = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    for _ in range(3):
        qpos, qvel, qacc = _random_state(m, rng)
        qpos[7:] = 0.5 * (m.jnt_range[1:, 0] + m.jnt_range[1:, 1])  # no limit active
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos, qvel, qacc
        mujoco.mj_inverse(m, data)
        assert data.nefc == 0
        tau = robot.inverse_dynamics(
            robot.q_from_mujoco(qpos),
            robot.v_from_mujoco(qpos, qvel),
            robot.a_from_mujoco(qpos, qvel, qacc),
        )
        rot = data.xmat[1].reshape(3, 3)
        scale = np.abs(data.qfrc_inverse).max()
        np.testing.assert_allclose(tau[6:], data.qfrc_inverse[6:], atol=1e-10 * scale)
        np.testing.assert_allclose(tau[3:6], data.qfrc_inverse[3:6], atol=1e-10 * scale)
        # MuJoCo's base force is in {W}, Pinocchio's in the base frame
        np.testing.assert_allclose(tau[:3], rot.T @ data.qfrc_inverse[:3], atol=1e-10 * scale)


def test_external_wrenches_enter_as_jacobian_transpose(robot):
    rng = np.random.default_rng(4)
    qpos, qvel, qacc = _random_state(robot.mj_model, rng)
    q, v, a = robot.q_from_mujoco(qpos), robot.v_from_mujoco(qpos, qvel), qacc
    wrenches = {"sole_right": rng.normal(size=6), "grasp_left": rng.normal(size=6)}
    tau = robot.inverse_dynamics(q, v, a, wrenches)
    free = robot.inverse_dynamics(q, v, a)
    robot.forward(q)
    expected = free - sum(robot.frame_jacobian(k).T @ w for k, w in wrenches.items())
    np.testing.assert_allclose(tau, expected, atol=1e-10)


def test_half_sitting_and_drive_data(robot):
    assert robot.q_half_sitting.shape == (35,)
    assert robot.q_half_sitting[6] == 1.0  # x-y-z-w identity
    assert robot.armature.shape == robot.kp.shape == robot.kv.shape == (C.NUM_ACTUATED,)
    assert robot.mass == pytest.approx(robot.mj_model.body_mass.sum())


def test_unknown_frame(robot):
    with pytest.raises(
        UnknownFrameError,
        match=r"no frame named 'palm'; sites are \['imu', 'sole_right', 'sole_left', "
        r"'grasp_right', 'grasp_left', 'ankle_ft_right', 'ankle_ft_left', "
        r"'wrist_ft_right', 'wrist_ft_left'\], "
        r"or any body or joint name",
    ):
        robot.frame_id("palm")


def test_bad_q_shape(robot):
    with pytest.raises(ValueError, match=r"^q must have shape \(35,\), got \(34,\)$"):
        robot.forward(np.zeros(34))


def test_inverse_dynamics_at_is_inverse_dynamics_bit_for_bit(robot):
    """The control loop's variant, calls after calls with other frames (the joints a call set
    are cleared at the next): the checked method's results to the last bit."""
    rng = np.random.default_rng(5)
    names = ("sole_right", "sole_left", "grasp_right", "grasp_left")
    for chosen in (names, names[:2], (), names[1:], names[2:3], names):
        qpos, qvel, qacc = _random_state(robot.mj_model, rng)
        q, v, a = robot.q_from_mujoco(qpos), robot.v_from_mujoco(qpos, qvel), qacc
        wrenches = {name: 100.0 * rng.normal(size=6) for name in chosen}
        at = robot.inverse_dynamics_at(
            q, v, a, robot.wrench_frames(chosen), [wrenches[name] for name in chosen]
        )
        assert at.tobytes() == robot.inverse_dynamics(q, v, a, wrenches).tobytes()
