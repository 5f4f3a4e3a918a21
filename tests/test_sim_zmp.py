"""Tests of coop_envs.sim.zmp: the ankle F/T ZMP equals the contact CoP; feet in the air."""

import mujoco
import numpy as np
import pytest

from coop_envs._validation import ShapeError
from coop_envs.sim.scene import Scene, SceneConfig
from coop_envs.sim.sensors import SensorReadout
from coop_envs.sim.zmp import contact_cop, zmp_from_ankle_ft
from coop_envs.spatial import so3_exp

CHEST_PITCH = 13  # index in ACTUATED_JOINTS
LEFT_HIP_PITCH, LEFT_KNEE, LEFT_ANKLE_PITCH, RIGHT_ANKLE_PITCH = 8, 9, 10, 4


def test_point_forces_give_their_centre_of_pressure():
    rng = np.random.default_rng(0)
    d = 0.04
    for _ in range(20):
        rot = np.stack([so3_exp(0.2 * rng.normal(size=3)) for _ in range(2)])  # (2, 3, 3)
        origin = rng.normal(size=(2, 3))
        point_local = np.column_stack(
            [rng.uniform(-0.1, 0.1, 2), rng.uniform(-0.07, 0.07, 2), [-d, -d]]
        )
        force_local = np.column_stack([rng.normal(size=(2, 2)), rng.uniform(50, 500, 2)])
        wrench = np.concatenate([force_local, np.cross(point_local, force_local)], axis=1)
        est = zmp_from_ankle_ft(wrench, origin, rot, d)
        point_world = origin + np.einsum("kij,kj->ki", rot, point_local)
        np.testing.assert_allclose(est.foot_zmp, point_world, atol=1e-12)
        fz = np.einsum("kij,kj->ki", rot, force_local)[:, 2]
        np.testing.assert_allclose(est.zmp, fz @ point_world / fz.sum(), atol=1e-12)
        assert est.valid and np.all(est.in_contact)


def test_a_foot_in_the_air_does_not_count_and_none_gives_no_zmp():
    rot = np.stack([np.eye(3)] * 2)
    origin = np.array([[0.0, -0.1, 0.04], [0.0, 0.1, 0.04]])
    wrench = np.array([[0, 0, 300.0, 3.0, -6.0, 0], [0.1, 0, 1.0, 5.0, 2.0, 0]])
    one = zmp_from_ankle_ft(wrench, origin, rot, 0.04, min_normal_force=5.0)
    np.testing.assert_array_equal(one.in_contact, [True, False])
    np.testing.assert_allclose(one.zmp, [0.02, -0.09, 0.0])
    np.testing.assert_array_equal(one.foot_zmp[1], 0.0)
    none = zmp_from_ankle_ft(np.zeros((2, 6)), origin, rot, 0.04)
    assert not none.valid
    np.testing.assert_array_equal(none.zmp, 0.0)
    assert np.all(np.isfinite(none.foot_zmp))


def test_batched_over_robots():
    rot = np.broadcast_to(np.eye(3), (3, 2, 3, 3))
    origin = np.zeros((3, 2, 3))
    wrench = np.zeros((3, 2, 6))
    wrench[:, :, 2] = 100.0
    wrench[1] = 0.0
    est = zmp_from_ankle_ft(wrench, origin, rot, 0.05)
    np.testing.assert_array_equal(est.valid, [True, False, True])
    assert est.zmp.shape == (3, 3)


def test_bad_input():
    with pytest.raises(
        ShapeError, match=r"^ground_wrench must have shape \(\.\.\., 2, 6\), got \(6,\)$"
    ):
        zmp_from_ankle_ft(np.zeros(6), np.zeros((2, 3)), np.zeros((2, 3, 3)), 0.04)
    with pytest.raises(
        ShapeError, match=r"^sensor_rotation must have shape \(2, 3, 3\), got \(3, 3\)$"
    ):
        zmp_from_ankle_ft(np.zeros((2, 6)), np.zeros((2, 3)), np.eye(3), 0.04)
    with pytest.raises(ValueError, match=r"^min_normal_force must be > 0 \[N\], got 0.0$"):
        zmp_from_ankle_ft(np.zeros((2, 6)), np.zeros((2, 3)), np.zeros((2, 3, 3)), 0.04, 0.0)


