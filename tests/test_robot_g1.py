"""Tests of coop_envs.robot.g1: the Unitree G1 from example-robot-data's URDF, MuJoCo and Pinocchio.

The URDF is parsed here with ElementTree, independently of both libraries, as the reference
for limits and masses. Every test but the missing-package ones needs the ``g1`` extra; CI
installs it (.ci/setup).
"""

import math
import xml.etree.ElementTree as ET
from importlib import metadata

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from coop_envs.robot import constants as names
from coop_envs.robot.g1 import constants as C
from coop_envs.robot.g1 import source
from coop_envs.robot.g1.mjcf import ACTUATOR_GROUPS, build_model, build_spec
from coop_envs.robot.g1.pinocchio_model import build_pinocchio_model, check_joint_order
from coop_envs.robot.model import HumanoidModel, ModelMismatchError

N = C.NUM_ACTUATED
TOL = 1e-9  # [m], [-]: round-off of a 30-link chain in double precision
MISSING = (
    "the Unitree G1 model needs the package 'example-robot-data' (its URDF and meshes), which "
    "is not installed: pip install 'coop-envs[g1]'"
)


needs_g1 = pytest.mark.skipif(
    not source.installed(), reason="needs the g1 extra (example-robot-data)"
)


@pytest.fixture(scope="module")
def urdf():
    return ET.parse(source.urdf_path()).getroot()


@pytest.fixture(scope="module")
def mj():
    return build_model(visual_meshes=False)


@pytest.fixture(scope="module")
def mj_meshes():
    return build_model(visual_meshes=True)


@pytest.fixture(scope="module")
def pm():
    return build_pinocchio_model()


def _random_qpos(m, rng):
    qpos = np.zeros(m.nq)
    qpos[:3] = rng.normal(size=3)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)
    qpos[7:] = rng.uniform(m.jnt_range[1:, 0], m.jnt_range[1:, 1])
    return qpos


# ---- the package is missing ----


