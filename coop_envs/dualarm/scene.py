"""The §6.5 scene: one ``hoap2_like`` humanoid standing on the floor, a 0.5 kg box between its
palms, held by frictional contact only (no weld, no equality constraint: the box can drop).

Composition (MjSpec, docs/design.md "Layers"):

* **Robot.** The shipped MJCF with its position and velocity servos removed: only the torque
  motors remain (ctrl = τ [N·m]), since the controller is torque-level (§6.5.2). Prefix
  ``humanoid_0/`` as in :mod:`coop_envs.sim.scene`, so :class:`~coop_envs.sim.sensors.
  SensorReadout` reads its encoders, IMU and ankle and wrist F/T sensors unchanged.
* **Palms.** A flat square plate on each hand whose outer face is the grasp frame {H} (z into
  the object): the contact frame of the palm is {H}, so the wrist F/T read-out
  (``hand_wrench``, the hand on the object at {H}) is the contact wrench of (6.92). The plate has
  no mass (the hand body's inertial is explicit), so the Pinocchio model stays exact.
* **Object.** A box of M_O = 0.5 kg and I_O = diag(1.92, 0.833, 1.92)·10⁻³ kg·m² (§6.5). Those
  moments are a solid box of 0.1 × 0.19 × 0.1 m (from I = m(b² + c²)/12 and cyclic), the size
  used here; the palms press on its ±y faces.
* **Grasp start.** The box rests on a support column (a mocap body) with the palms touching its
  faces (keyframe ``grasp``). The controller squeezes and lifts it; :meth:`ShakeScene.
  lower_support` then drops the column 0.3 m away. The column collides with the box only.

Contact parameters (chosen; docs/dualarm.md "Scene and contact"): palm–box ``condim`` 3 with
elliptic cones, friction μ = 0.5 (rubber on cardboard), ``solref`` (−64000, −1000), MuJoCo's
direct form (stiffness [1/s²], damping b [1/s]): the stiffness of a 4 ms time constant and
the damping 1/timestep, the most a 1 ms step allows (b·h = 1); ``solimp``
(0.95, 0.99, 0.001, 0.5, 2), ``impratio`` 10 and 5 noslip iterations. The damping matters:
MuJoCo's contact rows constrain J q̈ and leave out the contact points' velocity-product
acceleration J̇ q̇, and the friction rows have no position term, so the palm's centripetal
acceleration (the arm joints turning to move the hand straight) becomes a relative slip
velocity ≈ J̇ q̇ / b that integrates into creep (docs/dualarm.md "Slip: cause and fix").
The palm geoms have ``priority`` 1, so a palm–box contact takes exactly the palm's
parameters: with equal priorities MuJoCo averages the two geoms' solref/solimp (``solmix``),
and the contact ran at solref (0.012, 1) (b ≈ 172 /s), the mean with the box's default.
Box–palm collisions are box–box, which MuJoCo resolves with up to 8 contact points, so a flat
plate transmits moments about all three axes through the spread of its points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from coop_envs.dualarm.posture import grasp_posture
from coop_envs.robot import names as C
from coop_envs.robot.mjcf import asset_path
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import robot_spec
from coop_envs.sim.scene import RobotIndex, robot_prefix

__all__ = [
    "OBJECT_INERTIA",
    "OBJECT_MASS",
    "OBJECT_SIZE",
    "PalmContact",
    "ShakeScene",
    "ShakeSceneConfig",
    "ShakeSceneError",
]

_HOAP2 = robot_spec("hoap2_like")  # §6.5 runs on the HOAP-2-scale humanoid

OBJECT_MASS = 0.5  # [kg] §6.5
OBJECT_INERTIA = (1.92e-3, 0.833e-3, 1.92e-3)  # [kg·m²] §6.5
OBJECT_SIZE = (0.1, 0.19, 0.1)  # [m] the solid box with §6.5's moments (module doc)
_PREFIX = robot_prefix(0)
_SUPPORT_DROP = 0.3  # [m] how far lower_support moves the column
IMPRATIO = 10.0  # friction-to-normal impedance ratio, MuJoCo's advice for grasping
NOSLIP_ITERATIONS = 5  # removes the soft friction constraints' creep (MuJoCo's noslip solver)


class ShakeSceneError(ValueError):
    """A :class:`ShakeSceneConfig` field is invalid; the message says which and what is valid."""


@dataclass(frozen=True)
class ShakeSceneConfig:
    """What the §6.5 scene holds and how it is simulated.

    Attributes:
        timestep: physics step [s].
        n_substeps: physics steps per control period.
        object_offset: box centre from the waist in the keyframe, {W} axes [m].
        palm_half_size: half edge of the square palm plate [m] (chosen: HOAP-2's hand width).
        palm_friction: nominal palm–box sliding friction μ.
        palm_solref, palm_solimp: palm–box contact softness (MuJoCo's solref, here in its direct
            form (−stiffness, −damping), and solimp; module doc).
        mass_scale, friction_scale: the seed's randomisation of the real box mass and of the
            palm friction, which the controller does not know (issue §4: U(0.9, 1.1), U(0.8, 1.2)).
    """

    timestep: float = 0.001
    n_substeps: int = 1
    object_offset: tuple[float, float, float] = (0.12, 0.0, 0.064)
    palm_half_size: float = 0.025
    palm_friction: float = 0.5
    palm_solref: tuple[float, float] = (-64000.0, -1000.0)
    palm_solimp: tuple[float, ...] = (0.95, 0.99, 0.001, 0.5, 2.0)
    mass_scale: float = 1.0
    friction_scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("timestep", "palm_half_size", "palm_friction", "mass_scale", "friction_scale"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ShakeSceneError(f"{name} must be a positive finite number, got {value!r}")
        if not (isinstance(self.n_substeps, int) and self.n_substeps >= 1):
            raise ShakeSceneError(f"n_substeps must be an integer ≥ 1, got {self.n_substeps!r}")
        if len(self.object_offset) != 3 or not all(map(math.isfinite, self.object_offset)):
            raise ShakeSceneError(
                f"object_offset must be 3 finite numbers, got {self.object_offset}"
            )

    @property
    def control_period(self) -> float:
        """Controller period [s]."""
        return self.timestep * self.n_substeps


class PalmContact(NamedTuple):
    """Ground truth of the palm–box contacts (simulator state: metrics only, never control)."""

    wrench: np.ndarray  # (2, 6) palm on box at {H}, in {H} [N, N·m], right then left
    n_points: np.ndarray  # (2,) int, active contact points per palm


class ShakeScene:
    """The compiled §6.5 scene.

    Attributes:
        config: the configuration.
        model: the compiled :class:`mujoco.MjModel`.
        robots: one :class:`~coop_envs.sim.scene.RobotIndex` (for the sensor read-out).
        robot: that index.
        robot_spec: the HOAP-2-scale humanoid's :class:`~coop_envs.robot.spec.RobotSpec`.
        q_grasp: Pinocchio configuration (35,) of the keyframe (arms on the box).
        object_position_grasp: (3,) box centre in the keyframe [m].
        object_body, object_qpos, object_qvel, palm_geoms, palm_sites, support_mocap.
    """

    def __init__(self, config: ShakeSceneConfig | None = None) -> None:
        self.config = cfg = config if config is not None else ShakeSceneConfig()
        pin_model = HumanoidModel("hoap2_like")
        base = pin_model.q_half_sitting[:3]
        self.object_position_grasp = base + np.asarray(cfg.object_offset)
        self.q_grasp = grasp_posture(pin_model, self.object_position_grasp, 0.5 * OBJECT_SIZE[1])

        spec = mujoco.MjSpec()
        spec.modelname = "dualarm_shake_hoap2_like"
        spec.compiler.degree = False
        spec.option.timestep = cfg.timestep
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = IMPRATIO
        spec.option.noslip_iterations = NOSLIP_ITERATIONS
        spec.worldbody.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1])
        spec.worldbody.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 0.05],
            solref=[0.004, 1.0],
            rgba=[0.8, 0.8, 0.8, 1],
        )
        child = mujoco.MjSpec.from_file(str(asset_path("hoap2_like")))
        child.option.timestep = cfg.timestep
        for key in list(child.keys):
            child.delete(key)
        child.nkey = 0
        for joint in _HOAP2.actuated_joints:
            for name in (C.position_actuator(joint), C.velocity_actuator(joint)):
                child.delete(child.actuator(name))
        for side in C.SIDES:
            site = child.site(C.GRASP_SITES[side])
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, np.asarray(site.quat, dtype=float))
            thickness = 0.002
            centre = np.asarray(site.pos) + rot.reshape(3, 3) @ np.array([0, 0, -thickness])
            child.body(_HOAP2.hand_bodies[C.SIDES.index(side)]).add_geom(
                name=f"palm_{side}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[cfg.palm_half_size, cfg.palm_half_size, thickness],
                pos=centre.tolist(),
                quat=list(site.quat),
                contype=1,
                conaffinity=1,
                condim=3,
                # priority: the palm–box contact uses these parameters, not a solmix average
                priority=1,
                friction=[cfg.palm_friction * cfg.friction_scale, 0.005, 0.0001],
                solref=list(cfg.palm_solref),
                solimp=list(cfg.palm_solimp),
                rgba=[0.2, 0.2, 0.25, 1],
            )
        frame = spec.worldbody.add_frame(pos=[0.0, 0.0, 0.0])
        frame.attach_body(child.body(_HOAP2.root_body), _PREFIX, "")

        body = spec.worldbody.add_body(name="object", pos=self.object_position_grasp.tolist())
        body.add_freejoint(name="object_root")
        body.explicitinertial = True
        # CoM at the box centre, principal axes along the box (set both: MjSpec's default ipos
        # is not the body origin here)
        body.ipos = [0.0, 0.0, 0.0]
        body.iquat = [1.0, 0.0, 0.0, 0.0]
        body.mass = OBJECT_MASS * cfg.mass_scale
        body.inertia = [cfg.mass_scale * i for i in OBJECT_INERTIA]
        # contype 3: the floor, the palms and the soles (bit 1) and the support (bit 2)
        body.add_geom(
            name="object_box",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.5 * s for s in OBJECT_SIZE],
            contype=3,
            conaffinity=1,
            friction=[cfg.palm_friction * cfg.friction_scale, 0.005, 0.0001],
            rgba=[0.8, 0.5, 0.2, 1],
        )
        column_top = self.object_position_grasp[2] - 0.5 * OBJECT_SIZE[2]
        support = spec.worldbody.add_body(
            name="support", mocap=True, pos=[self.object_position_grasp[0], 0.0, 0.5 * column_top]
        )
        support.add_geom(
            name="support_geom",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.02, 0.02, 0.5 * column_top],
            contype=0,
            conaffinity=2,
            rgba=[0.4, 0.4, 0.4, 1],
        )
        qpos = np.concatenate(
            [HumanoidModel.q_to_mujoco(self.q_grasp), self.object_position_grasp, [1, 0, 0, 0]]
        )
        spec.add_key(name="grasp", qpos=qpos.tolist())
        self.spec = spec
        self.model = spec.compile()
        self._index()

    def _index(self) -> None:
        m = self.model
        o = mujoco.mjtObj

        def ids(obj, names) -> np.ndarray:
            return np.array([mujoco.mj_name2id(m, obj, _PREFIX + n) for n in names], dtype=int)

        root = m.joint(_PREFIX + _HOAP2.root_joint)
        qadr, vadr = int(root.qposadr[0]), int(root.dofadr[0])
        empty = np.zeros(0, dtype=int)
        self.robot = RobotIndex(
            prefix=_PREFIX,
            qpos=slice(qadr, qadr + 7 + _HOAP2.num_actuated),
            qvel=slice(vadr, vadr + 6 + _HOAP2.num_actuated),
            position_actuators=empty,
            velocity_actuators=empty,
            torque_actuators=ids(
                o.mjOBJ_ACTUATOR, [C.torque_actuator(j) for j in _HOAP2.actuated_joints]
            ),
            waist_body=int(ids(o.mjOBJ_BODY, [_HOAP2.root_body])[0]),
            foot_bodies=ids(o.mjOBJ_BODY, list(_HOAP2.foot_bodies)),
            hand_bodies=ids(o.mjOBJ_BODY, list(_HOAP2.hand_bodies)),
            sole_sites=ids(o.mjOBJ_SITE, [C.SOLE_SITES[s] for s in C.SIDES]),
            grasp_sites=ids(o.mjOBJ_SITE, [C.GRASP_SITES[s] for s in C.SIDES]),
            ankle_ft_sites=ids(o.mjOBJ_SITE, [C.ANKLE_FT_SITES[s] for s in C.SIDES]),
            wrist_ft_sites=ids(o.mjOBJ_SITE, [C.WRIST_FT_SITES[s] for s in C.SIDES]),
            imu_site=int(ids(o.mjOBJ_SITE, [C.IMU_SITE])[0]),
            sole_geoms=ids(o.mjOBJ_GEOM, [C.SOLE_GEOMS[s] for s in C.SIDES]),
            welds=empty,
        )
        self.robots = (self.robot,)
        self.robot_spec = _HOAP2
        self.palm_geoms = ids(o.mjOBJ_GEOM, [f"palm_{s}" for s in C.SIDES])
        self.palm_sites = self.robot.grasp_sites
        self.object_body = m.body("object").id
        self.object_geom = m.geom("object_box").id
        self.floor_geom = m.geom("floor").id
        joint = m.joint("object_root")
        self.object_qpos = slice(int(joint.qposadr[0]), int(joint.qposadr[0]) + 7)
        self.object_qvel = slice(int(joint.dofadr[0]), int(joint.dofadr[0]) + 6)
        self.support_mocap = int(m.body("support").mocapid[0])
        for name, value in self.robot._asdict().items():
            if isinstance(value, np.ndarray) and np.any(value < 0):
                raise RuntimeError(f"scene index {name} not found in the model")

    # ---- run time ----
    def make_data(self) -> mujoco.MjData:
        """A fresh :class:`mujoco.MjData` at the ``grasp`` keyframe."""
        data = mujoco.MjData(self.model)
        self.reset(data)
        return data

    def reset(self, data: mujoco.MjData) -> None:
        """Reset ``data`` to the ``grasp`` keyframe, the support raised."""
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key("grasp").id)
        data.mocap_pos[self.support_mocap] = self.model.body_pos[self.model.body("support").id]
        mujoco.mj_forward(self.model, data)

    def lower_support(self, data: mujoco.MjData) -> None:
        """Move the support column 0.3 m down, out of the box's way."""
        data.mocap_pos[self.support_mocap, 2] = (
            self.model.body_pos[self.model.body("support").id][2] - _SUPPORT_DROP
        )

    def set_torque(self, data: mujoco.MjData, tau: np.ndarray) -> None:
        """Joint torques (28,) [N·m] in ACTUATED_JOINTS order, to the motors."""
        data.ctrl[self.robot.torque_actuators] = tau

    def step(self, data: mujoco.MjData) -> None:
        """Advance one control period."""
        mujoco.mj_step(self.model, data, nstep=self.config.n_substeps)

    # ---- ground truth (metrics only) ----
    def object_pose(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(box centre (3,), rotation (3, 3)) in {W}, from the simulator."""
        return data.xpos[self.object_body].copy(), data.xmat[self.object_body].reshape(3, 3).copy()

    def palm_poses(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Palm frames {H}: positions (2, 3) and rotations (2, 3, 3) in {W}, from the simulator."""
        return (
            data.site_xpos[self.palm_sites].copy(),
            data.site_xmat[self.palm_sites].reshape(2, 3, 3).copy(),
        )

    def palm_contact(self, data: mujoco.MjData) -> PalmContact:
        """The palm-on-box contact wrenches summed over each palm's contact points, at {H}."""
        wrench = np.zeros((2, 6))
        points = np.zeros(2, dtype=int)
        position, rotation = self.palm_poses(data)
        local = np.zeros(6)
        for i in range(data.ncon):
            con = data.contact[i]
            pair = (con.geom1, con.geom2)
            if self.object_geom not in pair:
                continue
            for k, palm in enumerate(self.palm_geoms):
                if palm not in pair:
                    continue
                mujoco.mj_contactForce(self.model, data, i, local)
                frame = con.frame.reshape(3, 3)  # rows: normal, tangents, from geom1 to geom2
                force = frame.T @ local[:3]  # on geom2, {W}
                if con.geom2 != self.object_geom:
                    force = -force
                arm = con.pos - position[k]
                wrench[k, :3] += rotation[k].T @ force
                wrench[k, 3:] += rotation[k].T @ np.cross(arm, force)
                points[k] += 1
        return PalmContact(wrench=wrench, n_points=points)

    def object_on_floor(self, data: mujoco.MjData) -> bool:
        """Whether the box touches the floor."""
        for i in range(data.ncon):
            pair = (data.contact[i].geom1, data.contact[i].geom2)
            if self.object_geom in pair and self.floor_geom in pair:
                return True
        return False
