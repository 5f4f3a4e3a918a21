"""Tests of coop_envs.robot.spec and coop_envs.robot.registry: every robot by name, its joint
roles, and the G1 running through the same scene, read-out and Pinocchio wrapper as HRP-2."""

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from coop_envs.controllers.carry import CarryConfig
from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.robot import constants as family
from coop_envs.robot import registry
from coop_envs.robot.g1 import constants as G1
from coop_envs.robot.g1 import source
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.names import SIDES
from coop_envs.robot.spec import RobotSpec
from coop_envs.sim.scene import Scene, SceneConfig
from coop_envs.sim.sensors import SensorReadout

needs_g1 = pytest.mark.skipif(not source.installed(), reason="needs the g1 extra")


def _spec(**changes) -> RobotSpec:
    fields = dict(
        name="toy",
        actuated_joints=tuple(f"j{k}" for k in range(26)),
        leg_joints=(tuple(f"j{k}" for k in range(6)), tuple(f"j{k}" for k in range(6, 12))),
        ankle_joints=(("j4", "j5"), ("j10", "j11")),
        arm_joints=(tuple(f"j{k}" for k in range(12, 19)), tuple(f"j{k}" for k in range(19, 26))),
        torso_joints=(),
        root_body="base",
        foot_bodies=("rf", "lf"),
        hand_bodies=("rh", "lh"),
    )
    return RobotSpec(**{**fields, **changes})


def test_a_spec_gives_its_joint_roles_as_indices():
    spec = _spec()
    assert spec.num_actuated == 26 and (spec.nq, spec.nv) == (33, 32)
    np.testing.assert_array_equal(spec.leg_joint_indices, [range(6), range(6, 12)])
    np.testing.assert_array_equal(spec.ankle_joint_indices, [[4, 5], [10, 11]])


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"actuated_joints": ("a", "a")}, "duplicates"),
        ({"leg_joints": (("j0",), ("j1",))}, "leg_joints needs 2 rows"),
        ({"ankle_joints": (("j4", "x"), ("j10", "j11"))}, r"not actuated: \['x'\]"),
        ({"ankle_joints": (("j6", "j5"), ("j10", "j11"))}, "right ankle joints"),
        ({"torso_joints": ("chest",)}, "torso_joints names joints not actuated"),
        ({"hand_bodies": ("rh",)}, "hand_bodies needs one body per side"),
    ],
)
def test_a_spec_refuses_inconsistent_roles(changes, message):
    with pytest.raises(ValueError, match=message):
        _spec(**changes)


def test_an_unknown_robot_names_the_known_ones():
    with pytest.raises(
        registry.UnknownRobotError, match=r"one of \['hrp2_like', 'hoap2_like', 'g1'\]"
    ):
        registry.robot_spec("atlas")
    with pytest.raises(registry.UnknownRobotError):
        HumanoidModel("atlas")


def test_a_robot_s_team_law_gains_merge_between_the_team_default_and_the_user_s():
    config = CarryConfig()
    for n in (2, 4):  # the generated robots keep the team default, sized on HRP-2
        assert config.symmetry_for(n, "hrp2_like") == config.symmetry_for(n)
        assert registry.team_law_parameters("hoap2_like") == {}
    g1_four = config.symmetry_for(4, "g1")
    assert g1_four.force_gain == G1.TEAM_LAW["force_gain"]
    assert g1_four.wrench_filter == G1.TEAM_LAW["wrench_filter"]
    assert dict(g1_four.label_gain_scale) == {}  # no four-HRP-2 lateral raise
    assert g1_four.object_feedback_gain == config.symmetry_for(4).object_feedback_gain
    # the user's changes win over the robot's, field by field
    mine = CarryConfig(symmetry={"force_gain": 1e-6}).symmetry_for(2, "g1")
    assert mine.force_gain == 1e-6 and mine.wrench_filter == G1.TEAM_LAW["wrench_filter"]
    with pytest.raises(registry.UnknownRobotError):
        registry.team_law_parameters("atlas")


@needs_g1
def test_a_g1_team_s_law_runs_with_the_g1_s_gains():
    core = CarryCore(EnvConfig(robot="g1"))
    core.reset(np.random.default_rng(0))
    assert core.team.law.config == replace(
        CarryConfig().symmetry_for(2, "g1"), period=core.team.period
    )


@pytest.mark.parametrize("name", ["hrp2_like", "hoap2_like"])
def test_the_generated_robots_spec_is_the_generator_s_names(name):
    spec = registry.robot_spec(name)
    assert spec.actuated_joints == family.ACTUATED_JOINTS
    assert spec.leg_joints == tuple(family.LEG_JOINTS[s] for s in SIDES)
    assert spec.root_body == family.ROOT_BODY
    model = HumanoidModel(name)
    assert model.robot is spec
    # the ankle roles point at the joints whose axes are the foot's y (pitch) and x (roll)
    mj = model.mj_model
    for side, (pitch, roll) in enumerate(spec.ankle_joints):
        np.testing.assert_allclose(mj.joint(pitch).axis, [0, 1, 0])
        np.testing.assert_allclose(mj.joint(roll).axis, [1, 0, 0])
        assert mj.joint(pitch).bodyid != 0 and SIDES[side] in pitch
    # the shipped file rounds its keyframe to 6 decimals
    np.testing.assert_allclose(
        registry.half_sitting_qpos(name), mj.key("half_sitting").qpos, rtol=0, atol=5e-7
    )


