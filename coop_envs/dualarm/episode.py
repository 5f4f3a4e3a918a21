"""One simulated shake (Fig. 6.33) and its metrics, from the simulator's ground truth.

:class:`ShakeEpisode` owns the scene, the sensor read-out, the controller and the reference, and
advances one control period at a time (:meth:`ShakeEpisode.period`), so the baseline
(:func:`run_shake`) and the Gymnasium environment share one loop. Metrics (docs/dualarm.md):

* ``slip_max_m``: per palm, the largest tangential displacement of the palm centre relative to
  the box, in the box's face plane, from the grasp (t = ``t_grasp``) on;
* ``slip_rotation_max_rad``: per palm, the largest rotation of the palm relative to the box
  about the contact normal (the palm's z), from the keyframe, over the same times: the
  torsional slip, which the centre's displacement does not see;
* ``cone_margin_min_N``: the least friction-cone margin ``μ f_n − ‖f_t‖`` of the palms' summed
  contact forces with the real μ (:func:`~coop_envs.dualarm.cone.friction_margin`);
* ``dropped``: the box touched the floor, a palm slipped more than 3 cm, or both palms lost
  contact for 50 ms after the support was lowered;
* ``not_lifted``: at ``t_lift``, when the support is lowered, the box centre has risen less
  than half the planned lift (the palms slid along a box that still stands on its support);
* ``fell``: :class:`~coop_envs.metrics.FallCriterion` on the base;
* object position and orientation errors ``‖p − p_des‖``, ``‖log(R_desᵀ R)‖`` (max over the
  shake, t ≥ ``t_shake``); CoM error ``‖c − c₀‖`` and base orientation error (max);
* ZMP margin (docs/design.md "ZMP margin"), min after the 0.3 s settle time.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coop_envs.dualarm.cone import friction_margin
from coop_envs.dualarm.controller import ControllerConfig, ShakeController
from coop_envs.dualarm.object_model import ObjectModel
from coop_envs.dualarm.scene import OBJECT_INERTIA, OBJECT_MASS, ShakeScene, ShakeSceneConfig
from coop_envs.dualarm.trajectory import ObjectReference, ShakeTrajectory
from coop_envs.dualarm.wrench_qp import WrenchQPError
from coop_envs.metrics import SETTLE_S, FallCriterion
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import robot_spec
from coop_envs.sim.sensors import SensorReadout
from coop_envs.sim.stability import unstable_reason
from coop_envs.walking.support import SoleGeometry, zmp_margin

__all__ = ["EpisodeConfig", "PeriodRecord", "ShakeEpisode", "randomisation", "run_shake"]

_HOAP2 = robot_spec("hoap2_like")  # §6.5 runs on the HOAP-2-scale humanoid

DROP_SLIP_M = 0.03
DROP_NO_CONTACT_S = 0.05
LIFTED_FRACTION = 0.5  # of the planned lift, at t_lift (module doc, ``not_lifted``)


def randomisation(seed: int) -> tuple[float, float]:
    """(mass scale, friction scale) of ``seed``: U(0.9, 1.1) and U(0.8, 1.2) (issue §4)."""
    rng = np.random.default_rng(seed)
    return float(rng.uniform(0.9, 1.1)), float(rng.uniform(0.8, 1.2))


@dataclass(frozen=True)
class EpisodeConfig:
    """One shake run.

    Attributes:
        seed: draws the real mass and friction (:func:`randomisation`); None: nominal.
        squeeze: the squeeze setpoint s [N] of (6.94).
        reduced: the reduced object dynamics (F/T mass, no inertia) instead of the full.
        trajectory: amplitudes, frequencies and phase times (its position0 is replaced by
            the box's initial centre).
        controller: the other controller settings (its squeeze and object model are set from
            the fields above).
        scene: the scene (its mass and friction scales are set from ``seed``).
    """

    seed: int | None = 0
    squeeze: float = 10.0
    reduced: bool = False
    trajectory: ShakeTrajectory = field(default_factory=lambda: ShakeTrajectory((0.0, 0.0, 0.0)))
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    scene: ShakeSceneConfig = field(default_factory=ShakeSceneConfig)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.squeeze) and self.squeeze >= 0):
            raise ValueError(f"squeeze must be a finite force ≥ 0 [N], got {self.squeeze}")


class PeriodRecord(NamedTuple):
    """Everything one control period measured (ground truth unless named ``*_cmd``/``est``)."""

    t: float
    phase: str
    ref_position: np.ndarray  # (3,)
    ref_rotvec: np.ndarray  # (3,) log R_des
    ref_twist: np.ndarray  # (6,)
    position: np.ndarray  # (3,)
    rotvec: np.ndarray  # (3,) log R
    twist: np.ndarray  # (6,) {W}
    arm_velocity: np.ndarray  # (14,) right then left arm joints [rad/s]
    palm_wrench_sensor: np.ndarray  # (2, 6) wrist F/T read-out in {H_j}
    palm_wrench_cmd: np.ndarray  # (2, 6) the QP's wrenches
    slip: np.ndarray  # (2,) [m]
    slip_rotation: np.ndarray  # (2,) [rad], about each palm's normal
    cone_margin: np.ndarray  # (2,) [N]
    position_error: float
    orientation_error: float
    com_error: float
    base_error: float
    zmp_margin: float  # NaN without a loaded foot or before the settle time
    controller_s: float  # wall time of the controller step


class ShakeEpisode:
    """The scene, read-out, controller and reference of one run, stepped period by period."""

    def __init__(self, config: EpisodeConfig) -> None:
        self.config = config
        mass_scale, friction_scale = (
            (1.0, 1.0) if config.seed is None else randomisation(config.seed)
        )
        self.mass_scale, self.friction_scale = mass_scale, friction_scale
        self.scene = ShakeScene(
            replace(config.scene, mass_scale=mass_scale, friction_scale=friction_scale)
        )
        self.mu = config.scene.palm_friction * friction_scale
        self.data = self.scene.make_data()
        self.readout = SensorReadout(self.scene)
        self.dt = self.scene.config.control_period
        position0, rotation0 = self.scene.object_pose(self.data)
        self.trajectory = replace(config.trajectory, position0=tuple(position0))
        controller_config = replace(
            config.controller,
            squeeze=config.squeeze,
            object=ObjectModel(OBJECT_MASS, OBJECT_INERTIA, reduced=config.reduced),
        )
        self.controller = ShakeController(HumanoidModel("hoap2_like"), controller_config, self.dt)
        self.reading = self.readout.read(self.data)
        self.controller.reset(
            self.reading.joint_pos[0],
            self.reading.imu_quat[0],
            self.data.qpos[self.scene.robot.qpos][:3].copy(),
            position0,
            rotation0,
        )
        m, d, r = self.scene.model, self.data, self.scene.robot
        self._arms = np.array(
            [_HOAP2.actuated_joints.index(j) for arm in _HOAP2.arm_joints for j in arm]
        )
        self._sole = SoleGeometry(*(2 * m.geom_size[r.sole_geoms[0], :2]))
        self._fall = FallCriterion()
        self._base_height0 = float(d.xpos[r.waist_body, 2])
        self._com0 = d.subtree_com[r.waist_body].copy()
        self._base_rot0 = d.xmat[r.waist_body].reshape(3, 3).copy()
        palm_p, palm_r = self.scene.palm_poses(d)
        self._palm_in_object = np.einsum("ji,kj->ki", rotation0, palm_p - position0)
        self._palm_rot_in_object = np.einsum("ji,kjl->kil", rotation0, palm_r)  # (2, 3, 3)
        self._height0 = float(position0[2])
        self.t = 0.0
        self.no_contact_s = 0.0
        self.support_lowered = False
        self.end_reason: str | None = None

    def reference(self) -> ObjectReference:
        """The reference at the current time."""
        return self.trajectory.sample(self.t)

    def period(self, squeeze_offset: float = 0.0, acceleration_offset=None) -> PeriodRecord:
        """Advance one control period; sets :attr:`end_reason` when the run must stop.

        Args:
            squeeze_offset: a residual on the squeeze setpoint [N] (the environment's action).
            acceleration_offset: (6,) residual on the object's reference acceleration.
        """
        scene, data, traj = self.scene, self.data, self.trajectory
        if not self.support_lowered and self.t >= traj.t_lift:
            risen = scene.object_pose(data)[0][2] - self._height0
            if risen < LIFTED_FRACTION * traj.lift and self.end_reason is None:
                self.end_reason = "not lifted"
            scene.lower_support(data)
            self.support_lowered = True
        ref = traj.sample(self.t)
        if acceleration_offset is not None:
            ref = ref._replace(acceleration=ref.acceleration + acceleration_offset)
        reading = _robot_rows(self.reading)
        estimate = traj.t_lift + 0.1 <= self.t < traj.t_shake
        start = time.perf_counter()
        try:
            out = self.controller.step(reading, ref, estimate, squeeze_offset)
        except WrenchQPError as err:
            self.end_reason = f"controller: {err}"
            out = None
        elapsed = time.perf_counter() - start
        if out is not None:
            scene.set_torque(data, out.tau)
        self.reading = self.readout.step_averaged(data, scene.config.n_substeps)
        self.t += self.dt
        return self._record(ref, out, elapsed)

    def _record(self, ref: ObjectReference, out, elapsed: float) -> PeriodRecord:
        scene, data, traj = self.scene, self.data, self.trajectory
        r = scene.robot
        why = unstable_reason(data)
        if why is not None and self.end_reason is None:
            self.end_reason = f"unstable: {why}"
        position, rotation = scene.object_pose(data)
        palm_p, palm_r = scene.palm_poses(data)
        rel = np.einsum("ji,kj->ki", rotation, palm_p - position) - self._palm_in_object
        slip = np.hypot(rel[:, 0], rel[:, 2])  # the faces are the box's ±y: x and z are tangent
        # palm j's rotation since the keyframe, relative to the box, in its own frame: its z
        # component turns the palm about the contact normal
        turn = np.einsum("kji,jl,klm->kim", self._palm_rot_in_object, rotation.T, palm_r)
        slip_rotation = np.abs([pin.log3(turn[k])[2] for k in range(2)])
        contact = scene.palm_contact(data)
        margin = friction_margin(contact.wrench, self.mu)
        grasped = self.t >= traj.t_grasp
        if self.support_lowered and not np.any(contact.n_points):
            self.no_contact_s += self.dt
        else:
            self.no_contact_s = 0.0
        if self.end_reason is None and (
            scene.object_on_floor(data)
            or (grasped and slip.max() > DROP_SLIP_M)
            or self.no_contact_s >= DROP_NO_CONTACT_S
        ):
            self.end_reason = "dropped"
        base_rot = data.xmat[r.waist_body].reshape(3, 3)
        if self.end_reason is None and self._fall.has_fallen(
            float(data.xpos[r.waist_body, 2]),
            self._base_height0,
            float(np.arccos(np.clip(base_rot[2, 2], -1, 1))),
        ):
            self.end_reason = "fell"
        zmp = self.readout.zmp(data, self.reading)
        zmp_m = float("nan")
        if self.t > SETTLE_S and zmp.valid[0]:
            soles = data.site_xpos[r.sole_sites]
            yaw = [
                np.arctan2(m[1, 0], m[0, 0]) for m in data.site_xmat[r.sole_sites].reshape(2, 3, 3)
            ]
            poses = np.column_stack([soles[:, :2], yaw])
            zmp_m = zmp_margin(zmp.zmp[0], poses, zmp.in_contact[0], self._sole)
        twist = data.qvel[scene.object_qvel].copy()
        twist[3:] = rotation @ twist[3:]  # MuJoCo's free-joint ω is in the body frame
        reading = self.reading
        return PeriodRecord(
            t=self.t,
            phase=ref.phase,
            ref_position=ref.position,
            ref_rotvec=pin.log3(ref.rotation),
            ref_twist=ref.twist,
            position=position,
            rotvec=pin.log3(rotation),
            twist=twist,
            arm_velocity=reading.joint_vel[0, self._arms].copy(),
            palm_wrench_sensor=reading.hand_wrench[0].copy(),
            palm_wrench_cmd=np.zeros((2, 6)) if out is None else out.palm_wrench,
            slip=slip if grasped else np.zeros(2),
            slip_rotation=slip_rotation if grasped else np.zeros(2),
            cone_margin=margin,
            position_error=float(np.linalg.norm(position - ref.position)),
            orientation_error=float(np.linalg.norm(pin.log3(ref.rotation.T @ rotation))),
            com_error=float(np.linalg.norm(data.subtree_com[r.waist_body] - self._com0)),
            base_error=float(np.linalg.norm(pin.log3(self._base_rot0.T @ base_rot))),
            zmp_margin=zmp_m,
            controller_s=elapsed,
        )


def _robot_rows(reading):
    """The first (only) robot's rows of a :class:`SensorReading`."""
    return type(reading)(*(field[0] for field in reading))


def _finite_max(values) -> float:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(values.max()) if values.size else float("nan")


def summarise(episode: ShakeEpisode, records: list[PeriodRecord]) -> dict:
    """The JSON metrics of a run (module doc)."""
    traj = episode.trajectory
    shake = [r for r in records if r.t >= traj.t_shake]
    grasped = [r for r in records if r.t >= traj.t_grasp]
    slip = np.array([r.slip for r in grasped]) if grasped else np.zeros((1, 2))
    turn = np.array([r.slip_rotation for r in grasped]) if grasped else np.zeros((1, 2))
    margin = np.array([r.cone_margin for r in grasped]) if grasped else np.zeros((1, 2))
    zmp = np.array([r.zmp_margin for r in records])
    cost = np.array([r.controller_s for r in records]) * 1e6
    return {
        "seed": episode.config.seed,
        "squeeze_N": episode.config.squeeze,
        "dynamics": "reduced" if episode.config.reduced else "full",
        "mass_scale": episode.mass_scale,
        "friction_scale": episode.friction_scale,
        "object_mass_kg": OBJECT_MASS * episode.mass_scale,
        "palm_friction": episode.mu,
        "mass_estimate_kg": episode.controller.mass_estimate,
        "duration_s": records[-1].t if records else 0.0,
        "planned_duration_s": traj.duration,
        "end_reason": episode.end_reason,
        "dropped": episode.end_reason == "dropped",
        "not_lifted": episode.end_reason == "not lifted",
        "fell": episode.end_reason == "fell",
        "unstable": bool(episode.end_reason and episode.end_reason.startswith("unstable")),
        "completed": episode.end_reason is None,
        "slip_max_m": {"right": float(slip[:, 0].max()), "left": float(slip[:, 1].max())},
        "slip_rotation_max_rad": {
            "right": float(turn[:, 0].max()),
            "left": float(turn[:, 1].max()),
        },
        "cone_margin_min_N": float(margin.min()),
        "object_position_error_max_m": _finite_max([r.position_error for r in shake]),
        "object_orientation_error_max_rad": _finite_max([r.orientation_error for r in shake]),
        "com_error_max_m": _finite_max([r.com_error for r in records]),
        "base_orientation_error_max_rad": _finite_max([r.base_error for r in records]),
        "zmp_margin_min_m": float(np.nanmin(zmp)) if np.any(np.isfinite(zmp)) else float("nan"),
        "controller_us_per_period": {
            "median": float(np.median(cost)),
            "p95": float(np.percentile(cost, 95)),
        },
        "control_period_s": episode.dt,
    }


def run_shake(
    config: EpisodeConfig, on_period=None, stop_after: float | None = None
) -> tuple[dict, list[PeriodRecord]]:
    """Run the whole shake (or until a drop, fall, instability or controller failure).

    Args:
        config: the run.
        on_period: optional callback ``(episode, record)`` after each period (video frames).
        stop_after: end after this many seconds instead (smoke tests).

    Returns:
        (metrics of :func:`summarise`, the per-period records).
    """
    episode = ShakeEpisode(config)
    records = []
    end = (
        episode.trajectory.duration
        if stop_after is None
        else min(stop_after, episode.trajectory.duration)
    )
    while episode.t < end - 1e-9 and episode.end_reason is None:
        record = episode.period()
        records.append(record)
        if on_period is not None:
            on_period(episode, record)
    return summarise(episode, records), records
