"""Tests of coop_envs.sim.scene: composition, layouts, keyframes, welds, config validation."""

import mujoco
import numpy as np
import pytest

from coop_envs.robot import constants as C
from coop_envs.sim.scene import (
    FLOOR_MATERIAL,
    OBJECT_BODY,
    ConfigError,
    Scene,
    SceneConfig,
    robot_colour,
    robot_prefix,
)

N = C.NUM_ACTUATED
ROBOT_BODIES = 34  # waist + 12 leg links + 2 feet + 2 chest links + head + 14 arm links + 2 hands


@pytest.fixture(scope="module")
def scenes():
    return {n: Scene(SceneConfig(n_robots=n)) for n in (1, 2, 4)}


@pytest.mark.parametrize("n", [1, 2, 4])
def test_counts(scenes, n):
    m = scenes[n].model
    assert m.nbody == 1 + n * ROBOT_BODIES + 1  # world, robots, object
    assert m.nu == n * 3 * N
    assert m.neq == 2 * n
    assert m.nq == n * (7 + N) + 7
    # the robot's own sensors, then x, y, z axes of its four F/T sites (the scene's)
    assert m.nsensor == n * (2 * N + 3 + 8 + 12)
    assert m.opt.timestep == 0.001
    assert m.body(robot_prefix(n - 1) + "waist").id > 0


def test_layout_two_facing(scenes):
    scene = scenes[2]
    a, b = scene.base_poses
    assert a[0] < 0 < b[0] and a[1] == b[1] == 0
    assert (a[3], b[3]) == (0.0, np.pi)  # A faces +x, B faces −x
    data = scene.make_data("grasp")
    # palms on the object's −x and +x faces, grasp z axes into the object
    half = 0.5 * scene.object_size[0]
    for robot, face in zip(scene.robots, (-half, half), strict=True):
        np.testing.assert_allclose(data.site_xpos[robot.grasp_sites][:, 0], face, atol=1e-9)
        z_axes = data.site_xmat[robot.grasp_sites].reshape(2, 3, 3)[:, :, 2]
        np.testing.assert_allclose(z_axes, [[-np.sign(face), 0, 0]] * 2, atol=1e-9)


def test_layout_two_pairs(scenes):
    scene = scenes[4]
    poses = scene.base_poses
    np.testing.assert_allclose(poses[:, 0] * [1, -1, 1, -1], poses[0, 0])  # A, C at −x; B, D at +x
    assert poses[0, 1] == poses[1, 1] < 0 < poses[2, 1] == poses[3, 1]  # A–B at −y, C–D at +y
    data = scene.make_data("grasp")
    hands_y = data.site_xpos[np.concatenate([r.grasp_sites for r in scene.robots])][:, 1]
    assert np.abs(hands_y).max() < 0.5 * scene.object_size[1]


def test_grasp_keyframe_welds_hold_without_violation(scenes):
    scene = scenes[2]
    data = scene.make_data("grasp")
    assert np.all(data.eq_active[scene.welds.ravel()])
    eq_rows = data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    assert eq_rows.sum() == 6 * scene.welds.size
    np.testing.assert_allclose(data.efc_pos[eq_rows], 0.0, atol=1e-12)


def test_stand_keyframe_has_no_active_weld_and_the_object_on_the_floor(scenes):
    scene = scenes[2]
    data = scene.make_data("stand")
    assert not np.any(data.eq_active)
    assert data.qpos[scene.object_qpos][2] == pytest.approx(0.5 * scene.object_size[2])
    np.testing.assert_allclose(
        data.ctrl[scene.position_actuators], np.tile(scene.params.half_sitting(), (2, 1))
    )


def test_reset_restores_the_keyframe(scenes):
    scene = scenes[2]
    data = scene.make_data("grasp")
    qpos0 = data.qpos.copy()
    data.qpos[:] += 0.1
    scene.set_grasp(data, False)
    scene.reset(data, "grasp")
    np.testing.assert_array_equal(data.qpos, qpos0)
    assert np.all(data.eq_active)
    with pytest.raises(KeyError, match=r"keyframe must be one of \('grasp', 'stand'\), got 'sit'"):
        scene.reset(data, "sit")


def test_weld_toggling(scenes):
    scene = scenes[2]
    data = scene.make_data("grasp")
    scene.set_grasp(data, False, robot=1, side="left")
    np.testing.assert_array_equal(data.eq_active[scene.welds], [[1, 1], [1, 0]])
    scene.set_grasp(data, False, robot=0)
    np.testing.assert_array_equal(data.eq_active[scene.welds], [[0, 0], [1, 0]])
    scene.set_grasp(data, True)
    assert np.all(data.eq_active)
    with pytest.raises(
        ValueError, match=r"side must be one of \('right', 'left'\) or None, got 'middle'"
    ):
        scene.set_grasp(data, True, side="middle")
    with pytest.raises(IndexError, match=r"robot must be in \[0, 2\), got 2"):
        scene.set_grasp(data, True, robot=2)


def test_released_object_falls_held_object_stays(scenes):
    scene = scenes[2]
    data = scene.make_data("grasp")
    z0 = data.qpos[scene.object_qpos][2]
    for _ in range(40):
        scene.step(data)
    assert data.qpos[scene.object_qpos][2] == pytest.approx(z0, abs=2e-3)
    scene.set_grasp(data, False)
    for _ in range(40):
        scene.step(data)
    assert data.qpos[scene.object_qpos][2] < z0 - 0.1