def test_missing_package_names_the_extra(monkeypatch):
    def no_distribution(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(source.metadata, "distribution", no_distribution)
    with pytest.raises(source.G1NotInstalledError) as info:
        source.urdf_path()
    assert str(info.value) == MISSING
    assert isinstance(info.value, ImportError)
    with pytest.raises(source.G1NotInstalledError, match=r"pip install 'coop-envs\[g1\]'$"):
        build_spec(visual_meshes=False)
    with pytest.raises(source.G1NotInstalledError, match=r"pip install 'coop-envs\[g1\]'$"):
        build_pinocchio_model()


def test_release_without_the_g1_names_the_extra(monkeypatch, tmp_path):
    class OldRelease:
        version = "4.4.0"

        @staticmethod
        def locate_file(relative):
            return tmp_path / relative

    monkeypatch.setattr(source.metadata, "distribution", lambda name: OldRelease())
    with pytest.raises(
        source.G1NotInstalledError,
        match=r"^example-robot-data 4\.4\.0 is installed but has no "
        r"g1_description/urdf/g1_29dof_rev_1_0\.urdf \(the G1 arrived in 5\.0\.0; looked for .*"
        r"\): pip install 'coop-envs\[g1\]'$",
    ):
        source.urdf_path()


# ---- constants ----


def test_reflected_inertia():
    # 7520-14: rotor 0.489e-4 through 4.5 · (1 + 48/22), planet 0.098e-4 through (1 + 48/22)
    n2 = 1 + 48 / 22
    expected = 0.489e-4 * (4.5 * n2) ** 2 + 0.098e-4 * n2**2 + 0.533e-4
    assert C.ARMATURE["left_hip_pitch_joint"] == pytest.approx(expected, rel=1e-15)
    assert C.ARMATURE["left_hip_pitch_joint"] == pytest.approx(0.0101775, abs=1e-7)
    assert C.ARMATURE["left_wrist_yaw_joint"] == pytest.approx(0.068e-4 * 25**2, rel=1e-15)
    with pytest.raises(ValueError, match=r"^one ratio per inertia: got 2 inertias and 3 ratios$"):
        C.reflected_inertia((1.0, 2.0), (1.0, 2.0, 3.0))


def test_site_spec_checks_its_quaternion():
    with pytest.raises(ValueError, match=r"^site 'x': quat must be a unit quaternion, got"):
        C.SiteSpec("x", "pelvis", quat=(1.0, 1.0, 0.0, 0.0))


def test_joint_map_roles():
    assert N == 29 and len(set(C.ACTUATED_JOINTS)) == 29
    # Unitree's motor order: left leg 0-5, right leg 6-11, waist 12-14, left arm 15-21
    assert C.ACTUATED_JOINTS.index("right_hip_pitch_joint") == 6
    assert C.ACTUATED_JOINTS.index("waist_yaw_joint") == 12
    assert C.ACTUATED_JOINTS.index("left_shoulder_pitch_joint") == 15
    assert C.ACTUATED_JOINTS[-1] == "right_wrist_yaw_joint"
    for table in (C.JOINT_RANGES, C.EFFORT_LIMITS, C.VELOCITY_LIMITS, C.KP, C.KD, C.ARMATURE):
        assert tuple(table) == C.ACTUATED_JOINTS


# ---- one source, two models ----


@needs_g1
def test_dimensions_and_joint_order(mj, pm):
    assert (mj.nq, mj.nv, mj.nu) == (36, 35, 3 * N)
    assert (pm.nq, pm.nv) == (36, 35)
    assert pm.joints[1].shortname() == "JointModelFreeFlyer" and pm.names[1] == C.ROOT_JOINT
    assert mj.joint(0).name == C.ROOT_JOINT and mj.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    check_joint_order(mj, pm)
    assert tuple(mj.joint(i).name for i in range(1, mj.njnt)) == C.ACTUATED_JOINTS
    assert tuple(pm.names)[2:] == C.ACTUATED_JOINTS


@needs_g1
def test_joint_order_mismatch_is_reported(pm):
    hrp2 = mujoco.MjModel.from_xml_path(str(HumanoidModel.resolve("hrp2_like")))
    with pytest.raises(ModelMismatchError, match=r"^MuJoCo has nq=35, nv=34, free base True"):
        check_joint_order(hrp2, pm)


@needs_g1
def test_total_and_per_body_masses_agree(urdf, mj, pm):
    urdf_mass = math.fsum(float(m.get("value")) for m in urdf.iter("mass"))
    assert urdf_mass == pytest.approx(33.34114202, abs=1e-8)
    assert mj.body_mass.sum() == pytest.approx(urdf_mass, rel=1e-12)
    assert pin.computeTotalMass(pm) == pytest.approx(urdf_mass, rel=1e-12)
    # Pinocchio joint i carries its link and the fixed links below it; in MuJoCo those are the
    # bodies welded to the joint's body (fused by the compiler or, the hands, kept).
    for i in range(1, pm.njoints):
        link = pm.frames[_child_frame(pm, i)].name
        group = np.flatnonzero(mj.body_weldid == mj.body(link).id)
        assert mj.body_mass[group].sum() == pytest.approx(pm.inertias[i].mass, rel=1e-12), link


def _child_frame(pm, joint: int) -> int:
    """Index of the BODY frame of the link that joint ``joint`` moves."""
    return next(
        k
        for k, f in enumerate(pm.frames)
        if f.parentJoint == joint and f.type == pin.FrameType.BODY
    )


def _world_inertia_mujoco(m, d, bodies) -> np.ndarray:
    """(6, 6) spatial inertia about the world origin, [linear; angular], of ``bodies``."""
    total = np.zeros((6, 6))
    for b in bodies:
        mass, c = m.body_mass[b], d.xipos[b]
        rot = d.ximat[b].reshape(3, 3)
        inertia_c = rot @ np.diag(m.body_inertia[b]) @ rot.T
        total += pin.Inertia(mass, c, inertia_c).matrix()  # a lever c from the world origin
    return total


@needs_g1
def test_spatial_inertias_agree_at_random_configurations(mj, pm):
    data, pdata = mujoco.MjData(mj), pm.createData()
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(5):
        qpos = _random_qpos(mj, rng)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(mj, data)
        pin.forwardKinematics(pm, pdata, HumanoidModel.q_from_mujoco(qpos))
        for i in range(1, pm.njoints):
            body = mj.body(pm.frames[_child_frame(pm, i)].name).id
            expected = _world_inertia_mujoco(mj, data, np.flatnonzero(mj.body_weldid == body))
            got = pdata.oMi[i].act(pm.inertias[i]).matrix()
            worst = max(worst, np.abs(got - expected).max())
    assert worst < 1e-9


@needs_g1
def test_frames_com_and_jacobians_agree_at_random_configurations(mj, pm):
    data, pdata = mujoco.MjData(mj), pm.createData()
    bodies = (
        C.ROOT_BODY,
        "torso_link",
        *C.FOOT_BODIES.values(),
        *C.HAND_BODIES.values(),
        *(f"{side}_wrist_yaw_link" for side in C.SIDES),
    )
    rng = np.random.default_rng(1)
    for _ in range(10):
        qpos = _random_qpos(mj, rng)
        data.qpos[:] = qpos
        mujoco.mj_forward(mj, data)
        q = HumanoidModel.q_from_mujoco(qpos)
        pin.forwardKinematics(pm, pdata, q)
        pin.updateFramePlacements(pm, pdata)
        pin.computeJointJacobians(pm, pdata, q)
        dqvel_dv = np.eye(mj.nv)  # MuJoCo's base linear velocity is in {W}, Pinocchio's local
        dqvel_dv[:3, :3] = data.xmat[1].reshape(3, 3)
        for site in C.SITES:
            placement = pdata.oMf[pm.getFrameId(site.name)]
            sid = mj.site(site.name).id
            np.testing.assert_allclose(placement.translation, data.site_xpos[sid], atol=TOL)
            np.testing.assert_allclose(
                placement.rotation, data.site_xmat[sid].reshape(3, 3), atol=TOL
            )
            jacp, jacr = np.zeros((3, mj.nv)), np.zeros((3, mj.nv))
            mujoco.mj_jacSite(mj, data, jacp, jacr, sid)
            np.testing.assert_allclose(
                pin.getFrameJacobian(
                    pm, pdata, pm.getFrameId(site.name), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
                ),
                np.vstack([jacp, jacr]) @ dqvel_dv,
                atol=TOL,
            )
        for body in bodies:
            placement = pdata.oMf[pm.getFrameId(body)]
            np.testing.assert_allclose(placement.translation, data.body(body).xpos, atol=TOL)
            np.testing.assert_allclose(
                placement.rotation, data.body(body).xmat.reshape(3, 3), atol=TOL
            )
        com = pin.centerOfMass(pm, pdata, q)
        np.testing.assert_allclose(com, data.subtree_com[1], atol=TOL)


@needs_g1
def test_mass_matrices_agree(mj, pm):
    data, pdata = mujoco.MjData(mj), pm.createData()
    rng = np.random.default_rng(2)
    for _ in range(3):
        qpos = _random_qpos(mj, rng)
        data.qpos[:] = qpos
        mujoco.mj_forward(mj, data)
        full = np.zeros((mj.nv, mj.nv))
        column = np.zeros(mj.nv)
        for k, unit in enumerate(np.eye(mj.nv)):  # column by column: no qM layout assumed
            mujoco.mj_mulM(mj, data, column, unit)
            full[:, k] = column
        t = np.eye(mj.nv)
        t[:3, :3] = data.xmat[1].reshape(3, 3)
        mass = pin.crba(pm, pdata, HumanoidModel.q_from_mujoco(qpos))
        mass = np.triu(mass) + np.triu(mass, 1).T
        np.testing.assert_allclose(mass, t.T @ full @ t, atol=1e-10)  # armature included


# ---- drives, sensors, geometry ----


def _urdf_limits(urdf) -> dict[str, dict[str, float]]:
    return {
        j.get("name"): {k: float(v) for k, v in j.find("limit").attrib.items()}
        for j in urdf.iter("joint")
        if j.get("type") == "revolute"
    }


@needs_g1
def test_servos_have_the_urdf_limits_and_unitree_gains(urdf, mj):
    limits = _urdf_limits(urdf)
    assert tuple(limits) == C.ACTUATED_JOINTS
    lower = np.array([limits[j]["lower"] for j in C.ACTUATED_JOINTS])
    upper = np.array([limits[j]["upper"] for j in C.ACTUATED_JOINTS])
    effort = np.array([limits[j]["effort"] for j in C.ACTUATED_JOINTS])
    np.testing.assert_array_equal(mj.jnt_range[1:], np.column_stack([lower, upper]))
    pos, vel, tau = (
        ACTUATOR_GROUPS["position"],
        ACTUATOR_GROUPS["velocity"],
        ACTUATOR_GROUPS["torque"],
    )
    # inheritrange writes centre ± half-width: equal up to round-off
    np.testing.assert_allclose(
        mj.actuator_ctrlrange[pos], np.column_stack([lower, upper]), rtol=0, atol=1e-15
    )
    assert np.all(mj.jnt_actfrclimited[1:])
    np.testing.assert_array_equal(mj.jnt_actfrcrange[1:], np.column_stack([-effort, effort]))
    assert effort[C.ACTUATED_JOINTS.index("left_knee_joint")] == 139.0
    for k, joint in enumerate(C.ACTUATED_JOINTS):
        for group, name in (
            (pos, names.position_actuator(joint)),
            (vel, names.velocity_actuator(joint)),
            (tau, names.torque_actuator(joint)),
        ):
            assert mj.actuator(group[k]).name == name
            assert mj.actuator_trnid[group[k], 0] == mj.joint(joint).id
    # Unitree's gains times the walking stiffness scale, the damping ratio kept
    kp = C.SERVO_SCALE * np.array([C.KP[j] for j in C.ACTUATED_JOINTS])
    kd = math.sqrt(C.SERVO_SCALE) * np.array([C.KD[j] for j in C.ACTUATED_JOINTS])
    np.testing.assert_array_equal(mj.actuator_gainprm[pos, 0], kp)
    np.testing.assert_array_equal(mj.actuator_biasprm[pos, 1], -kp)  # τ = kp (ctrl − q)
    np.testing.assert_array_equal(mj.actuator_biasprm[vel, 2], -kd)  # τ = kd (ctrl − q̇)
    np.testing.assert_array_equal(mj.actuator_gainprm[tau, 0], 1.0)
    assert C.KP["right_knee_joint"] == 150.0 and C.KD["waist_yaw_joint"] == 3.0
    np.testing.assert_allclose(mj.dof_armature[6:], [C.ARMATURE[j] for j in C.ACTUATED_JOINTS])
    assert np.all(mj.dof_armature[:6] == 0) and np.all(mj.dof_damping == 0)


@needs_g1
def test_a_servo_saturates_at_the_effort_limit(mj):
    data = mujoco.MjData(mj)
    mujoco.mj_resetDataKeyframe(mj, data, mj.key("stand").id)
    k = C.ACTUATED_JOINTS.index("left_wrist_pitch_joint")
    data.ctrl[ACTUATOR_GROUPS["position"][k]] = C.JOINT_RANGES["left_wrist_pitch_joint"][1]
    data.ctrl[ACTUATOR_GROUPS["torque"][k]] = 3.0
    mujoco.mj_forward(mj, data)
    assert data.qfrc_actuator[6 + k] == pytest.approx(5.0)  # 20 · 1.6 + 3 N·m, clamped to 5


@needs_g1
def test_sensor_layout(mj):
    st, ot = mujoco.mjtSensor, mujoco.mjtObj
    layout = (
        [(st.mjSENS_JOINTPOS, 1, ot.mjOBJ_JOINT, j) for j in C.ACTUATED_JOINTS]
        + [(st.mjSENS_JOINTVEL, 1, ot.mjOBJ_JOINT, j) for j in C.ACTUATED_JOINTS]
        + [
            (st.mjSENS_FRAMEQUAT, 4, ot.mjOBJ_SITE, C.IMU_SITE),
            (st.mjSENS_GYRO, 3, ot.mjOBJ_SITE, C.IMU_SITE),
            (st.mjSENS_ACCELEROMETER, 3, ot.mjOBJ_SITE, C.IMU_SITE),
        ]
    )
    for site in C.FT_SITES:
        layout += [
            (st.mjSENS_FORCE, 3, ot.mjOBJ_SITE, site),
            (st.mjSENS_TORQUE, 3, ot.mjOBJ_SITE, site),
        ]
    assert mj.nsensor == len(layout) == 2 * N + 3 + 8
    assert mj.nsensordata == 2 * N + 10 + 24
    for i, (kind, dim, obj_type, obj_name) in enumerate(layout):
        assert (mj.sensor_type[i], mj.sensor_dim[i], mj.sensor_objtype[i]) == (kind, dim, obj_type)
        assert mj.sensor_objid[i] == mujoco.mj_name2id(mj, obj_type, obj_name)
    assert mj.site(C.IMU_SITE).bodyid[0] == mj.body(C.ROOT_BODY).id  # the pelvis IMU
    for side in C.SIDES:
        assert mj.site(C.WRIST_FT_SITES[side]).bodyid[0] == mj.body(C.HAND_BODIES[side]).id
        assert mj.site(C.ANKLE_FT_SITES[side]).bodyid[0] == mj.body(C.FOOT_BODIES[side]).id


@needs_g1
def test_only_the_soles_collide(mj, mj_meshes):
    for m in (mj, mj_meshes):
        colliding = {
            m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]
        }
        assert colliding == set(C.SOLE_GEOMS.values())
    assert mj_meshes.ngeom == 2 + 35  # the soles and the URDF's 35 visual meshes
    assert mj_meshes.body_mass.sum() == pytest.approx(mj.body_mass.sum(), rel=1e-15)


