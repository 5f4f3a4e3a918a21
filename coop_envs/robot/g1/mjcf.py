"""The Unitree G1's MuJoCo model, composed with :class:`mujoco.MjSpec` from the package's URDF.

MuJoCo's URDF import gives the kinematic tree, the joint ranges and effort limits and every
link's mass and inertia (the same file feeds Pinocchio, :mod:`~coop_envs.robot.g1.pinocchio_model`).
:func:`build_spec` then edits the spec:

* a free joint ``root`` on ``pelvis`` (the URDF has a fixed base);
* geometry: the URDF's collision meshes, cylinders and foot spheres are removed; only the two
  sole boxes collide (contype = conaffinity = 1, :data:`constants.SOLE_SIZE`, measured from the
  foot mesh), as on ``hrp2_like``. With ``visual_meshes`` the URDF's ``<visual>`` meshes are
  added as visual geoms (group 1, no collision, no mass);
* per actuated joint: the reflected rotor inertia as armature, the URDF's effort limit as the
  joint's actuator-force range (it bounds the sum of the three actuators below, as the motor's
  peak torque bounds the real drive), and three actuators, grouped in this order::

      actuator[0:29]    position servo   ctrl = q_des [rad],     τ = kp (q_des − q)
      actuator[29:58]   velocity servo   ctrl = q̇_des [rad/s],   τ = kd (q̇_des − q̇)
      actuator[58:87]   motor            ctrl = τ_ff [N·m],      τ = τ_ff

  i.e. the command of the G1's motor drivers (q, dq, kp, kd, τ), with kp = s·:data:`constants.KP`
  and kd = √s·:data:`constants.KD` (Unitree's gains scaled by ``servo_scale`` s, which keeps
  their damping ratios; default :data:`constants.SERVO_SCALE` = 30, the stiffness the walking
  controller needs, docs/g1.md), evaluated inside MuJoCo at the physics rate (implicit in
  velocity with ``implicitfast``). Position ctrl is clamped to the joint range;
* sites (:data:`constants.SITES`): ``imu`` on the pelvis IMU, ``sole_*`` at the middle of each
  sole's bottom face, ``grasp_*`` on the rubber hands' palms, ``ankle_ft_*`` at the ankle-roll
  axes, ``wrist_ft_*`` where the hand mounts on the wrist-yaw link;
* sensors, in this order: joint position ×29, joint velocity ×29, IMU orientation (framequat,
  w-x-y-z), gyro, accelerometer at ``imu``, then force and torque at each F/T site (ankle right,
  ankle left, wrist right, wrist left);
* keyframes, soles flat on z = 0: ``stand`` (:data:`constants.STAND_POSTURE`, Unitree's) and
  ``half_sitting`` (:data:`constants.HALF_SITTING_POSTURE`, the walking controller's nominal
  posture, as on ``hrp2_like``).

Bodies without joints are fused into their parent by MuJoCo's compiler (``fusestatic``, the
URDF default), except the rubber hands: a sensor references their wrist F/T site, so each hand
stays a body and the wrist sensor measures the wrench between the hand and the wrist-yaw link.
The ankle sensor measures the wrench the ankle-pitch link exerts on the ankle-roll link (the
foot), at the ankle axes.

**The real G1 has no wrist or ankle F/T sensors.** The simulated ones give the controller what
it reads on ``hrp2_like``. On the robot, estimate the hand wrench from the arm's joint torques
(from the motor currents the low-level state reports) through the arm Jacobian,
``F ≈ −(Jᵀ)⁺ (τ − τ_model)``, with ``τ_model`` the gravity, inertial and friction torques of
the arm (a 7-DoF arm gives a unique least-squares estimate, blind to forces the arm's pose
cannot resist), and the foot wrenches and ZMP from the leg joint torques in the same way or
from the floating-base dynamics with the IMU. ``docs/g1.md`` says more.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from coop_envs.robot import names
from coop_envs.robot.g1 import constants as C
from coop_envs.robot.g1.source import mesh_dir, urdf_path
from coop_envs.robot.model import ModelMismatchError

__all__ = [
    "ACTUATOR_GROUPS",
    "SOLE_FRICTION",
    "SOLE_SOLREF",
    "TIMESTEP",
    "build_model",
    "build_spec",
    "stand_qpos",
]

N = C.NUM_ACTUATED
# Actuator indices of each group (see the module doc).
ACTUATOR_GROUPS = {
    "position": np.arange(0, N),
    "velocity": np.arange(N, 2 * N),
    "torque": np.arange(2 * N, 3 * N),
}
TIMESTEP = 0.001  # [s], as hrp2_like
# Sole contact as on hrp2_like (coop_envs.robot.params): stiff, critically damped, μ = 1.
SOLE_SOLREF = (0.004, 1.0)
SOLE_FRICTION = 1.0
_SOLE_RGBA = (0.25, 0.25, 0.3, 1.0)
_SITE_SIZE = (0.01, 0.01, 0.01)


def _check_joints(spec: mujoco.MjSpec, path: Path) -> None:
    """The URDF's hinges, their order, ranges and effort limits are those of the constants."""
    joints = tuple(j.name for j in spec.joints)
    if joints != C.ACTUATED_JOINTS:
        raise ModelMismatchError(
            f"{path}: MuJoCo reads the joints {joints}; expected {C.ACTUATED_JOINTS}"
        )
    for joint in spec.joints:
        lo, hi = C.JOINT_RANGES[joint.name]
        effort = C.EFFORT_LIMITS[joint.name]
        if tuple(joint.range) != (lo, hi) or tuple(joint.actfrcrange) != (-effort, effort):
            raise ModelMismatchError(
                f"{path}: joint {joint.name!r} has range {tuple(joint.range)} and effort "
                f"limits {tuple(joint.actfrcrange)}; coop_envs.robot.g1.constants has "
                f"({lo}, {hi}) and ±{effort}"
            )


