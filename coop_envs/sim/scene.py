"""The MuJoCo scene: N humanoids, one object, the floor and the grasp welds, composed with MjSpec.

Layouts (the chapter carries along x):

* ``"alone"``: one robot (A) at −x, facing +x, the object in front of it;
* ``"facing"``: two robots across the object, A at −x facing +x, B at +x facing −x;
* ``"two_pairs"``: four robots, two such pairs side by side along y: A–B at −y, C–D at +y.

Robot ``i`` has the name prefix ``humanoid_i/`` (:func:`robot_prefix`) on every element of the
shipped MJCF. Arms (and welds) are numbered robot by robot, right hand then left hand.

Grasp: each hand's grasp site ``humanoid_i/grasp_<side>`` is welded (a site-based weld equality)
to a site of the object placed where that hand's grasp frame is in the ``grasp`` keyframe, so the
weld holds the relative pose of the keyframe, a firm grasp (§6.1). Welds are switched with
:meth:`Scene.set_grasp` (``data.eq_active``).

Keyframes: ``"grasp"`` (robots in the half-sitting posture with the carry arms, object held,
welds active) and ``"stand"`` (half-sitting, object on the floor, welds inactive). Use
:meth:`Scene.reset`, which also sets ``eq_active`` (a keyframe does not store it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from coop_envs.robot import names as C
from coop_envs.robot import registry
from coop_envs.robot.mjcf import PARAMS_BY_NAME

__all__ = [
    "FLOOR_MATERIAL",
    "FRAME_AXES",
    "LAYOUTS",
    "ROBOT_COLOURS",
    "ConfigError",
    "RobotIndex",
    "Scene",
    "SceneConfig",
    "frame_axis_sensor",
    "robot_colour",
    "robot_prefix",
]

LAYOUTS = {"alone": 1, "facing": 2, "two_pairs": 4}
_LAYOUT_BY_COUNT = {n: name for name, n in LAYOUTS.items()}
KEYFRAMES = ("grasp", "stand")
OBJECT_BODY = "object"
OBJECT_JOINT = "object_root"

# Per robot model: object (x length between the palms, z height, mass per carrying robot [kg],
# y margin beyond the outer hands [m]) and the y distance between the two pairs of "two_pairs"
# [m]. Chosen values: the chapter's object for the HRP-2 study is not published (docs/design.md);
# 2.5 kg per HRP-2 keeps the step load of the grasp keyframe well inside the soles (one robot
# tips over with 5 kg held 0.37 m in front of its waist); the HOAP-2 mass is §6.5's M_O = 0.5 kg.
_OBJECT_DEFAULTS = {
    "hrp2_like": {"length_x": 0.5, "height_z": 0.3, "mass": 2.5, "margin_y": 0.1, "pairs_y": 0.9},
    "hoap2_like": {
        "length_x": 0.16,
        "height_z": 0.1,
        "mass": 0.5,
        "margin_y": 0.03,
        "pairs_y": 0.3,
    },
    # the G1 (33.3 kg, 1.32 m): the HRP-2 box scaled to the G1's carry posture (hands 0.44 m
    # apart against 0.50, grasp 0.85 m high against 0.81) and 1.5 kg per robot, 4.5 % of its
    # mass as 2.5 kg is 4.3 % of HRP-2's 58 kg; the pairs 0.75 m apart (shoulders 0.4 m wide)
    "g1": {"length_x": 0.4, "height_z": 0.25, "mass": 1.5, "margin_y": 0.08, "pairs_y": 0.75},
}


class ConfigError(ValueError):
    """A :class:`SceneConfig` field is invalid; the message says which and what would be valid."""


def robot_prefix(index: int) -> str:
    """Name prefix of robot ``index`` in a scene: ``humanoid_<index>/``."""
    return f"humanoid_{index}/"


FRAME_AXES = ("x", "y", "z")
_FRAME_AXIS_TYPES = {
    "x": mujoco.mjtSensor.mjSENS_FRAMEXAXIS,
    "y": mujoco.mjtSensor.mjSENS_FRAMEYAXIS,
    "z": mujoco.mjtSensor.mjSENS_FRAMEZAXIS,
}


def frame_axis_sensor(site: str, axis: str) -> str:
    """Name of the frame-axis sensor of F/T ``site`` (without the robot prefix) for ``axis``
    (``"x"``, ``"y"`` or ``"z"``): the site's axis in {W}, a copy of a ``site_xmat`` column."""
    return f"{site}_{axis}axis"