def _mesh_vertices_in_body(m, geom: int) -> np.ndarray:
    mesh = m.geom_dataid[geom]
    start, count = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, m.geom_quat[geom])
    return m.mesh_vert[start : start + count] @ rot.reshape(3, 3).T + m.geom_pos[geom]


@needs_g1
def test_sole_boxes_match_the_foot_meshes(mj_meshes):
    m = mj_meshes
    for side in C.SIDES:
        foot = m.body(C.FOOT_BODIES[side]).id
        meshes = [g for g in range(m.ngeom) if m.geom_bodyid[g] == foot and m.geom_dataid[g] >= 0]
        verts = np.vstack([_mesh_vertices_in_body(m, g) for g in meshes])
        sole = m.geom(C.SOLE_GEOMS[side])
        lo, hi = sole.pos - sole.size, sole.pos + sole.size
        np.testing.assert_allclose(lo[:2], verts[:, :2].min(0), atol=1e-3)
        np.testing.assert_allclose(hi[:2], verts[:, :2].max(0), atol=1e-3)
        assert lo[2] == pytest.approx(verts[:, 2].min(), abs=1e-3)
        assert m.site_pos[m.site(C.SOLE_SITES[side]).id][2] == pytest.approx(lo[2], abs=1e-12)


@needs_g1
def test_grasp_sites_sit_on_the_palms_facing_each_other(mj_meshes):
    m = mj_meshes
    data = mujoco.MjData(m)
    data.qpos[3] = 1.0
    mujoco.mj_kinematics(m, data)
    for side, inward in (("right", 1.0), ("left", -1.0)):
        rot = data.site(C.GRASP_SITES[side]).xmat.reshape(3, 3)
        # the shoulder mounts are rotated by ≈ 2e-4 rad about y and z in the URDF
        np.testing.assert_allclose(rot[:, 2], [0.0, inward, 0.0], atol=5e-4)  # palm normal
        np.testing.assert_allclose(rot[:, 1], [1.0, 0.0, 0.0], atol=5e-4)  # along the fingers
        hand = m.body(C.HAND_BODIES[side]).id
        (mesh,) = [g for g in range(m.ngeom) if m.geom_bodyid[g] == hand]
        verts = _mesh_vertices_in_body(m, mesh)
        pos = m.site_pos[m.site(C.GRASP_SITES[side]).id]
        palm = verts[(np.abs(verts[:, 0] - pos[0]) < 0.01) & (np.abs(verts[:, 2] - pos[2]) < 0.02)]
        # the palm face: the mesh's inward-most point near the site, within 1.5 mm of it
        assert np.max(inward * palm[:, 1]) == pytest.approx(inward * pos[1], abs=1.5e-3)