def _rpy_to_quat(rpy) -> list[float]:
    """URDF roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r)) → quaternion w-x-y-z."""
    r, p, y = (0.5 * float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]


def _add_visual_meshes(spec: mujoco.MjSpec, path: Path) -> None:
    """Every ``<visual>`` mesh of the URDF as a massless, non-colliding geom (group 1)."""
    root = ET.parse(path).getroot()
    colors = {
        m.get("name"): m.find("color").get("rgba")
        for m in root.findall("material")
        if m.find("color") is not None
    }
    meshes = mesh_dir()
    added = set()
    for link in root.findall("link"):
        for k, visual in enumerate(link.findall("visual")):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            stem = Path(mesh.get("filename")).stem
            if stem not in added:
                spec.add_mesh(name=stem, file=str(meshes / f"{stem}.STL"))
                added.add(stem)
            origin = visual.find("origin")
            xyz = origin.get("xyz", "0 0 0").split() if origin is not None else ("0",) * 3
            rpy = origin.get("rpy", "0 0 0").split() if origin is not None else ("0",) * 3
            material = visual.find("material")
            rgba = (
                colors.get(material.get("name"), "0.7 0.7 0.7 1") if material is not None else None
            )
            spec.body(link.get("name")).add_geom(
                name=f"{link.get('name')}_visual{k}",
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=stem,
                pos=[float(v) for v in xyz],
                quat=_rpy_to_quat(rpy),
                contype=0,
                conaffinity=0,
                group=1,
                density=0.0,
                rgba=[float(v) for v in (rgba or "0.7 0.7 0.7 1").split()],
            )


def stand_qpos(model: mujoco.MjModel, posture: dict[str, float] | None = None) -> np.ndarray:
    """qpos (36,) of ``posture`` (joint → angle [rad]; default :data:`constants.STAND_POSTURE`)
    with the pelvis above the origin.

    The pelvis height puts the soles on z = 0; the postures of :mod:`constants` keep them flat
    (hip pitch + knee + ankle pitch = 0).
    """
    posture = C.STAND_POSTURE if posture is None else posture
    data = mujoco.MjData(model)
    data.qpos[3] = 1.0
    data.qpos[7:] = [posture[j] for j in C.ACTUATED_JOINTS]
    mujoco.mj_kinematics(model, data)
    soles = [data.site(C.SOLE_SITES[side]).xpos[2] for side in C.SIDES]
    qpos = data.qpos.copy()
    qpos[2] = -float(np.mean(soles))
    return qpos