def _add_frame_axis_sensors(spec: mujoco.MjSpec, n_robots: int) -> None:
    """The x, y and z axes of every robot's ankle and wrist F/T sites in {W}, after all other
    sensors (their addresses stay where they were). MuJoCo copies them from ``site_xmat`` at
    the position stage, so one substep's ``sensordata`` holds that substep's F/T frame
    orientations, the ones the read-out turns the F/T wrenches with (no effect on the
    physics)."""
    for i in range(n_robots):
        for site in C.FT_SITES:
            for axis in FRAME_AXES:
                spec.add_sensor(
                    name=robot_prefix(i) + frame_axis_sensor(site, axis),
                    type=_FRAME_AXIS_TYPES[axis],
                    objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=robot_prefix(i) + site,
                )


def _check_pair(value, name: str) -> tuple[float, float]:
    pair = tuple(float(v) for v in value)
    if len(pair) != 2 or not all(math.isfinite(v) and v > 0 for v in pair):
        raise ConfigError(
            f"{name} must be 2 positive numbers (time constant [s], damping ratio), got {value}"
        )
    return pair


@dataclass(frozen=True)
class SceneConfig:
    """What the scene contains and how it is simulated.

    Attributes:
        n_robots: 1, 2 or 4.
        layout: ``"alone"``, ``"facing"`` or ``"two_pairs"``; ``None`` picks the one for
            ``n_robots``. Must agree with ``n_robots``.
        robot: a robot of :data:`coop_envs.robot.registry.ROBOTS`: ``"hrp2_like"``,
            ``"hoap2_like"`` or ``"g1"`` (the G1 needs ``pip install 'coop-envs[g1]'``).
        with_object: whether to add the object (and the grasp welds).
        object_size: full edge lengths (x, y, z) of the box [m]; ``None``: x and z from the
            robot model's defaults, y spanning all hands plus a margin.
        object_mass: [kg]; ``None``: the robot model's default per robot times ``n_robots``
            (2.5 kg per HRP-2, 0.5 kg per HOAP-2, 1.5 kg per G1).
        object_inertia: principal moments (3,) [kg·m²] about the box axes; ``None``: solid box.
        timestep: physics step [s].
        control_period: controller period [s], an integer multiple of ``timestep``.
        floor_solref: contact (time constant [s], damping ratio) of the floor; stiff by default,
            see the feasibility study in docs/design.md.
        weld_solref: (time constant [s], damping ratio) of the grasp welds.
    """

    n_robots: int = 2
    layout: str | None = None
    robot: str = "hrp2_like"
    with_object: bool = True
    object_size: tuple[float, float, float] | None = None
    object_mass: float | None = None
    object_inertia: tuple[float, float, float] | None = None
    timestep: float = 0.001
    control_period: float = 0.005
    floor_solref: tuple[float, float] = (0.004, 1.0)
    weld_solref: tuple[float, float] = (0.004, 1.0)

    def __post_init__(self) -> None:
        if self.n_robots not in _LAYOUT_BY_COUNT:
            raise ConfigError(
                f"n_robots must be one of {sorted(_LAYOUT_BY_COUNT)}, got {self.n_robots}"
            )
        if self.layout is None:
            object.__setattr__(self, "layout", _LAYOUT_BY_COUNT[self.n_robots])
        elif self.layout not in LAYOUTS:
            raise ConfigError(f"layout must be one of {sorted(LAYOUTS)}, got {self.layout!r}")
        elif LAYOUTS[self.layout] != self.n_robots:
            raise ConfigError(
                f"layout {self.layout!r} places {LAYOUTS[self.layout]} robot(s), but n_robots is "
                f"{self.n_robots}; use layout={_LAYOUT_BY_COUNT[self.n_robots]!r} or None"
            )
        if self.robot not in registry.ROBOTS:
            raise ConfigError(f"robot must be one of {list(registry.ROBOTS)}, got {self.robot!r}")
        if not (math.isfinite(self.timestep) and self.timestep > 0):
            raise ConfigError(f"timestep must be a positive number of seconds, got {self.timestep}")
        if not (math.isfinite(self.control_period) and self.control_period > 0):
            raise ConfigError(
                f"control_period must be a positive number of seconds, got {self.control_period}"
            )
        ratio = self.control_period / self.timestep
        n = round(ratio)
        if n < 1 or abs(ratio - n) > 1e-9 * ratio:
            lower = max(1, math.floor(ratio)) * self.timestep
            raise ConfigError(
                f"control_period ({self.control_period} s) must be an integer multiple of "
                f"timestep ({self.timestep} s), e.g. {lower:.6g} s or "
                f"{(math.floor(ratio) + 1) * self.timestep:.6g} s"
            )
        for name in ("object_size", "object_inertia"):
            value = getattr(self, name)
            if value is not None:
                triple = tuple(float(v) for v in value)
                if len(triple) != 3 or not all(math.isfinite(v) and v > 0 for v in triple):
                    raise ConfigError(f"{name} must be 3 positive numbers, got {value}")
                object.__setattr__(self, name, triple)
        if self.object_inertia is not None:
            i = sorted(self.object_inertia)
            if i[0] + i[1] < i[2]:
                raise ConfigError(
                    f"object_inertia {self.object_inertia} violates the triangle inequality "
                    "(each moment must be ≤ the sum of the other two)"
                )
        if self.object_mass is not None and not (
            math.isfinite(self.object_mass) and self.object_mass > 0
        ):
            raise ConfigError(
                f"object_mass must be a positive number of kg, got {self.object_mass}"
            )
        object.__setattr__(self, "floor_solref", _check_pair(self.floor_solref, "floor_solref"))
        object.__setattr__(self, "weld_solref", _check_pair(self.weld_solref, "weld_solref"))

    @property
    def n_substeps(self) -> int:
        """Physics steps per control period."""
        return round(self.control_period / self.timestep)