@needs_g1
def test_height_and_mass(mj_meshes):
    m = mj_meshes
    data = mujoco.MjData(m)
    data.qpos[3] = 1.0  # straight legs, arms down, forearms forward
    mujoco.mj_kinematics(m, data)
    top, bottom = -np.inf, np.inf
    for g in range(m.ngeom):
        if m.geom_dataid[g] < 0:
            continue
        mesh = m.geom_dataid[g]
        start, count = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
        z = (m.mesh_vert[start : start + count] @ data.geom_xmat[g].reshape(3, 3).T)[:, 2]
        top = max(top, (z + data.geom_xpos[g, 2]).max())
        bottom = min(bottom, (z + data.geom_xpos[g, 2]).min())
    assert top - bottom == pytest.approx(1.32, abs=0.01)  # Unitree: 1.32 m
    assert m.body_mass.sum() == pytest.approx(33.34, abs=0.01)  # Unitree: about 35 kg


@needs_g1
def test_stand_keyframe_has_flat_soles_on_the_floor(mj):
    data = mujoco.MjData(mj)
    key = mj.key("stand")
    mujoco.mj_resetDataKeyframe(mj, data, key.id)
    np.testing.assert_array_equal(key.ctrl[:N], [C.STAND_POSTURE[j] for j in C.ACTUATED_JOINTS])
    assert np.all(key.ctrl[N:] == 0)
    mujoco.mj_kinematics(mj, data)
    for side in C.SIDES:
        site = data.site(C.SOLE_SITES[side])
        assert site.xpos[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(site.xmat.reshape(3, 3), np.eye(3), atol=1e-12)
    assert data.qpos[2] == pytest.approx(0.785, abs=0.001)


# ---- standing on the floor ----

# Unitree's leg gains are those of the motors' inner loop under a balancing policy: at the
# ankles 2 × 40 N·m/rad, below m g h ≈ 228 N·m/rad of the G1 standing, so the posture alone
# is an inverted pendulum that falls. The hold test multiplies the leg kp by 10 and kd by √10
# (the same damping ratio).
HOLD_KP, HOLD_KD = 10.0, math.sqrt(10.0)


def _on_floor(leg_kp_scale: float, leg_kd_scale: float):
    spec = build_spec(visual_meshes=False, servo_scale=1.0)  # Unitree's gains, then the legs
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5.0, 5.0, 0.1], contype=1
    )
    m = spec.compile()
    for joint in (*C.LEG_JOINTS["left"], *C.LEG_JOINTS["right"]):
        k = C.ACTUATED_JOINTS.index(joint)
        p, v = ACTUATOR_GROUPS["position"][k], ACTUATOR_GROUPS["velocity"][k]
        m.actuator_gainprm[p, 0] *= leg_kp_scale
        m.actuator_biasprm[p, 1] *= leg_kp_scale
        m.actuator_gainprm[v, 0] *= leg_kd_scale
        m.actuator_biasprm[v, 2] *= leg_kd_scale
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("stand").id)
    return m, data