@needs_g1
def test_the_g1_spec_names_its_urdf_joints_by_role():
    spec = registry.robot_spec("g1")
    model = HumanoidModel("g1")
    assert model.robot is spec and (model.nq, model.nv) == (36, 35)
    mj = model.mj_model
    # ankle pitch turns about the foot's y axis, roll about its x axis (URDF axes)
    for pitch, roll in spec.ankle_joints:
        np.testing.assert_allclose(mj.joint(pitch).axis, [0, 1, 0])
        np.testing.assert_allclose(mj.joint(roll).axis, [1, 0, 0])
    # the legs end at the feet: the ankle roll joint moves the foot body
    for leg, foot in zip(spec.leg_joints, spec.foot_bodies, strict=True):
        assert mj.body(int(mj.joint(leg[-1]).bodyid[0])).name == foot
    np.testing.assert_allclose(
        model.q_to_mujoco(model.q_half_sitting), registry.half_sitting_qpos("g1")
    )
    posture = registry.half_sitting_posture("g1")
    np.testing.assert_allclose(model.q_half_sitting[7:], posture)


@needs_g1
def test_the_g1_postures_keep_the_soles_flat_and_the_palms_forward():
    spec = registry.robot_spec("g1")
    mj = HumanoidModel("g1").mj_model
    data = mujoco.MjData(mj)
    for posture in (registry.half_sitting_posture("g1"), registry.carry_posture("g1")):
        data.qpos[:] = registry.half_sitting_qpos("g1")
        data.qpos[7:] = posture
        mujoco.mj_kinematics(mj, data)
        for side in SIDES:
            sole = data.site(f"sole_{side}")
            assert abs(sole.xpos[2]) < 1e-9
            np.testing.assert_allclose(sole.xmat.reshape(3, 3), np.eye(3), atol=1e-9)
    # carry: each palm normal (grasp z) points forward, 11.6° inward of +x, as documented
    for side, sign in zip(SIDES, (1.0, -1.0), strict=True):
        normal = data.site(f"grasp_{side}").xmat.reshape(3, 3)[:, 2]
        assert (
            normal[0] > 0.97
            and abs(np.degrees(np.arctan2(normal[1], normal[0])) - sign * 11.6) < 0.1
        )
    assert spec.num_actuated == G1.NUM_ACTUATED


@needs_g1
def test_two_g1s_stand_in_a_scene_with_the_box_and_read_their_sensors():
    scene = Scene(SceneConfig(n_robots=2, robot="g1"))
    assert scene.params is None and scene.robot_spec.name == "g1"
    assert scene.robots[0].qpos.stop - scene.robots[0].qpos.start == 36
    assert scene.object_mass == pytest.approx(3.0)
    data = scene.make_data("grasp")
    readout = SensorReadout(scene)
    reading = readout.read(data)
    assert reading.joint_pos.shape == (2, 29)
    np.testing.assert_allclose(reading.joint_pos, np.tile(scene.carry_posture, (2, 1)), atol=1e-12)
    # held by the servos alone (Unitree's gains, no feed-forward) for 1 s, the two robots stand
    # and the soles carry both robots and the box; the box sags with the soft arms (2.7 cm)
    scene.set_servo(data, np.tile(scene.carry_posture, (2, 1)))
    for _ in range(200):
        scene.step(data)
    weight = (2 * HumanoidModel("g1").mass + scene.object_mass) * 9.81
    np.testing.assert_allclose(readout.read(data).ground_wrench[..., 2].sum(), weight, rtol=0.03)
    for robot in scene.robots:
        assert data.xpos[robot.waist_body, 2] > 0.7
    sag = scene.object_position_grasp[2] - data.qpos[scene.object_qpos][2]
    assert 0.0 < sag < 0.05


def test_no_module_outside_robot_names_a_robot_s_joints():
    """Joint and body names come from a robot's spec: outside ``coop_envs/robot/`` no module
    imports the generated family's names (``coop_envs.robot.constants``) or the G1's."""
    from pathlib import Path

    import coop_envs

    root = Path(coop_envs.__file__).parent
    offenders = [
        str(path.relative_to(root.parent))
        for folder in (root, root.parent / "baselines", root.parent / "training")
        if folder.is_dir()
        for path in folder.rglob("*.py")
        if root / "robot" not in path.parents
        and any(
            name in path.read_text()
            for name in ("robot.constants", "robot import constants", "robot.g1.constants")
        )
    ]
    assert offenders == []