class RobotIndex(NamedTuple):
    """Where robot ``i``'s elements live in the compiled model (all precomputed)."""

    prefix: str
    qpos: slice  # (7 + joints,) its free joint then its joints (28; 29 on the G1)
    qvel: slice  # (6 + joints,)
    position_actuators: np.ndarray  # (joints,) int, ctrl = q_des [rad]
    velocity_actuators: np.ndarray  # (joints,) int, ctrl = q̇_des [rad/s]
    torque_actuators: np.ndarray  # (joints,) int, ctrl = τ_ff [N·m]
    waist_body: int
    foot_bodies: np.ndarray  # (2,) right, left
    hand_bodies: np.ndarray  # (2,)
    sole_sites: np.ndarray  # (2,)
    grasp_sites: np.ndarray  # (2,)
    ankle_ft_sites: np.ndarray  # (2,)
    wrist_ft_sites: np.ndarray  # (2,)
    imu_site: int
    sole_geoms: np.ndarray  # (2,)
    welds: np.ndarray  # (2,) equality ids, right then left hand; empty without an object


FLOOR_MATERIAL = "floor_grid"
ROBOT_COLOURS = (
    (0.26, 0.47, 0.71, 1.0),  # blue
    (0.89, 0.47, 0.18, 1.0),  # orange
    (0.30, 0.63, 0.32, 1.0),  # green
    (0.58, 0.40, 0.74, 1.0),  # purple
    (0.55, 0.34, 0.29, 1.0),  # brown
    (0.85, 0.45, 0.70, 1.0),  # pink
)
"""The link colour of robot i is ``ROBOT_COLOURS[i % 6]`` (the soles keep their dark grey)."""


def robot_colour(index: int) -> list[float]:
    """RGBA of robot ``index``'s links."""
    return list(ROBOT_COLOURS[index % len(ROBOT_COLOURS)])


def _add_looks(spec: mujoco.MjSpec) -> None:
    """A gradient sky, a checkered floor and an offscreen framebuffer of up to 1920 × 1080
    pixels for ``render_width``/``render_height`` (visual only: no effect on the physics)."""
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.45, 0.65, 0.85],
        rgb2=[0.05, 0.08, 0.12],
        width=512,
        height=3072,
    )
    spec.add_texture(
        name=FLOOR_MATERIAL,
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.22, 0.30, 0.38],
        rgb2=[0.14, 0.20, 0.27],
        mark=mujoco.mjtMark.mjMARK_EDGE,
        markrgb=[0.75, 0.75, 0.75],
        width=300,
        height=300,
    )
    material = spec.add_material(
        name=FLOOR_MATERIAL, texrepeat=[1.0, 1.0], texuniform=True, reflectance=0.15
    )
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = FLOOR_MATERIAL