def _tilt(quat) -> float:
    """Angle [rad] between the pelvis z axis and the vertical."""
    _, x, y, _ = quat
    return math.acos(min(1.0, 1.0 - 2.0 * (x * x + y * y)))


@needs_g1
def test_stands_for_one_second_holding_the_posture():
    m, data = _on_floor(HOLD_KP, HOLD_KD)
    z0 = data.qpos[2]
    heights = np.empty(1000)
    for k in range(1000):  # 1 s
        mujoco.mj_step(m, data)
        heights[k] = data.qpos[2]
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.sensordata))
    assert z0 - 0.005 <= heights.min() and heights.max() <= z0 + 0.001  # measured: −2.5 mm
    assert _tilt(data.qpos[3:7]) < math.radians(5.0)  # measured: 3.5°
    assert np.abs(data.qvel).max() < 0.5
    # the ankle F/T sensors carry the robot less its feet (site frames ≈ world, feet flat)
    adr = {site: m.sensor_adr[m.sensor(names.force_sensor(site)).id] for site in C.FT_SITES}
    feet = sum(m.body_mass[m.body(C.FOOT_BODIES[s]).id] for s in C.SIDES)
    load = 0.0
    for side in C.SIDES:
        rot = data.site(C.ANKLE_FT_SITES[side]).xmat.reshape(3, 3)
        force = rot @ data.sensordata[adr[C.ANKLE_FT_SITES[side]] : adr[C.ANKLE_FT_SITES[side]] + 3]
        load += force[2]
    assert abs(load) == pytest.approx((m.body_mass.sum() - feet) * 9.81, rel=0.02)
    # the IMU reads the pelvis orientation and, at rest, gravity
    quat = data.sensordata[m.sensor_adr[m.sensor(C.IMU_QUAT_SENSOR).id] :][:4]
    np.testing.assert_allclose(np.abs(quat @ data.qpos[3:7]), 1.0, atol=1e-9)
    acc = data.sensordata[m.sensor_adr[m.sensor(C.IMU_ACC_SENSOR).id] :][:3]
    assert np.linalg.norm(acc) == pytest.approx(9.81, rel=0.02)


@needs_g1
def test_unitree_gains_alone_do_not_hold_the_posture():
    m, data = _on_floor(1.0, 1.0)
    mass = m.body_mass.sum()
    mujoco.mj_forward(m, data)
    ankle = sum(C.KP[C.LEG_JOINTS[s][4]] for s in C.SIDES)
    assert ankle < mass * 9.81 * data.subtree_com[1][2]  # 80 < 228 N·m/rad
    for _ in range(1500):
        mujoco.mj_step(m, data)
    assert _tilt(data.qpos[3:7]) > math.radians(30.0)  # measured: 44° after 1 s
