"""Generate the humanoid MJCF from a :class:`~coop_envs.robot.params.HumanoidParams` set.

The generated files ship in ``coop_envs/robot/assets/`` and are the single model source that
both MuJoCo (simulation) and Pinocchio (control, :mod:`coop_envs.robot.model`) load. A test
checks that regenerating gives the shipped file byte for byte. Regenerate with::

    python -m coop_envs.robot.mjcf

Model content:

* ``waist`` with a free joint ``root``; every other body hangs below it (see ``params``);
  each body has an explicit ``<inertial>`` (a solid box, :func:`params.box_inertia`);
* only the two sole boxes collide (contype = conaffinity = 1, ``solref`` from the parameters);
  all other geoms are visual (group 1, no collision): the grasp is a weld, not a contact;
* per actuated joint: range, armature, damping, and three actuators, grouped in this order::

      actuator[0:28]    position servo   ctrl = q_des [rad],     τ = kp (q_des − q)
      actuator[28:56]   velocity servo   ctrl = q̇_des [rad/s],   τ = kv (q̇_des − q̇)
      actuator[56:84]   motor            ctrl = τ_ff [N·m],      τ = τ_ff

  so the drive torque is ``kp (q_des − q) + kv (q̇_des − q̇) + τ_ff``, all evaluated inside
  MuJoCo at the physics rate (implicit in velocity with the ``implicitfast`` integrator), i.e.
  a stiff joint-position servo with damping on the velocity *error* and a torque feed-forward.
  Within each group the joints follow :data:`constants.ACTUATED_JOINTS`;
* sensors, in this order: joint position ×28, joint velocity ×28, IMU orientation (framequat,
  w-x-y-z), gyro, accelerometer at the ``imu`` site on the waist, then force and torque at each
  F/T site (ankle right, ankle left, wrist right, wrist left);
* a ``half_sitting`` keyframe with the soles on the plane z = 0.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from coop_envs.robot import constants as C
from coop_envs.robot.params import HOAP2_PARAMS, HRP2_PARAMS, HumanoidParams, box_inertia

__all__ = [
    "ACTUATOR_GROUPS",
    "ASSET_DIR",
    "PARAMS_BY_NAME",
    "asset_path",
    "build_spec",
    "half_sitting_qpos",
    "main",
    "to_xml",
]

ASSET_DIR = Path(__file__).resolve().parent / "assets"
PARAMS_BY_NAME = {p.name: p for p in (HRP2_PARAMS, HOAP2_PARAMS)}

# Actuator indices of each group in the robot's own model (see the module doc); a scene's
# per-robot indices are in :class:`coop_envs.sim.scene.RobotIndex`.
ACTUATOR_GROUPS = {
    "position": np.arange(0, C.NUM_ACTUATED),
    "velocity": np.arange(C.NUM_ACTUATED, 2 * C.NUM_ACTUATED),
    "torque": np.arange(2 * C.NUM_ACTUATED, 3 * C.NUM_ACTUATED),
}

_X = (1.0, 0.0, 0.0)
_Y = (0.0, 1.0, 0.0)
_Z = (0.0, 0.0, 1.0)
_LEG_AXES = (_Z, _X, _Y, _Y, _Y, _X)
_CHEST_AXES = (_Z, _Y)
_ARM_AXES = (_Y, _X, _Z, _Y, _Z, _Y, _X)
_VISUAL_RGBA = (0.7, 0.7, 0.75, 1.0)
_SOLE_RGBA = (0.25, 0.25, 0.3, 1.0)


def asset_path(name: str) -> Path:
    """Path of the shipped MJCF of parameter set ``name`` (``"hrp2_like"`` or ``"hoap2_like"``)."""
    if name not in PARAMS_BY_NAME:
        raise KeyError(f"unknown humanoid model {name!r}; expected one of {sorted(PARAMS_BY_NAME)}")
    return ASSET_DIR / f"{name}.xml"


def _mirror_range(lo: float, hi: float, mirror: float) -> tuple[float, float]:
    return (lo, hi) if mirror > 0 else (-hi, -lo)


def _round(values) -> list[float]:
    # Strip float noise from derived values; to_xml() then writes ~6 significant digits, and the
    # written file (not these parameters) is what MuJoCo and Pinocchio both load.
    return [float(f"{v:.12g}") for v in values]


def _add_link(
    parent: mujoco.MjsBody,
    name: str,
    pos,
    mass: float,
    com,
    size,
    rgba=_VISUAL_RGBA,
) -> mujoco.MjsBody:
    body = parent.add_body(name=name, pos=_round(pos))
    body.explicitinertial = True
    body.mass = mass
    body.ipos = _round(com)
    body.inertia = _round(box_inertia(mass, size))
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=_round(0.5 * np.asarray(size)),
        pos=_round(com),
        contype=0,
        conaffinity=0,
        group=1,
        rgba=rgba,
    )
    return body


def _add_joint(body: mujoco.MjsBody, name: str, axis, limits, armature: float, damping: float):
    body.add_joint(
        name=name,
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=axis,
        range=_round(limits),
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        armature=armature,
        damping=damping,
    )


def _build_leg(p: HumanoidParams, waist: mujoco.MjsBody, side: str) -> None:
    sign = -1.0 if side == "right" else 1.0
    mirror = np.array([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0])
    names = C.LEG_JOINTS[side]
    w = p.leg_width
    specs = (
        # (position in parent, mass, com, box size)
        ((0.0, sign * p.hip_offset_y, 0.0), p.mass_hip_yaw, (0, 0, 0.5 * w), (0.6 * w, 0.6 * w, w)),
        (
            (0.0, sign * p.hip_lateral_offset, 0.0),
            p.mass_hip_roll,
            (0, 0, 0),
            (w, 0.8 * w, 0.8 * w),
        ),
        (
            (0.0, 0.0, 0.0),
            p.mass_thigh,
            (0, 0, -0.45 * p.thigh_length),
            (w, w, p.thigh_length),
        ),
        (
            (0.0, 0.0, -p.thigh_length),
            p.mass_shank,
            (0, 0, -0.45 * p.shank_length),
            (0.9 * w, 0.9 * w, p.shank_length),
        ),
        ((0.0, 0.0, -p.shank_length), p.mass_ankle_pitch, (0, 0, 0), (0.5 * w, 0.7 * w, 0.5 * w)),
        (
            (0.0, 0.0, 0.0),
            p.mass_ankle_roll,
            (0, 0, -0.3 * (p.ankle_height - p.ft_height)),
            (0.7 * w, 0.5 * w, 0.6 * (p.ankle_height - p.ft_height)),
        ),
    )
    parent = waist
    for k, (joint, (pos, mass, com, size)) in enumerate(zip(names, specs, strict=True)):
        body = _add_link(parent, f"{joint}_link", pos, mass, com, size)
        lo, hi = _mirror_range(*p.leg_range[k], mirror[k] if side == "left" else 1.0)
        _add_joint(body, joint, _LEG_AXES[k], (lo, hi), p.armature_leg, p.damping_leg)
        parent = body
    # Foot below the ankle F/T sensor: its origin is the sensor frame, ft_height above the sole.
    foot_height = p.foot_height
    foot = _add_link(
        parent,
        C.FOOT_BODIES[side],
        (0.0, 0.0, -(p.ankle_height - p.ft_height)),
        p.mass_foot,
        (0.0, 0.0, -0.5 * foot_height),
        (0.6 * p.sole_length, 0.6 * p.sole_width, foot_height),
    )
    foot.add_site(name=C.ANKLE_FT_SITES[side], size=[0.01, 0.01, 0.01], group=3)
    foot.add_geom(
        name=C.SOLE_GEOMS[side],
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=_round((0.5 * p.sole_length, 0.5 * p.sole_width, 0.5 * p.sole_thickness)),
        pos=_round((0.0, 0.0, -p.ft_height + 0.5 * p.sole_thickness)),
        contype=1,
        conaffinity=1,
        condim=3,
        friction=[p.sole_friction, 0.005, 0.0001],
        solref=list(p.floor_solref),
        group=0,
        rgba=_SOLE_RGBA,
    )
    foot.add_site(
        name=C.SOLE_SITES[side],
        pos=_round((0.0, 0.0, -p.ft_height)),
        size=[0.01, 0.01, 0.01],
        group=3,
    )


def _build_arm(p: HumanoidParams, chest: mujoco.MjsBody, side: str) -> None:
    sign = -1.0 if side == "right" else 1.0
    mirror = np.array([1.0, -1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    names = C.ARM_JOINTS[side]
    w = p.arm_width
    sx, sy, sz = p.chest_to_shoulder
    specs = (
        ((sx, sign * abs(sy), sz), p.mass_shoulder_pitch, (0, 0, 0), (w, w, w)),
        ((0.0, 0.0, 0.0), p.mass_shoulder_roll, (0, 0, -0.5 * w), (0.8 * w, 0.8 * w, w)),
        (
            (0.0, 0.0, 0.0),
            p.mass_upper_arm,
            (0, 0, -0.5 * p.upper_arm_length),
            (0.9 * w, 0.9 * w, p.upper_arm_length),
        ),
        (
            (0.0, 0.0, -p.upper_arm_length),
            p.mass_forearm,
            (0, 0, -0.45 * p.forearm_length),
            (0.8 * w, 0.8 * w, p.forearm_length),
        ),
        ((0.0, 0.0, -p.forearm_length), p.mass_wrist_yaw, (0, 0, 0), (0.5 * w, 0.5 * w, 0.5 * w)),
        ((0.0, 0.0, 0.0), p.mass_wrist_pitch, (0, 0, 0), (0.4 * w, 0.5 * w, 0.4 * w)),
        (
            (0.0, 0.0, 0.0),
            p.mass_wrist_roll,
            (0, 0, -0.5 * p.wrist_to_ft),
            (0.5 * w, 0.5 * w, p.wrist_to_ft),
        ),
    )
    parent = chest
    for k, (joint, (pos, mass, com, size)) in enumerate(zip(names, specs, strict=True)):
        body = _add_link(parent, f"{joint}_link", pos, mass, com, size)
        lo, hi = _mirror_range(*p.arm_range[k], mirror[k] if side == "left" else 1.0)
        _add_joint(body, joint, _ARM_AXES[k], (lo, hi), p.armature_arm, p.damping_arm)
        parent = body
    hx, hy, hz = p.hand_size
    hand = _add_link(
        parent,
        C.HAND_BODIES[side],
        (0.0, 0.0, -p.wrist_to_ft),
        p.mass_hand,
        (0.0, 0.0, -0.5 * hz),
        (hx, hy, hz),
    )
    hand.add_site(name=C.WRIST_FT_SITES[side], size=[0.01, 0.01, 0.01], group=3)
    # Grasp frame: z along the palm normal (+y of the right hand, −y of the left one at the zero
    # posture: palms face the thighs), y along the fingers (−z), x = y × z (forward for the
    # right hand, backward for the left one at the zero posture).
    if side == "right":  # rotation of −90° about x
        quat = (math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0)
    else:  # rotation of 180° about (0, 1, −1)/√2
        quat = (0.0, 0.0, math.sqrt(0.5), -math.sqrt(0.5))
    hand.add_site(
        name=C.GRASP_SITES[side],
        pos=_round((0.0, 0.0, -(p.wrist_to_grasp - p.wrist_to_ft))),
        quat=_round(quat),
        size=[0.015, 0.015, 0.015],
        group=3,
    )


def _build_torso(p: HumanoidParams, waist: mujoco.MjsBody) -> None:
    parent = waist
    cx, cy, cz = p.chest_size
    specs = (
        (p.waist_to_chest, p.mass_chest_yaw, (0, 0, 0), (0.5 * cx, 0.5 * cy, 0.1 * cz)),
        ((0.0, 0.0, 0.0), p.mass_chest, (0, 0, 0.5 * cz), (cx, cy, cz)),
    )
    for k, (joint, (pos, mass, com, size)) in enumerate(zip(C.CHEST_JOINTS, specs, strict=True)):
        body = _add_link(parent, f"{joint}_link", pos, mass, com, size)
        _add_joint(body, joint, _CHEST_AXES[k], p.chest_range[k], p.armature_chest, p.damping_chest)
        parent = body
    chest = parent
    head = chest.add_body(name="head", pos=_round(p.head_offset))
    head.explicitinertial = True
    head.mass = p.mass_head
    head.ipos = [0.0, 0.0, 0.0]
    head.inertia = _round([0.4 * p.mass_head * p.head_radius**2] * 3)  # solid sphere
    head.add_geom(
        name="head_geom",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[p.head_radius, 0.0, 0.0],
        contype=0,
        conaffinity=0,
        group=1,
        rgba=_VISUAL_RGBA,
    )
    for side in C.SIDES:
        _build_arm(p, chest, side)


def half_sitting_qpos(p: HumanoidParams) -> np.ndarray:
    """qpos (35,) of the half-sitting posture, waist at the origin in xy, soles on z = 0.

    The waist height follows from the leg angles: hip pitch axis → sole along the bent leg.
    """
    q_leg = np.asarray(p.half_sitting_leg)
    hip_pitch, knee = q_leg[2], q_leg[3]
    # Sagittal chain with the sole flat: thigh at hip_pitch, shank at hip_pitch + knee.
    drop = (
        p.thigh_length * math.cos(hip_pitch)
        + p.shank_length * math.cos(hip_pitch + knee)
        + p.ankle_height
    )
    qpos = np.zeros(7 + C.NUM_ACTUATED)
    qpos[2] = drop
    qpos[3] = 1.0
    qpos[7:] = p.half_sitting()
    return qpos


def build_spec(p: HumanoidParams) -> mujoco.MjSpec:
    """The humanoid of parameter set ``p`` as a :class:`mujoco.MjSpec` (see the module doc)."""
    spec = mujoco.MjSpec()
    spec.modelname = p.name
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = 0.001
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST

    waist = _add_link(
        spec.worldbody,
        C.ROOT_BODY,
        (0.0, 0.0, 0.0),
        p.mass_waist,
        (0.0, 0.0, 0.25 * p.waist_size[2]),
        p.waist_size,
    )
    waist.add_freejoint(name=C.ROOT_JOINT)
    waist.add_site(name=C.IMU_SITE, pos=[0.0, 0.0, 0.0], size=[0.01, 0.01, 0.01], group=3)
    for side in C.SIDES:
        _build_leg(p, waist, side)
    _build_torso(p, waist)

    gains = {
        "leg": (p.kp_leg, p.kv_leg),
        "chest": (p.kp_chest, p.kv_chest),
        "arm": (p.kp_arm, p.kv_arm),
    }
    groups = [("leg", j) for side in C.SIDES for j in C.LEG_JOINTS[side]]
    groups += [("chest", j) for j in C.CHEST_JOINTS]
    groups += [("arm", j) for side in C.SIDES for j in C.ARM_JOINTS[side]]
    assert [j for _, j in groups] == list(C.ACTUATED_JOINTS)
    for group, joint in groups:
        act = spec.add_actuator(name=C.position_actuator(joint), target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=gains[group][0])
        act.inheritrange = 1.0  # ctrl clamped to the joint range
    for group, joint in groups:
        act = spec.add_actuator(name=C.velocity_actuator(joint), target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_velocity(kv=gains[group][1])
    for _, joint in groups:
        act = spec.add_actuator(name=C.torque_actuator(joint), target=joint)
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_motor()

    def sensor(name, sensor_type, obj_type, obj_name):
        spec.add_sensor(name=name, type=sensor_type, objtype=obj_type, objname=obj_name)

    st, ot = mujoco.mjtSensor, mujoco.mjtObj
    for joint in C.ACTUATED_JOINTS:
        sensor(C.encoder_position_sensor(joint), st.mjSENS_JOINTPOS, ot.mjOBJ_JOINT, joint)
    for joint in C.ACTUATED_JOINTS:
        sensor(C.encoder_velocity_sensor(joint), st.mjSENS_JOINTVEL, ot.mjOBJ_JOINT, joint)
    sensor(C.IMU_QUAT_SENSOR, st.mjSENS_FRAMEQUAT, ot.mjOBJ_SITE, C.IMU_SITE)
    sensor(C.IMU_GYRO_SENSOR, st.mjSENS_GYRO, ot.mjOBJ_SITE, C.IMU_SITE)
    sensor(C.IMU_ACC_SENSOR, st.mjSENS_ACCELEROMETER, ot.mjOBJ_SITE, C.IMU_SITE)
    for site in C.FT_SITES:
        sensor(C.force_sensor(site), st.mjSENS_FORCE, ot.mjOBJ_SITE, site)
        sensor(C.torque_sensor(site), st.mjSENS_TORQUE, ot.mjOBJ_SITE, site)

    key = spec.add_key(name="half_sitting")
    key.qpos = _round(half_sitting_qpos(p))
    key.ctrl = _round(np.concatenate([p.half_sitting(), np.zeros(2 * C.NUM_ACTUATED)]))
    return spec


def to_xml(p: HumanoidParams) -> str:
    """The MJCF text of parameter set ``p`` (what ships in ``assets/``)."""
    return build_spec(p).to_xml()


def main() -> None:
    """Regenerate the shipped MJCF files."""
    ASSET_DIR.mkdir(parents=True, exist_ok=True)
    for name, p in PARAMS_BY_NAME.items():
        asset_path(name).write_text(to_xml(p))
        print(f"wrote {asset_path(name)}")


if __name__ == "__main__":
    main()