def _yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)])


class Scene:
    """A compiled scene of :class:`SceneConfig`.

    Attributes:
        config: the configuration.
        robot_spec: the robot's :class:`~coop_envs.robot.spec.RobotSpec` (joint and body names).
        params: the :class:`~coop_envs.robot.params.HumanoidParams` of a generated robot
            (``hrp2_like``, ``hoap2_like``); ``None`` for the G1.
        half_sitting, carry_posture: (joints,) the joint angles of the ``stand`` and the
            ``grasp`` keyframes [rad] (:mod:`coop_envs.robot.registry`).
        object_size, object_mass, object_inertia: the object actually built (defaults resolved).
        object_position_grasp: (3,) object CoM in the ``grasp`` keyframe [m].
        spec: the composed :class:`mujoco.MjSpec` (``spec.to_xml()`` gives the scene MJCF).
        model: the compiled :class:`mujoco.MjModel`.
        robots: one :class:`RobotIndex` per robot.
        base_poses: (n, 4) per robot (x, y, z of the waist, yaw) in the keyframes.
        object_body, object_qpos, object_qvel: object body id and its free-joint slices (or
            ``-1`` and empty slices without an object).
        welds: (n, 2) weld equality ids (``-1`` without an object).
        n_substeps: physics steps per control period.
    """

    def __init__(self, config: SceneConfig | None = None) -> None:
        self.config = config if config is not None else SceneConfig()
        cfg = self.config
        self.robot_spec = registry.robot_spec(cfg.robot)
        self.params = PARAMS_BY_NAME.get(cfg.robot)
        self.half_sitting = registry.half_sitting_posture(cfg.robot)
        self.carry_posture = registry.carry_posture(cfg.robot)
        self.n_substeps = cfg.n_substeps
        defaults = _OBJECT_DEFAULTS[cfg.robot]

        carry_qpos = registry.half_sitting_qpos(cfg.robot)
        carry_qpos[7:] = self.carry_posture
        # grasp frames of one robot in the carry posture, waist at (0, 0, z): (2, 3), (2, 3, 3)
        grasp_local = self._grasp_sites_in_base(carry_qpos)
        reach = float(np.mean(grasp_local[:, 0]))
        hand_y = float(np.max(np.abs(grasp_local[:, 1])))
        grasp_z = float(np.mean(grasp_local[:, 2]))
        pairs_y = defaults["pairs_y"] if cfg.layout == "two_pairs" else 0.0
        if cfg.object_size is None:
            size = (
                defaults["length_x"],
                pairs_y + 2 * hand_y + 2 * defaults["margin_y"],
                defaults["height_z"],
            )
        else:
            size = cfg.object_size
        self.object_size = np.asarray(size, dtype=float)
        if cfg.object_mass is None:
            self.object_mass = defaults["mass"] * cfg.n_robots
        else:
            self.object_mass = cfg.object_mass
        self.object_inertia = self._inertia_of(self.object_mass)
        if cfg.with_object and 0.5 * pairs_y + hand_y > 0.5 * self.object_size[1]:
            outer = 0.5 * pairs_y + hand_y
            raise ConfigError(
                f"object_size y = {self.object_size[1]:.3f} m is too short: the outer hands are at "
                f"y = ±{outer:.3f} m; use at least {2 * outer:.3f} m"
            )

        # waist placements: palms on the object's ±x faces
        x_base = 0.5 * self.object_size[0] + reach
        z_base = carry_qpos[2]
        placements = {
            "alone": [(-x_base, 0.0, 0.0)],
            "facing": [(-x_base, 0.0, 0.0), (x_base, 0.0, math.pi)],
            "two_pairs": [
                (-x_base, -0.5 * pairs_y, 0.0),
                (x_base, -0.5 * pairs_y, math.pi),
                (-x_base, 0.5 * pairs_y, 0.0),
                (x_base, 0.5 * pairs_y, math.pi),
            ],
        }[cfg.layout]
        self.base_poses = np.array([(x, y, z_base, yaw) for x, y, yaw in placements])
        self.object_position_grasp = np.array([0.0, 0.0, grasp_z])

        spec = mujoco.MjSpec()
        spec.modelname = f"coop_{cfg.layout}_{cfg.robot}"
        spec.compiler.degree = False
        spec.compiler.conflict = mujoco.mjtConflict.mjCONFLICT_ERROR
        spec.option.timestep = cfg.timestep
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.worldbody.add_light(name="sun", pos=[0, 0, 4], dir=[0, 0, -1])
        _add_looks(spec)
        spec.worldbody.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 0.05],
            solref=list(cfg.floor_solref),
            material=FLOOR_MATERIAL,
        )
        for i, (x, y, _, yaw) in enumerate(self.base_poses):
            child = registry.mujoco_spec(cfg.robot)
            child.option.timestep = cfg.timestep
            for key in list(child.keys):
                child.delete(key)
            child.nkey = 0
            for geom in child.geoms:  # the links (visual only) in the robot's own colour
                if geom.contype == 0 and geom.conaffinity == 0:
                    geom.rgba = robot_colour(i)
            frame = spec.worldbody.add_frame(pos=[x, y, 0.0], quat=_yaw_quat(yaw).tolist())
            frame.attach_body(child.body(self.robot_spec.root_body), robot_prefix(i), "")

        if cfg.with_object:
            body = spec.worldbody.add_body(
                name=OBJECT_BODY, pos=self.object_position_grasp.tolist()
            )
            body.add_freejoint(name=OBJECT_JOINT)
            body.explicitinertial = True
            # the CoM at the box centre, principal axes along the box's: without ipos MjSpec
            # puts the CoM at the body's position again, in the body frame (0.8 m above it)
            body.ipos = [0.0, 0.0, 0.0]
            body.iquat = [1.0, 0.0, 0.0, 0.0]
            body.mass = self.object_mass
            body.inertia = self.object_inertia.tolist()
            body.add_geom(
                name="object_box",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=(0.5 * self.object_size).tolist(),
                rgba=[0.93, 0.86, 0.55, 1],
            )
            # object sites at the keyframe's grasp frames (object axes parallel to {W})
            for i, (x, y, _, yaw) in enumerate(self.base_poses):
                c, s = math.cos(yaw), math.sin(yaw)
                rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
                for k, side in enumerate(C.SIDES):
                    pos = np.array([x, y, 0.0]) + rot @ grasp_local[k] - self.object_position_grasp
                    quat = np.zeros(4)
                    mujoco.mju_mat2Quat(quat, (rot @ self._grasp_rot[k]).ravel())
                    body.add_site(
                        name=f"object_grasp_{i}_{side}",
                        pos=pos.tolist(),
                        quat=quat.tolist(),
                        group=3,
                    )
            for i in range(cfg.n_robots):
                for side in C.SIDES:
                    spec.add_equality(
                        name=f"{robot_prefix(i)}weld_{side}",
                        type=mujoco.mjtEq.mjEQ_WELD,
                        objtype=mujoco.mjtObj.mjOBJ_SITE,
                        name1=f"{robot_prefix(i)}{C.GRASP_SITES[side]}",
                        name2=f"object_grasp_{i}_{side}",
                        active=False,
                        solref=list(cfg.weld_solref),
                    )

        _add_frame_axis_sensors(spec, cfg.n_robots)
        self._add_keyframes(spec, carry_qpos)
        self.spec = spec
        self.model = spec.compile()
        self._index()

    def _grasp_sites_in_base(self, qpos: np.ndarray) -> np.ndarray:
        model = registry.mujoco_spec(self.config.robot, visual_meshes=False).compile()
        data = mujoco.MjData(model)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        sites = [model.site(C.GRASP_SITES[s]).id for s in C.SIDES]
        self._grasp_rot = data.site_xmat[sites].reshape(2, 3, 3).copy()
        return data.site_xpos[sites].copy()  # the waist is at the origin in x, y

    def _add_keyframes(self, spec: mujoco.MjSpec, carry_qpos: np.ndarray) -> None:
        cfg = self.config
        stand_qpos = registry.half_sitting_qpos(cfg.robot)
        grasp, stand = [], []
        for x, y, z, yaw in self.base_poses:
            for source, out in ((carry_qpos, grasp), (stand_qpos, stand)):
                q = source.copy()
                q[:3] = (x, y, z)
                q[3:7] = _yaw_quat(yaw)
                out.append(q)
        n = self.robot_spec.num_actuated
        grasp_ctrl = np.tile(np.concatenate([self.carry_posture, np.zeros(2 * n)]), cfg.n_robots)
        stand_ctrl = np.tile(np.concatenate([self.half_sitting, np.zeros(2 * n)]), cfg.n_robots)
        if cfg.with_object:
            grasp.append(np.concatenate([self.object_position_grasp, [1, 0, 0, 0]]))
            stand.append(np.array([0, 0, 0.5 * self.object_size[2], 1, 0, 0, 0]))
        spec.add_key(name="grasp", qpos=np.concatenate(grasp).tolist(), ctrl=grasp_ctrl.tolist())
        spec.add_key(name="stand", qpos=np.concatenate(stand).tolist(), ctrl=stand_ctrl.tolist())

    def _index(self) -> None:
        m = self.model

        def ids(obj, names):
            return np.array([mujoco.mj_name2id(m, obj, n) for n in names], dtype=int)

        o = mujoco.mjtObj
        robot = self.robot_spec
        joints, n = robot.actuated_joints, robot.num_actuated
        robots = []
        for i in range(self.config.n_robots):
            p = robot_prefix(i)
            root = m.joint(p + robot.root_joint)
            qadr, vadr = int(root.qposadr[0]), int(root.dofadr[0])
            welds = (
                ids(o.mjOBJ_EQUALITY, [f"{p}weld_{s}" for s in C.SIDES])
                if self.config.with_object
                else np.zeros(0, dtype=int)
            )
            robots.append(
                RobotIndex(
                    prefix=p,
                    qpos=slice(qadr, qadr + 7 + n),
                    qvel=slice(vadr, vadr + 6 + n),
                    position_actuators=ids(
                        o.mjOBJ_ACTUATOR, [p + C.position_actuator(j) for j in joints]
                    ),
                    velocity_actuators=ids(
                        o.mjOBJ_ACTUATOR, [p + C.velocity_actuator(j) for j in joints]
                    ),
                    torque_actuators=ids(
                        o.mjOBJ_ACTUATOR, [p + C.torque_actuator(j) for j in joints]
                    ),
                    waist_body=int(ids(o.mjOBJ_BODY, [p + robot.root_body])[0]),
                    foot_bodies=ids(o.mjOBJ_BODY, [p + b for b in robot.foot_bodies]),
                    hand_bodies=ids(o.mjOBJ_BODY, [p + b for b in robot.hand_bodies]),
                    sole_sites=ids(o.mjOBJ_SITE, [p + C.SOLE_SITES[s] for s in C.SIDES]),
                    grasp_sites=ids(o.mjOBJ_SITE, [p + C.GRASP_SITES[s] for s in C.SIDES]),
                    ankle_ft_sites=ids(o.mjOBJ_SITE, [p + C.ANKLE_FT_SITES[s] for s in C.SIDES]),
                    wrist_ft_sites=ids(o.mjOBJ_SITE, [p + C.WRIST_FT_SITES[s] for s in C.SIDES]),
                    imu_site=int(ids(o.mjOBJ_SITE, [p + C.IMU_SITE])[0]),
                    sole_geoms=ids(o.mjOBJ_GEOM, [p + C.SOLE_GEOMS[s] for s in C.SIDES]),
                    welds=welds,
                )
            )
        self.robots = tuple(robots)
        for r in self.robots:
            for name, value in r._asdict().items():
                if isinstance(value, np.ndarray) and np.any(value < 0):
                    raise RuntimeError(f"scene index {name} of {r.prefix} not found in the model")
        if self.config.with_object:
            self.object_body = m.body(OBJECT_BODY).id
            joint = m.joint(OBJECT_JOINT)
            self.object_qpos = slice(int(joint.qposadr[0]), int(joint.qposadr[0]) + 7)
            self.object_qvel = slice(int(joint.dofadr[0]), int(joint.dofadr[0]) + 6)
            self.welds = np.stack([r.welds for r in self.robots])
        else:
            self.object_body = -1
            self.object_qpos = self.object_qvel = slice(0, 0)
            self.welds = -np.ones((self.config.n_robots, 2), dtype=int)
        self.position_actuators = np.stack([r.position_actuators for r in self.robots])  # (n, j)
        self.velocity_actuators = np.stack([r.velocity_actuators for r in self.robots])
        self.torque_actuators = np.stack([r.torque_actuators for r in self.robots])

    def _inertia_of(self, mass: float) -> np.ndarray:
        """Principal moments of the object [kg·m²]: the configured ones, else the solid box."""
        if self.config.object_inertia is not None:
            return np.asarray(self.config.object_inertia, dtype=float)
        a, b, c = self.object_size
        return np.array(
            [mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12]
        )

    # ---- run time ----
    def set_object_mass(self, mass: float, data: mujoco.MjData) -> None:
        """Give the compiled model's object the mass ``mass`` [kg] (and the solid box's inertia
        unless ``object_inertia`` was configured), then recompute the model's derived constants
        (``mj_setConst``, which uses ``data`` as scratch: reset it afterwards). What an episode
        that draws its object mass changes, without compiling the scene again."""
        if not self.config.with_object:
            raise ConfigError("set_object_mass: this scene was built without the object")
        if not (math.isfinite(mass) and mass > 0):
            raise ConfigError(f"object mass must be a positive number of kg, got {mass}")
        body = self.model.body(OBJECT_BODY).id
        self.object_mass = float(mass)
        self.object_inertia = self._inertia_of(self.object_mass)
        self.model.body_mass[body] = self.object_mass
        self.model.body_inertia[body] = self.object_inertia
        mujoco.mj_setConst(self.model, data)

    def make_data(self, keyframe: str = "grasp") -> mujoco.MjData:
        """A fresh :class:`mujoco.MjData`, reset to ``keyframe``."""
        data = mujoco.MjData(self.model)
        self.reset(data, keyframe)
        return data

    def reset(self, data: mujoco.MjData, keyframe: str = "grasp") -> None:
        """Reset ``data`` to ``keyframe`` (``"grasp"`` or ``"stand"``) including ``eq_active``."""
        if keyframe not in KEYFRAMES:
            raise KeyError(f"keyframe must be one of {KEYFRAMES}, got {keyframe!r}")
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key(keyframe).id)
        if self.config.with_object:
            self.set_grasp(data, keyframe == "grasp")
        mujoco.mj_forward(self.model, data)

    def set_grasp(
        self, data: mujoco.MjData, active: bool, robot: int | None = None, side: str | None = None
    ) -> None:
        """Switch grasp welds on or off: all, one robot's two, or one hand's (``side``)."""
        if not self.config.with_object:
            raise RuntimeError("this scene has no object (with_object=False), so no grasp welds")
        rows = slice(None) if robot is None else robot
        if robot is not None and not 0 <= robot < self.config.n_robots:
            raise IndexError(f"robot must be in [0, {self.config.n_robots}), got {robot}")
        if side is None:
            cols = slice(None)
        elif side in C.SIDES:
            cols = C.SIDES.index(side)
        else:
            raise ValueError(f"side must be one of {C.SIDES} or None, got {side!r}")
        data.eq_active[self.welds[rows, cols]] = bool(active)

    def set_servo(self, data: mujoco.MjData, q_des, qd_des=None, tau_ff=None) -> None:
        """Set the drives of all robots: ``q_des``, ``q̇_des`` (default 0), ``τ_ff`` (default 0).

        Each array is (n_robots, joints) in the robot's actuated order
        (:attr:`RobotSpec.actuated_joints <coop_envs.robot.spec.RobotSpec.actuated_joints>`)
        [rad, rad/s, N·m].
        """
        shape = (self.config.n_robots, self.robot_spec.num_actuated)
        data.ctrl[self.position_actuators] = _as_shape(q_des, shape, "q_des")
        data.ctrl[self.velocity_actuators] = (
            0.0 if qd_des is None else _as_shape(qd_des, shape, "qd_des")
        )
        data.ctrl[self.torque_actuators] = (
            0.0 if tau_ff is None else _as_shape(tau_ff, shape, "tau_ff")
        )

    def step(self, data: mujoco.MjData) -> None:
        """Advance one control period (:attr:`n_substeps` physics steps)."""
        mujoco.mj_step(self.model, data, nstep=self.n_substeps)


def _as_shape(value, shape, name) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    return array
