"""Tests of coop_envs.robot.mjcf: the shipped files, their content, both loaders."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from coop_envs.robot import constants as C
from coop_envs.robot.mjcf import (
    ACTUATOR_GROUPS,
    PARAMS_BY_NAME,
    asset_path,
    half_sitting_qpos,
    to_xml,
)

NAMES = sorted(PARAMS_BY_NAME)
N = C.NUM_ACTUATED


@pytest.fixture(scope="module", params=NAMES)
def loaded(request):
    name = request.param
    model = mujoco.MjModel.from_xml_path(str(asset_path(name)))
    return name, PARAMS_BY_NAME[name], model


@pytest.mark.parametrize("name", NAMES)
def test_shipped_file_equals_the_generator(name):
    assert asset_path(name).read_text() == to_xml(PARAMS_BY_NAME[name]), (
        "regenerate with `python -m coop_envs.robot.mjcf`"
    )


def test_unknown_model_name():
    with pytest.raises(KeyError, match=r"unknown humanoid model 'hrp3'; expected one of"):
        asset_path("hrp3")


def test_dimensions_and_names(loaded):
    _, _, m = loaded
    assert (m.nq, m.nv, m.nu) == (7 + N, 6 + N, 3 * N)
    assert tuple(m.joint(i).name for i in range(1, m.njnt)) == C.ACTUATED_JOINTS
    for site in (C.IMU_SITE, *C.SOLE_SITES.values(), *C.GRASP_SITES.values(), *C.FT_SITES):
        assert m.site(site).id >= 0


def test_actuator_groups(loaded):
    _, p, m = loaded
    for k, joint in enumerate(C.ACTUATED_JOINTS):
        jid = m.joint(joint).id
        for group, name in enumerate(
            (C.position_actuator(joint), C.velocity_actuator(joint), C.torque_actuator(joint))
        ):
            act = m.actuator(ACTUATOR_GROUPS[("position", "velocity", "torque")[group]][k])
            assert act.name == name
            assert act.trnid[0] == jid
    kp, kv = m.actuator_gainprm[:N, 0], m.actuator_gainprm[N : 2 * N, 0]
    np.testing.assert_array_equal(m.actuator_biasprm[:N, 1], -kp)  # τ = kp (ctrl − q)
    np.testing.assert_array_equal(m.actuator_biasprm[N : 2 * N, 2], -kv)  # τ = kv (ctrl − q̇)
    np.testing.assert_array_equal(m.actuator_gainprm[2 * N :, 0], 1.0)  # τ = ctrl
    assert np.all(m.actuator_biasprm[2 * N :] == 0)
    assert kp[0] == pytest.approx(p.kp_leg, rel=1e-5) and kp[-1] == pytest.approx(
        p.kp_arm, rel=1e-5
    )
    # position ctrl is clamped to the joint range
    np.testing.assert_array_equal(m.actuator_ctrlrange[:N], m.jnt_range[1:])


def test_drive_parameters(loaded):
    _, p, m = loaded
    legs = slice(6, 18)
    np.testing.assert_allclose(m.dof_armature[legs], p.armature_leg, rtol=1e-5)
    np.testing.assert_allclose(m.dof_damping[legs], p.damping_leg, rtol=1e-5)
    assert np.all(m.jnt_limited[1:])
    assert np.all(m.dof_armature[:6] == 0)  # <freejoint> has none


def test_only_the_soles_collide(loaded):
    _, p, m = loaded
    colliding = {
        m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]
    }
    assert colliding == set(C.SOLE_GEOMS.values())
    sole = m.geom(C.SOLE_GEOMS["right"])
    np.testing.assert_allclose(
        2 * sole.size, [p.sole_length, p.sole_width, p.sole_thickness], rtol=1e-5
    )
    np.testing.assert_allclose(sole.solref, p.floor_solref)


def test_sensor_layout(loaded):
    _, _, m = loaded
    types = [m.sensor(i).type[0] for i in range(m.nsensor)]
    st = mujoco.mjtSensor
    expected = (
        [st.mjSENS_JOINTPOS] * N
        + [st.mjSENS_JOINTVEL] * N
        + [st.mjSENS_FRAMEQUAT, st.mjSENS_GYRO, st.mjSENS_ACCELEROMETER]
        + [st.mjSENS_FORCE, st.mjSENS_TORQUE] * 4
    )
    assert types == expected


def _standing_height(m) -> float:
    # standing straight, soles on z = 0: top of the highest geom
    data = mujoco.MjData(m)
    data.qpos[3] = 1.0
    mujoco.mj_kinematics(m, data)
    rot = data.geom_xmat.reshape(-1, 3, 3)
    center = data.geom_xpos + np.einsum("gij,gj->gi", rot, m.geom_aabb[:, :3])
    half_z = np.einsum("gj,gj->g", np.abs(rot[:, 2, :]), m.geom_aabb[:, 3:])
    return float((center[:, 2] + half_z).max() - (center[:, 2] - half_z).min())


@pytest.mark.parametrize(("name", "height"), [("hrp2_like", 1.54), ("hoap2_like", 0.50)])
def test_height_mass_and_half_sitting(name, height):
    m = mujoco.MjModel.from_xml_path(str(asset_path(name)))
    assert _standing_height(m) == pytest.approx(height, abs=0.02)
    mass = m.body_mass.sum()
    assert (55.0 <= mass <= 60.0) if name == "hrp2_like" else (6.5 <= mass <= 7.5)
    # the keyframe's soles are on z = 0 and flat
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("half_sitting").id)
    np.testing.assert_allclose(data.qpos, half_sitting_qpos(PARAMS_BY_NAME[name]), atol=1e-6)
    mujoco.mj_kinematics(m, data)
    for side in C.SIDES:
        site = data.site(C.SOLE_SITES[side])
        assert site.xpos[2] == pytest.approx(0.0, abs=1e-6)
        np.testing.assert_allclose(site.xmat.reshape(3, 3), np.eye(3), atol=1e-6)
    if name == "hrp2_like":  # docs/design.md: waist ≈ 0.65 m in the half-sitting posture
        assert data.qpos[2] == pytest.approx(0.65, abs=0.01)


@pytest.mark.parametrize("name", NAMES)
def test_pinocchio_reads_the_same_file(name):
    model = pin.buildModelFromMJCF(str(asset_path(name)))
    m = mujoco.MjModel.from_xml_path(str(asset_path(name)))
    assert (model.nq, model.nv) == (m.nq, m.nv)
    assert model.joints[1].shortname() == "JointModelFreeFlyer"
    assert pin.computeTotalMass(model) == pytest.approx(m.body_mass.sum(), rel=1e-12)
    np.testing.assert_allclose(model.armature[6:], m.dof_armature[6:])
    np.testing.assert_allclose(model.lowerPositionLimit[7:], m.jnt_range[1:, 0])