def build_spec(visual_meshes: bool = True, servo_scale: float = C.SERVO_SCALE) -> mujoco.MjSpec:
    """The G1 as a :class:`mujoco.MjSpec` (see the module doc).

    Args:
        visual_meshes: add the URDF's STL meshes as visual geoms (about 0.5 s more to compile);
            without them the model has only the two sole boxes, which is all the physics uses.
        servo_scale: s of the servo gains kp = s·KP, kd = √s·KD (1: Unitree's own).

    Raises:
        G1NotInstalledError: ``example-robot-data`` is missing (``pip install 'coop-envs[g1]'``).
        ModelMismatchError: the installed URDF's joints differ from :mod:`constants`.
    """
    if not (math.isfinite(servo_scale) and servo_scale > 0):
        raise ValueError(f"servo_scale must be a positive number, got {servo_scale}")
    path = urdf_path()
    spec = mujoco.MjSpec.from_file(str(path))
    _check_joints(spec, path)
    spec.modelname = "g1"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    for geom in list(spec.geoms):
        spec.delete(geom)
    for mesh in list(spec.meshes):
        spec.delete(mesh)

    spec.body(C.ROOT_BODY).add_freejoint(name=C.ROOT_JOINT)
    for joint in C.ACTUATED_JOINTS:
        spec.joint(joint).armature = C.ARMATURE[joint]
    for site in C.SITES:
        spec.body(site.link).add_site(
            name=site.name, pos=list(site.pos), quat=list(site.quat), size=_SITE_SIZE, group=3
        )
    for side in C.SIDES:
        spec.body(C.FOOT_BODIES[side]).add_geom(
            name=C.SOLE_GEOMS[side],
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.5 * s for s in C.SOLE_SIZE],
            pos=list(C.SOLE_CENTER),
            contype=1,
            conaffinity=1,
            condim=3,
            friction=[SOLE_FRICTION, 0.005, 0.0001],
            solref=list(SOLE_SOLREF),
            density=0.0,
            group=0,
            rgba=_SOLE_RGBA,
        )

    for joint in C.ACTUATED_JOINTS:
        act = spec.add_actuator(name=names.position_actuator(joint), target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=servo_scale * C.KP[joint])
        act.inheritrange = 1.0  # ctrl clamped to the joint range
    for joint in C.ACTUATED_JOINTS:
        act = spec.add_actuator(name=names.velocity_actuator(joint), target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_velocity(kv=math.sqrt(servo_scale) * C.KD[joint])
    for joint in C.ACTUATED_JOINTS:
        act = spec.add_actuator(name=names.torque_actuator(joint), target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_motor()

    def sensor(name, sensor_type, obj_type, obj_name):
        spec.add_sensor(name=name, type=sensor_type, objtype=obj_type, objname=obj_name)

    st, ot = mujoco.mjtSensor, mujoco.mjtObj
    for joint in C.ACTUATED_JOINTS:
        sensor(names.encoder_position_sensor(joint), st.mjSENS_JOINTPOS, ot.mjOBJ_JOINT, joint)
    for joint in C.ACTUATED_JOINTS:
        sensor(names.encoder_velocity_sensor(joint), st.mjSENS_JOINTVEL, ot.mjOBJ_JOINT, joint)
    sensor(C.IMU_QUAT_SENSOR, st.mjSENS_FRAMEQUAT, ot.mjOBJ_SITE, C.IMU_SITE)
    sensor(C.IMU_GYRO_SENSOR, st.mjSENS_GYRO, ot.mjOBJ_SITE, C.IMU_SITE)
    sensor(C.IMU_ACC_SENSOR, st.mjSENS_ACCELEROMETER, ot.mjOBJ_SITE, C.IMU_SITE)
    for site in C.FT_SITES:
        sensor(names.force_sensor(site), st.mjSENS_FORCE, ot.mjOBJ_SITE, site)
        sensor(names.torque_sensor(site), st.mjSENS_TORQUE, ot.mjOBJ_SITE, site)

    # The keyframe's pelvis height from the model itself: a copy, compiled before any mesh is
    # loaded (compiling fuses the static bodies in place, and the meshes go on their links).
    compiled = spec.copy().compile()
    for name, posture in (("stand", C.STAND_POSTURE), ("half_sitting", C.HALF_SITTING_POSTURE)):
        key = spec.add_key(name=name)
        key.qpos = stand_qpos(compiled, posture).tolist()
        key.ctrl = [posture[j] for j in C.ACTUATED_JOINTS] + [0.0] * (2 * N)
    if visual_meshes:
        _add_visual_meshes(spec, path)
        spec.compiler.discardvisual = False  # the URDF default drops non-colliding geoms
    return spec


def build_model(visual_meshes: bool = True, servo_scale: float = C.SERVO_SCALE) -> mujoco.MjModel:
    """The compiled G1 of :func:`build_spec` (the robot alone, no floor)."""
    return build_spec(visual_meshes, servo_scale).compile()