@pytest.mark.parametrize(
    ("robot", "keyframe", "n"), [("hrp2_like", "grasp", 2), ("hoap2_like", "stand", 1)]
)
def test_stands_still_under_the_servos(robot, keyframe, n):
    # 2 s in the half-sitting posture with zero feed-forward: the waist stays where it was
    scene = Scene(SceneConfig(n_robots=n, robot=robot, with_object=keyframe == "grasp"))
    data = scene.make_data(keyframe)
    waist = np.array([data.qpos[r.qpos][:3] for r in scene.robots])
    height = waist[0, 2]
    for _ in range(round(2.0 / scene.config.control_period)):
        scene.step(data)
    after = np.array([data.qpos[r.qpos][:3] for r in scene.robots])
    np.testing.assert_allclose(after, waist, atol=0.01 * height)
    for r in scene.robots:
        up = data.xmat[r.waist_body].reshape(3, 3)[:, 2]
        assert up[2] > np.cos(np.radians(2.0))
    assert np.abs(data.qvel).max() < 0.05


def test_set_servo_writes_the_three_groups(scenes):
    scene = scenes[2]
    data = scene.make_data("grasp")
    q = np.full((2, N), 0.1)
    scene.set_servo(data, q, qd_des=np.full((2, N), 0.2), tau_ff=np.full((2, N), 3.0))
    assert np.all(data.ctrl[scene.position_actuators] == 0.1)
    assert np.all(data.ctrl[scene.velocity_actuators] == 0.2)
    assert np.all(data.ctrl[scene.torque_actuators] == 3.0)
    with pytest.raises(ValueError, match=r"^q_des must have shape \(2, 28\), got \(28,\)$"):
        scene.set_servo(data, np.zeros(N))


def test_substeps_and_object_defaults():
    scene = Scene(SceneConfig(n_robots=1, timestep=0.002, control_period=0.004, object_mass=2.0))
    assert scene.n_substeps == 2
    assert scene.model.opt.timestep == 0.002
    assert scene.model.body("object").mass[0] == 2.0
    a, b, c = scene.object_size
    np.testing.assert_allclose(
        scene.model.body("object").inertia,
        2.0 / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b]),
    )
    custom = Scene(
        SceneConfig(n_robots=1, object_inertia=(0.1, 0.2, 0.25), object_size=(0.4, 0.8, 0.2))
    )
    np.testing.assert_allclose(custom.model.body("object").inertia, [0.1, 0.2, 0.25])


def test_without_object():
    scene = Scene(SceneConfig(n_robots=1, with_object=False))
    assert scene.model.neq == 0 and scene.model.nbody == 1 + ROBOT_BODIES
    with pytest.raises(
        RuntimeError, match=r"this scene has no object \(with_object=False\), so no grasp welds"
    ):
        scene.set_grasp(scene.make_data("stand"), True)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_robots": 3}, r"^n_robots must be one of \[1, 2, 4\], got 3$"),
        (
            {"layout": "circle"},
            r"^layout must be one of \['alone', 'facing', 'two_pairs'\], got 'circle'$",
        ),
        (
            {"n_robots": 2, "layout": "two_pairs"},
            r"^layout 'two_pairs' places 4 robot\(s\), but n_robots is 2; "
            r"use layout='facing' or None$",
        ),
        (
            {"robot": "atlas"},
            r"^robot must be one of \['hrp2_like', 'hoap2_like', 'g1'\], got 'atlas'$",
        ),
        ({"timestep": 0.0}, r"^timestep must be a positive number of seconds, got 0.0$"),
        (
            {"control_period": 0.0055},
            r"^control_period \(0.0055 s\) must be an integer multiple of timestep \(0.001 s\), "
            r"e.g. 0.005 s or 0.006 s$",
        ),
        (
            {"object_size": (0.5, -1.0, 0.3)},
            r"^object_size must be 3 positive numbers, got \(0.5, -1.0, 0.3\)$",
        ),
        (
            {"object_inertia": (1.0, 1.0, 3.0)},
            r"^object_inertia \(1.0, 1.0, 3.0\) violates the triangle inequality",
        ),
        ({"object_mass": -1.0}, r"^object_mass must be a positive number of kg, got -1.0$"),
        ({"floor_solref": (0.004,)}, r"^floor_solref must be 2 positive numbers"),
    ],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SceneConfig(**kwargs)


def test_object_too_short_for_the_hands():
    with pytest.raises(
        ConfigError,
        match=r"^object_size y = 0.300 m is too short: the outer hands are at y = ±0.250 m; "
        r"use at least 0.500 m$",
    ):
        Scene(SceneConfig(n_robots=2, object_size=(0.5, 0.3, 0.3)))


@pytest.mark.parametrize("robot", ["hrp2_like", "hoap2_like"])
def test_the_object_mass_centre_is_the_box_centre(robot):
    """The controllers model the box as a solid box about its centre: its CoM and principal
    axes must be the body frame's (MjSpec once put the CoM at the body position again, in the
    body frame: 0.8 m above the box)."""
    scene = Scene(SceneConfig(robot=robot))
    data = scene.make_data("grasp")
    body = scene.model.body(OBJECT_BODY).id
    np.testing.assert_array_equal(scene.model.body_ipos[body], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(scene.model.body_iquat[body], [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(data.xipos[body], data.xpos[body], atol=1e-12)


def test_each_robot_has_its_colour_and_the_floor_is_textured():
    scene = Scene(SceneConfig(n_robots=4))
    model = scene.model
    for i in range(4):
        waist = model.geom(f"{robot_prefix(i)}waist_geom").id
        np.testing.assert_allclose(model.geom_rgba[waist], robot_colour(i), atol=1e-6)
    assert len({tuple(robot_colour(i)) for i in range(4)}) == 4
    floor = model.geom("floor").id
    assert model.geom_matid[floor] == model.material(FLOOR_MATERIAL).id
    assert model.ntex == 2  # the floor's checker and the sky