def _zmp_and_cop(scene, data):
    readout = SensorReadout(scene)
    reading = readout.read(data)
    robot = scene.robots[0]
    sites = robot.ankle_ft_sites
    est = zmp_from_ankle_ft(
        reading.ground_wrench[0],
        data.site_xpos[sites],
        data.site_xmat[sites].reshape(2, 3, 3),
        readout.ft_heights[0],
    )
    batched = readout.zmp(data, reading)
    np.testing.assert_allclose(batched.zmp[0], est.zmp, atol=1e-15)
    np.testing.assert_array_equal(batched.valid[0], est.valid)
    cop, fz = contact_cop(scene.model, data, robot.sole_geoms)
    return est, cop, fz


def test_double_support_zmp_equals_the_contact_cop():
    scene = Scene(SceneConfig(n_robots=1, with_object=False))
    data = scene.make_data("stand")
    posture = scene.params.half_sitting()
    posture[CHEST_PITCH] = 0.3  # lean forward: the CoP moves towards the toes
    data.qpos[7:] = posture
    scene.set_servo(data, posture[None])
    for _ in range(100):
        scene.step(data)
    mujoco.mj_forward(scene.model, data)
    est, cop, fz = _zmp_and_cop(scene, data)
    assert np.all(est.in_contact) and est.valid
    np.testing.assert_allclose(est.zmp[:2], cop[:2], atol=1e-4)
    assert est.normal_force.sum() == pytest.approx(fz, rel=1e-5)  # foot inertia neglected
    soles = data.site_xpos[scene.robots[0].sole_sites]
    assert est.zmp[0] > soles[:, 0].mean() + 0.01


def _pinned_scene(height_offset):
    """One robot whose waist is welded to a mocap body (appended, so no id shifts)."""
    scene = Scene(SceneConfig(n_robots=1, with_object=False))
    x, y, z, _ = scene.base_poses[0]
    pin = scene.spec.worldbody.add_body(name="pin", pos=[x, y, z + height_offset], mocap=True)
    pin.add_site(name="pin_site")
    scene.spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_SITE,
        name1="humanoid_0/imu",
        name2="pin_site",
    )
    scene.model = scene.spec.compile()
    return scene


def test_single_support_zmp_equals_the_contact_cop():
    scene = _pinned_scene(-0.004)  # waist pushed down 4 mm: the stance foot presses the floor
    data = scene.make_data("stand")
    posture = scene.params.half_sitting()
    posture[LEFT_HIP_PITCH] -= 0.3  # lift the left foot
    posture[LEFT_KNEE] += 0.6
    posture[LEFT_ANKLE_PITCH] -= 0.3
    posture[RIGHT_ANKLE_PITCH] += 0.03  # toe down: the CoP moves forward
    scene.set_servo(data, posture[None])
    for _ in range(60):
        scene.step(data)
    mujoco.mj_forward(scene.model, data)
    est, cop, _ = _zmp_and_cop(scene, data)
    np.testing.assert_array_equal(est.in_contact, [True, False])
    np.testing.assert_allclose(est.zmp[:2], cop[:2], atol=1e-4)
    sole = data.site_xpos[scene.robots[0].sole_sites[0]]
    assert est.zmp[0] > sole[0] + 0.03


def test_zmp_of_each_robot_in_a_scene():
    scene = Scene(SceneConfig(n_robots=2))
    data = scene.make_data("grasp")
    for _ in range(100):
        scene.step(data)
    mujoco.mj_forward(scene.model, data)
    est = SensorReadout(scene).zmp(data)
    assert est.zmp.shape == (2, 3) and np.all(est.valid)
    for k, robot in enumerate(scene.robots):
        cop, _ = contact_cop(scene.model, data, robot.sole_geoms)
        np.testing.assert_allclose(est.zmp[k, :2], cop[:2], atol=1e-4)


def test_both_feet_in_the_air():
    scene = _pinned_scene(0.05)
    data = scene.make_data("stand")
    for _ in range(20):
        scene.step(data)
    mujoco.mj_forward(scene.model, data)
    est, cop, fz = _zmp_and_cop(scene, data)
    assert not est.valid and not np.any(est.in_contact)
    np.testing.assert_array_equal(est.zmp, 0.0)
    assert fz == 0.0
    np.testing.assert_array_equal(cop, 0.0)
