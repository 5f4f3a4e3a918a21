"""The physics/task core of the carrying environment, indexed by robot (no PettingZoo import).

:class:`CarryCore` owns the MuJoCo scene, the sensor read-out and the analytic team controller
(:class:`~coop_envs.controllers.carry.CarryController`), and runs the reference loop of one
control period (:meth:`CarryCore.control_step`) in the order of
:func:`baselines.evaluate.run_carry`:

1. the team controller reads the sensors averaged over the previous period's substeps and
   returns each robot's servo commands (with the agents' residual, :class:`TeamResidual`);
2. the commands go to ``data.ctrl``; the seeded push on the object is switched on or off;
3. ``n_substeps`` physics steps, the read-out summed and averaged;
4. instability check (NaN/inf in qpos/qacc, MuJoCo's bad-qacc/qpos/qvel/ctrl warnings:
   MuJoCo otherwise resets silently);
5. the metrics of docs/design.md from :mod:`coop_envs.metrics` and :mod:`coop_envs.walking.support`:
   the measured internal wrenches F^I (hand wrenches mapped to O with the true poses, (6.38),
   split with the team basis, (6.65)), each robot's ZMP margin, falls.

A decision step (:meth:`~coop_envs.envs.batch.CarryBatch.step`, for one team or many) runs
``periods_per_decision`` control periods with the residual held or interpolated and stops early
when the episode ends. With zero residuals the
core is the analytic baseline: the same trajectory as ``run_carry(..., controller=...)`` of the
same seed when ``max_cycles · decision_period`` equals ``run_carry``'s ``duration``.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from collections.abc import Sequence
from typing import NamedTuple

import mujoco
import numpy as np

from coop_envs.controllers.carry import (
    CarryConfig,
    CarryController,
    CarryDiagnostics,
    RobotReading,
    TeamResidual,
    carry_basis,
    run_rounds,
)
from coop_envs.envs.config import EnvConfig, EnvConfigError
from coop_envs.envs.faults import SensorFaultProcess, hand_wrench_maps
from coop_envs.envs.observations import own_labels
from coop_envs.metrics import FallCriterion, zmp_margins
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.names import SIDES
from coop_envs.sim import Scene, SensorReadout
from coop_envs.sim.physics import BatchPhysics
from coop_envs.sim.scene import OBJECT_BODY, ConfigError
from coop_envs.sim.sensors import SensorReading
from coop_envs.sim.stability import unstable_reason
from coop_envs.sim.zmp import ZmpEstimate, zmp_from_ankle_ft
from coop_envs.spatial import wrenches_to_point
from coop_envs.walking.support import SoleGeometry

__all__ = [
    "CarryCore",
    "CoreProfile",
    "CoreSnapshot",
    "MetricViews",
    "PeriodMetrics",
    "PeriodRecord",
    "Perturbation",
    "conclude_teams",
    "period_metrics",
    "planar_poses",
    "robot_readings",
]


def robot_readings(reading: SensorReading, n: int) -> list[RobotReading]:
    """Split a team read-out into the per-robot slices the team controller takes."""
    return [
        RobotReading(
            reading.joint_pos[i],
            reading.joint_vel[i],
            reading.imu_quat[i],
            reading.imu_gyro[i],
            reading.ground_wrench[i],
            reading.hand_wrench[i],
        )
        for i in range(n)
    ]


def planar_poses(positions: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """(..., 3) planar poses ``[x, y, ψ]`` of frames at ``positions`` (..., 3) with
    ``rotations`` (..., 3, 3) in {W}: ψ the yaw of the frame's x axis."""
    yaw = np.arctan2(rotations[..., 1, 0], rotations[..., 0, 0])
    return np.concatenate([positions[..., :2], yaw[..., None]], axis=-1)


class Perturbation(NamedTuple):
    """What the seed drew at a reset."""

    mass_factor: float  # real object mass / nominal [–]
    push_time: float  # [s]
    push_angle: float  # [rad] direction of the push in the ground plane
    grasp_offsets: np.ndarray  # (p, 3) object-side grasp point offsets in {O} [m]
    joint_offsets: np.ndarray  # (n, 28) initial joint offsets [rad]


class PeriodRecord(NamedTuple):
    """One control period's outcome, measured at its end (``time``)."""

    time: float  # [s] since the reset
    diagnostics: CarryDiagnostics
    unstable: str | None
    internal: np.ndarray  # (6(p−1),) F^I measured, basis label order [N, N·m]
    internal_error: np.ndarray  # (6(p−1),) F^I − F^I,des
    zmp: ZmpEstimate | None  # None when unstable
    margins: np.ndarray  # (n,) signed ZMP margin [m], NaN without a valid ZMP
    soles: np.ndarray  # (n, 2, 3) ground-truth sole poses
    object_reference: np.ndarray  # (3,) r_O^des at ``time``
    fell: np.ndarray  # (n,) bool, cumulative since the reset


_SNAPSHOT_ATTRIBUTES = (
    "team",
    "fell",
    "reading",
    "_true_reading",
    "fault_process",
    "period_index",
    "time",
    "record",
    "com",
    "com_velocity",
)
"""What changes during an episode besides the MuJoCo data; the rest follows from the
configuration and the perturbation drawn at the reset."""


class CoreSnapshot(NamedTuple):
    """A :class:`CarryCore` at the end of a control period (:meth:`CarryCore.snapshot`)."""

    config: EnvConfig
    perturbation: Perturbation
    data: mujoco.MjData  # a copy of the whole MuJoCo data
    attributes: dict  # deep copies of the attributes in _SNAPSHOT_ATTRIBUTES


class CoreProfile:
    """Wall-clock totals of the core's components since the last :meth:`clear` [s]."""

    COMPONENTS = (
        "physics",
        "controller",
        "estimation",
        "planner",
        "preview",
        "ik",
        "dynamics",
        "feedback",
        "metrics",
        "observation",
        "reward",
    )

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.totals = dict.fromkeys(self.COMPONENTS, 0.0)
        self.periods = 0
        self.substeps = 0


class CarryCore:
    """Scene, sensors and team controller of one carrying episode (module docstring).

    Args:
        config: the environment configuration.
        duration: the episode length that places the push [s]; None: ``config.episode_duration``.
        humanoid: the robots' Pinocchio model to share (the teams of a batch share one; the
            controllers use it one after the other, never concurrently); None: a new one.

    Attributes set by :meth:`reset`: ``scene``, ``model``, ``data``, ``team``, ``perturbation``,
    ``record`` (the last :class:`PeriodRecord`, or None right after the reset), ``time``;
    ``reading``, the controller's view of the sensors (what the team controller and the
    observation read), and ``fault_process``, the
    :class:`~coop_envs.envs.faults.SensorFaultProcess` between the true read-out
    (:attr:`true_reading`, what the metrics read) and that view, None without
    ``config.sensor_faults``.
    """

    def __init__(
        self,
        config: EnvConfig,
        duration: float | None = None,
        humanoid: HumanoidModel | None = None,
    ) -> None:
        self.config = config
        self.n = config.n_robots
        self.p = 2 * self.n
        self.duration = config.episode_duration if duration is None else float(duration)
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise ValueError(f"duration must be a positive number of seconds, got {duration}")
        self.basis = carry_basis(self.n)
        self.n_internal = 6 * (self.p - 1)
        # (n, m) the labels that involve each robot's hands, its own arm pair first, then its
        # robot label (the one joining it to its partner: AB for robots A and B), …
        self.own_labels = np.array([own_labels(self.basis.labels, i) for i in range(self.n)])
        self.robot_label = self.own_labels[:, 1]
        L = self.p - 1
        # (L, n) averages of the agents' residuals onto the labels they act on
        self._label_average = np.zeros((L, self.n))
        self._gain_average = np.zeros((L, self.n))
        for i in range(self.n):
            self._label_average[self.robot_label[i], i] = 1.0
            self._gain_average[self.own_labels[i], i] = 1.0
        for average in (self._label_average, self._gain_average):
            counts = average.sum(axis=1, keepdims=True)
            np.divide(average, counts, out=average, where=counts > 0)
        if humanoid is None:
            humanoid = HumanoidModel(config.robot)
        elif humanoid.robot.name != config.robot:
            raise EnvConfigError(
                f"humanoid is a {humanoid.robot.name!r} (loaded from {humanoid.path}), but the "
                f"configuration's robot is "
                f"{config.robot!r}: share a HumanoidModel(config.robot)"
            )
        self.humanoid = humanoid
        try:  # compiled once; each reset changes only what the seed draws
            self._scene = Scene(config.scene_config)
        except ConfigError as error:
            raise EnvConfigError(str(error)) from error
        self.nominal_mass = float(self._scene.object_mass)
        self.nq, self.nv = self._scene.model.nq, self._scene.model.nv
        model = self._scene.model
        self._grasp_site_ids = np.array(
            [model.site(f"object_grasp_{i}_{side}").id for i in range(self.n) for side in SIDES]
        )  # (p,) in grasp-offset order
        self._grasp_site_pos0 = model.site_pos[self._grasp_site_ids].copy()
        # the grasp plan: where each robot's hands are to hold the object (its object-side
        # grasp points in {O}, before any drawn offset) and its heading relative to the object
        # (the scene lays the object's axes along {W}'s) [m], [rad]
        self.grasp_points_planned = self._grasp_site_pos0.reshape(self.n, 2, 3).copy()
        self.headings_planned = self._scene.base_poses[:, 3].copy()
        self.data = None
        base = config.carry_config if config.carry_config is not None else CarryConfig()
        # the robot's walking configuration unless the given one names its own; every law that
        # integrates over a period runs at the environment's control period
        periodic = {
            name: dataclasses.replace(getattr(base, name), period=config.control_period)
            for name in ("impedance", "damping")
        }
        periodic["walking"] = dataclasses.replace(
            base.walking_for(config.robot), period=config.control_period
        )
        self.carry_config = CarryConfig(
            **{
                **base.__dict__,
                "controller": config.controller,
                "speed": config.speed,
                "path": config.path,
                "radius": config.path_radius,
                "waypoints": config.waypoints,
                "start_time": base.start_time if config.start_time is None else config.start_time,
                "start_ramp": base.start_ramp if config.start_ramp is None else config.start_ramp,
                **periodic,
            }
        )
        self.fall = FallCriterion(config.fall_height_fraction, config.fall_tilt_limit)
        self.profile = CoreProfile()
        self.scene: Scene | None = None
        self.record: PeriodRecord | None = None
        self._period_hooks: list = []
        self._physics: BatchPhysics | None = None  # advance()'s own, made on first use
        self._physics_time = 0.0
        self.fault_process: SensorFaultProcess | None = None
        self._true_reading = None  # the true read-out while a fault process runs
        if config.sensor_faults is not None:
            self._hand_maps = hand_wrench_maps(
                model, np.stack([r.grasp_sites for r in self._scene.robots])
            )

    def add_period_hook(self, hook) -> None:
        """Call ``hook(core, record)`` at the end of every control period, after the record is
        made (e.g. :class:`~coop_envs.envs.episode.EpisodeLog`); hooks survive resets."""
        if not callable(hook):
            raise TypeError(f"hook must be callable as hook(core, record), got {hook!r}")
        self._period_hooks.append(hook)

    # ------------------------------------------------------------------ reset
    def _draw(self, rng: np.random.Generator) -> Perturbation:
        cfg = self.config
        # the first three draws in run_carry's order: a zero-residual episode is its baseline
        mass_factor = float(rng.uniform(*cfg.mass_factor_range))
        push_time = float(rng.uniform(self.duration / 3, 2 * self.duration / 3))
        push_angle = float(rng.uniform(-math.pi, math.pi))
        grasp = np.zeros((self.p, 3))
        if cfg.grasp_offset > 0:
            grasp = rng.uniform(-cfg.grasp_offset, cfg.grasp_offset, (self.p, 3))
        robot = self._scene.robot_spec
        joints = np.zeros((self.n, robot.num_actuated))
        if cfg.initial_joint_noise > 0:
            joints = rng.uniform(-1.0, 1.0, joints.shape) * cfg.initial_joint_noise
            # legs: the feet must stay flat enough to stand
            joints[:, robot.leg_joint_indices.ravel()] *= 2.0 / 3.0
        return Perturbation(mass_factor, push_time, push_angle, grasp, joints)

    def _apply_initial_perturbation(self, perturbation: Perturbation) -> None:
        scene, model, data = self.scene, self.model, self.data
        model.site_pos[self._grasp_site_ids] = self._grasp_site_pos0 + perturbation.grasp_offsets
        if np.any(perturbation.joint_offsets):
            for i, index in enumerate(scene.robots):
                start = index.qpos.start + 7
                data.qpos[start : index.qpos.stop] += perturbation.joint_offsets[i]
                mujoco.mj_kinematics(model, data)
                lowest = np.inf
                for geom in index.sole_geoms:
                    half = model.geom_size[geom]
                    corners = np.array([[sx, sy, -1.0] for sx in (-1, 1) for sy in (-1, 1)]) * half
                    world = data.geom_xpos[geom] + corners @ data.geom_xmat[geom].reshape(3, 3).T
                    lowest = min(lowest, float(world[:, 2].min()))
                data.qpos[index.qpos.start + 2] -= lowest
        if np.any(perturbation.grasp_offsets) or np.any(perturbation.joint_offsets):
            mujoco.mj_forward(model, data)

    def reset(self, rng: np.random.Generator) -> None:
        """Start a new episode: the drawn object mass and perturbations applied to the scene
        compiled at construction (the same ``model`` and ``data`` objects every episode), a new
        team controller; with ``config.sensor_faults``, a new fault process seeded from ``rng``
        after the perturbation's draws (so the episode is the one without faults, sensed
        through them) and the controller's first view of the sensors through it."""
        self._start(self._draw(rng))
        faults = self.config.sensor_faults
        if faults is not None:
            self.fault_process = SensorFaultProcess(
                faults,
                self.n,
                self.config.control_period,
                self._hand_maps,
                np.random.default_rng(int(rng.integers(2**63))),
            )
            self._true_reading = self.reading
            self.reading = self.fault_process.sense(self.reading)

    def _start(self, perturbation: Perturbation) -> None:
        cfg = self.config
        mass = self.nominal_mass * perturbation.mass_factor
        self.scene = scene = self._scene
        self.model = model = scene.model
        if self.data is None:
            self.data = mujoco.MjData(model)
        data = self.data
        scene.set_object_mass(mass, data)
        scene.reset(data, "grasp")
        self._apply_initial_perturbation(perturbation)
        self.perturbation = perturbation
        self.readout = SensorReadout(scene)
        self.object_body = obj = model.body(OBJECT_BODY).id
        n = self.n
        self.soles_index = np.stack([r.sole_sites for r in scene.robots])  # (n, 2)
        feet0 = self.sole_poses()
        self.grasp_sites = np.stack([r.grasp_sites for r in scene.robots])  # (n, 2)
        hands0 = (
            data.site_xpos[self.grasp_sites].copy(),
            data.site_xmat[self.grasp_sites].reshape(n, 2, 3, 3).copy(),
        )
        self.team = CarryController(
            self.humanoid,
            feet0,
            hands0,
            data.xpos[obj].copy(),
            data.xmat[obj].reshape(3, 3).copy(),
            self.nominal_mass,
            self.carry_config,
        )
        self.internal_desired = self.team.law.internal_desired.copy()
        push = cfg.push_force * np.array(
            [math.cos(perturbation.push_angle), math.sin(perturbation.push_angle), 0.0]
        )
        self.push = push
        self.waists = np.array([r.waist_body for r in scene.robots])
        # what the period's metrics gather from the MuJoCo data, one index array per field:
        # the grasp sites (p), the ankle F/T sites (2n) and the soles (2n); the object and the
        # waists
        self.metric_sites = np.concatenate(
            [self.grasp_sites.ravel(), self.readout.ankle_sites.ravel(), self.soles_index.ravel()]
        )
        self.metric_bodies = np.concatenate([[obj], self.waists])
        # views of those MjData fields, taken once (each attribute access builds a new array
        # object); the data is this core's for its whole life, so they stay valid
        self.metric_views = MetricViews(
            data.site_xpos, data.site_xmat, data.xpos, data.xmat, data.subtree_com
        )
        self.nominal_height = data.xpos[self.waists, 2].copy()
        self.sole = SoleGeometry(*(2 * model.geom_size[scene.robots[0].sole_geoms[0], :2]))
        self.object_rotation0 = data.xmat[obj].reshape(3, 3).copy()
        self.object_position0 = data.xpos[obj].copy()
        self.fell = np.zeros(n, dtype=bool)
        self.reading = self.readout.read(data)
        self.period_index = 0
        self.time = 0.0
        self.record = None
        self.com = data.subtree_com[self.waists].copy()  # (n, 3) [m]
        self.com_velocity = np.zeros((n, 3))

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> CoreSnapshot:
        """Everything the episode's future depends on, copied (:class:`CoreSnapshot`)."""
        if self.scene is None:
            raise RuntimeError("call reset() before snapshot()")
        data = mujoco.MjData(self.model)
        mujoco.mj_copyData(data, self.model, self.data)
        return CoreSnapshot(
            self.config,
            self.perturbation,
            data,
            copy.deepcopy(
                {name: getattr(self, name) for name in _SNAPSHOT_ATTRIBUTES}, self._shared()
            ),
        )

    def _shared(self) -> dict:
        """A deepcopy memo that keeps the read-only Pinocchio model (and its parts) shared."""
        shared = [self.humanoid, *vars(self.humanoid).values()]
        return {id(value): value for value in shared}

    def restore(self, snapshot: CoreSnapshot) -> None:
        """Continue from ``snapshot`` (of this core or of another one with an equal
        configuration): the next :meth:`control_step` is the one that followed the snapshot,
        bit for bit. The snapshot stays usable."""
        if not isinstance(snapshot, CoreSnapshot):
            raise TypeError(f"snapshot must be a CoreSnapshot, got {type(snapshot).__name__}")
        if snapshot.config != self.config:
            raise ValueError(
                "the snapshot was taken under another EnvConfig; restore it into a core built "
                "with an equal configuration"
            )
        self._start(snapshot.perturbation)
        mujoco.mj_copyData(self.data, self.model, snapshot.data)
        for name, value in copy.deepcopy(snapshot.attributes, self._shared()).items():
            setattr(self, name, value)

    # ------------------------------------------------------------------ queries
    def sole_poses(self) -> np.ndarray:
        """(n, 2, 3) ground-truth planar sole poses ``[x, y, ψ]`` (rows right, left)."""
        sites = self.soles_index
        rot = self.data.site_xmat[sites].reshape(*sites.shape, 3, 3)
        return planar_poses(self.data.site_xpos[sites], rot)

    def push_on(self, t: float) -> bool:
        """Whether the push acts during the period that starts at ``t``."""
        start = self.perturbation.push_time
        return self.config.push_force > 0 and start <= t < start + self.config.push_duration

    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """The object's linear and angular velocity in {W} [m/s, rad/s]."""
        qvel = self.data.qvel[self.scene.object_qvel]
        rotation = self.data.xmat[self.object_body].reshape(3, 3)
        return qvel[:3].copy(), rotation @ qvel[3:]

    # ------------------------------------------------------------------ one period
    def control_step(self, residual: TeamResidual | None = None) -> PeriodRecord:
        """One control period of the reference loop (module docstring, steps 1–5): the three
        phases :meth:`command`, :meth:`advance` and :meth:`conclude` in order (a batch of teams,
        :class:`~coop_envs.envs.batch.CarryBatch`, interleaves them across teams)."""
        self.command(residual)
        self.advance()
        return self.conclude()

    def command(self, residual: TeamResidual | None = None) -> None:
        """Steps 1–2: the team controller's servo commands into ``data.ctrl``, the push set
        (:meth:`command_phases` with this team's requests solved on their own)."""
        _, (solving,) = run_rounds([self.command_phases(residual)])
        self.profile.totals["controller"] += solving

    def command_phases(self, residual: TeamResidual | None = None):
        """:meth:`command` as a generator: it yields the team controller's lists of phase
        requests (:meth:`CarryController.step_phases`: the law's, then the robots' IK), takes
        the lists of answers sent back and then writes the commands.
        :class:`~coop_envs.envs.batch.CarryBatch` gathers every team's requests of a kind
        into one solve; the driver adds the solves' wall time to the team's profile, this
        generator its own."""
        if self.scene is None:
            raise RuntimeError("call reset() before control_step()")
        data, n = self.data, self.n
        prof = self.profile.totals
        w0 = time.perf_counter()
        phases = self.team.step_phases(robot_readings(self.reading, n), residual)
        requests = next(phases)
        own = time.perf_counter() - w0
        while True:
            answers = yield requests
            w1 = time.perf_counter()
            try:
                requests = phases.send(answers)
            except StopIteration as stop:
                outputs, self._diagnostics = stop.value
                own += time.perf_counter() - w1
                break
            own += time.perf_counter() - w1
        prof["controller"] += own
        for o in outputs:
            timings = o.diagnostics.timings
            for name in ("estimation", "planner", "preview", "ik", "dynamics", "feedback"):
                prof[name] += 1e-6 * getattr(timings, name)
        for i, output in enumerate(outputs):
            index = self.scene.robots[i]
            data.ctrl[index.position_actuators] = output.q_des
            data.ctrl[index.velocity_actuators] = output.qdot_des
            data.ctrl[index.torque_actuators] = output.tau_ff
        t = self.period_index * self.config.control_period
        data.xfrc_applied[self.object_body, :3] = self.push if self.push_on(t) else 0.0

    def advance(self, physics: BatchPhysics | None = None) -> None:
        """Step 3: ``n_substeps`` physics steps with the read-out averaged: :func:`advance_teams`
        of this team alone (on ``physics``, by default one of its own on this thread)."""
        if physics is None:
            if self._physics is None:
                self._physics = BatchPhysics(1)
            physics = self._physics
        advance_teams([self], physics)

    def physics_done(self, reading: SensorReading, seconds: float) -> None:
        """Record step 3's outcome: the read-out averaged over the period and this team's
        share of the physics' wall time [s] (profiled at :meth:`begin_conclusion`). With a
        fault process the read-out is :attr:`true_reading` and the controller's view
        (``reading``) is the process's; without one both are ``reading`` itself."""
        if self.fault_process is None:
            self.reading = reading
        else:
            self._true_reading = reading
            self.reading = self.fault_process.sense(reading)
        self._physics_time = seconds

    @property
    def true_reading(self) -> SensorReading:
        """The period's true read-out, averaged over its substeps (what the metrics read):
        ``reading`` itself when no sensor faults are configured."""
        return self.reading if self.fault_process is None else self._true_reading

    def conclude(self) -> PeriodRecord:
        """Steps 4–5: instability check and the period's metrics; returns its record
        (:func:`conclude_teams` of this team alone)."""
        return conclude_teams([self])[0]

    def begin_conclusion(self) -> str | None:
        """Step 4 of :func:`conclude_teams` for this team: the period counted, the physics'
        time profiled, and the instability check; a team found unstable gets its record (NaN
        metrics) here. Returns the reason, or None."""
        self.profile.totals["physics"] += self._physics_time
        self.period_index += 1
        self.time = self.period_index * self.config.control_period
        reason = unstable_reason(self.data)
        if reason is not None:
            n = self.n
            nan = np.full(self.n_internal, np.nan)
            self.record = PeriodRecord(
                self.time,
                self._diagnostics,
                reason,
                nan,
                nan,
                None,
                np.full(n, np.nan),
                np.full((n, 2, 3), np.nan),
                self.team.object_reference(self.time),
                self.fell.copy(),
            )
        return reason

    def metric_fields(self) -> tuple[np.ndarray, ...]:
        """This team's inputs to :func:`period_metrics`, gathered: the metric sites' positions
        (p + 4n, 3) and rotations (p + 4n, 9), the object's and waists' positions (1 + n, 3),
        the waists' z-z rotation entries (n,) and subtree CoMs (n, 3), the true averaged hand
        and ground wrenches (n, 2, 6), the nominal waist heights (n,), F^I,des and the CoMs of the
        period before (n, 3)."""
        views, sites, waists = self.metric_views, self.metric_sites, self.waists
        return (
            views.site_xpos[sites],
            views.site_xmat[sites],
            views.xpos[self.metric_bodies],
            views.xmat[waists, 8],
            views.subtree_com[waists],
            self.true_reading.hand_wrench,
            self.true_reading.ground_wrench,
            self.nominal_height,
            self.internal_desired,
            self.com,
        )

    def finish_conclusion(self, metrics: PeriodMetrics, q: int) -> None:
        """Step 5 for this team from row ``q`` of the teams' :class:`PeriodMetrics`: its falls
        and CoM state updated, its record made of views of the rows."""
        self.fell |= metrics.fell[q]
        self.com_velocity = metrics.com_velocity[q]
        self.com = metrics.com[q]
        self.record = PeriodRecord(
            self.time,
            self._diagnostics,
            None,
            metrics.internal[q],
            metrics.internal_error[q],
            ZmpEstimate(*(field[q] for field in metrics.zmp)),
            metrics.margins[q],
            metrics.soles[q],
            self.team.object_reference(self.time),
            self.fell.copy(),
        )

    def run_period_hooks(self) -> None:
        """Every hook of :meth:`add_period_hook` with the period's record."""
        for hook in self._period_hooks:
            hook(self, self.record)

    # ------------------------------------------------------------------ the agents' residual
    def residual(self, scaled: np.ndarray, yaws: np.ndarray) -> TeamResidual:
        """A :class:`TeamResidual` from the agents' (n, 22) physical residuals, each robot's in
        its ego frame (yaw ``yaws[i]`` about z: the frame of its observation), as
        :class:`~coop_envs.envs.parallel_env.CarryParallelEnv` documents them: the hand and
        internal-wrench vectors turned into {W}; each agent's internal wrench on its robot
        label (:attr:`robot_label`), averaged over the agents that share it; each agent's gain
        fraction on every label that involves its hands, averaged likewise. All-zero blocks
        give None, so a zero action is the analytic controller bit for bit."""
        n = self.n
        if not scaled.any():  # the analytic controller: nothing to turn or average
            return TeamResidual(None, None, None, None)
        c, s = np.cos(yaws), np.sin(yaws)
        rotations = np.zeros((n, 3, 3))
        rotations[:, 0, 0], rotations[:, 0, 1] = c, -s
        rotations[:, 1, 0], rotations[:, 1, 1] = s, c
        rotations[:, 2, 2] = 1.0
        hands = scaled[:, :12]
        if np.any(hands):
            vectors = hands.reshape(n, 4, 3)
            hands = np.einsum("nij,nkj->nki", rotations, vectors).reshape(self.p, 6)
        else:
            hands = None
        feet = scaled[:, 12:15]
        internal = scaled[:, 15:21]
        if np.any(internal):
            world = np.einsum("nij,nkj->nki", rotations, internal.reshape(n, 2, 3)).reshape(n, 6)
            internal = self._label_average @ world  # (p − 1, 6)
        else:
            internal = None
        gains = scaled[:, 21]
        gains = 1.0 + self._gain_average @ gains if np.any(gains) else None
        return TeamResidual(hands, feet if np.any(feet) else None, internal, gains)


class MetricViews(NamedTuple):
    """The MjData fields the period's metrics read (views of one core's data)."""

    site_xpos: np.ndarray  # (nsite, 3)
    site_xmat: np.ndarray  # (nsite, 9)
    xpos: np.ndarray  # (nbody, 3)
    xmat: np.ndarray  # (nbody, 9)
    subtree_com: np.ndarray  # (nbody, 3)


class PeriodMetrics(NamedTuple):
    """Step 5's metrics of k teams of one configuration, leading axis the team."""

    internal: np.ndarray  # (k, 6(p−1)) F^I measured [N, N·m]
    internal_error: np.ndarray  # (k, 6(p−1)) F^I − F^I,des
    zmp: ZmpEstimate  # fields (k, n, …)
    margins: np.ndarray  # (k, n) [m], NaN without a valid ZMP
    soles: np.ndarray  # (k, n, 2, 3) ground-truth sole poses
    fell: np.ndarray  # (k, n) bool, this period's fall check
    com: np.ndarray  # (k, n, 3) [m]
    com_velocity: np.ndarray  # (k, n, 3) [m/s]


def period_metrics(cores: Sequence[CarryCore]) -> PeriodMetrics:
    """The metrics of step 5 for stable teams of one configuration, one array pass over all
    their robots (R = k·n rows): each team's MuJoCo fields and averaged F/T readings gathered
    into (k, …) arrays, then the hand wrenches mapped to O with the true poses (6.38) and
    split with the team basis (6.65), one product per team; the ZMP from the ankle F/T
    (:func:`~coop_envs.sim.zmp.zmp_from_ankle_ft`), its margin to the true soles' support
    polygon (:func:`~coop_envs.metrics.zmp_margins`), the fall check and the CoM velocity over
    the period. Each row equals the team's own computation bit for bit."""
    first = cores[0]
    k, n, p = len(cores), first.n, first.p
    (sites, frames, bodies, tilts, com, hands, ground, nominal, desired, previous) = (
        np.stack(column) if k > 1 else column[0][None]  # one team: a view, not a copy
        for column in zip(*(c.metric_fields() for c in cores), strict=True)
    )
    hands = hands.reshape(k * p, 6)
    offsets = sites[:, :p] - bodies[:, :1]  # grasp points from O [m]
    wrench_object = wrenches_to_point(
        frames[:, :p].reshape(k * p, 3, 3), offsets.reshape(k * p, 3), hands
    ).reshape(k, 1, 6 * p)
    internal = first.basis.split(wrench_object)[1][:, 0]  # (k, 6(p−1)): a product per team
    ankles = slice(p, p + 2 * n)
    readout = first.readout
    zmp = zmp_from_ankle_ft(
        ground,
        sites[:, ankles].reshape(k, n, 2, 3),
        frames[:, ankles].reshape(k, n, 2, 3, 3),
        readout.ft_heights,
        readout.min_normal_force,
    )
    soles = planar_poses(
        sites[:, p + 2 * n :].reshape(k, n, 2, 3), frames[:, p + 2 * n :].reshape(k, n, 2, 3, 3)
    )
    valid = np.flatnonzero(zmp.valid.ravel())
    margins = np.full(k * n, np.nan)
    margins[valid] = zmp_margins(
        zmp.zmp.reshape(k * n, 3)[valid, :2],
        soles.reshape(k * n, 2, 3)[valid],
        zmp.in_contact.reshape(k * n, 2)[valid],
        first.sole,
    )
    fell = first.fall.fallen(bodies[:, 1:, 2], nominal, tilts)
    return PeriodMetrics(
        internal,
        internal - desired,
        zmp,
        margins.reshape(k, n),
        soles,
        fell,
        com,
        (com - previous) / first.config.control_period,
    )


def advance_teams(cores: Sequence[CarryCore], physics: BatchPhysics) -> None:
    """Step 3 of every team in ``cores`` (of one configuration): one control period of physics
    for all of them in compiled code (:meth:`~coop_envs.sim.physics.BatchPhysics.advance`,
    ``mujoco.rollout`` on each team's own data, no Python per substep; bit for bit with the
    ``mj_step`` loop of :meth:`~coop_envs.sim.sensors.SensorReadout.step_averaged`), each
    team's read-out averaged over the substeps. The wall time is shared equally."""
    if not cores:
        return
    w0 = time.perf_counter()
    readings = physics.advance(
        [core.model for core in cores],
        [core.data for core in cores],
        [core.readout for core in cores],
        cores[0].scene.n_substeps,
    )
    share = (time.perf_counter() - w0) / len(cores)
    for core, reading in zip(cores, readings, strict=True):
        core.physics_done(reading, share)


def conclude_teams(cores: Sequence[CarryCore]) -> list[PeriodRecord]:
    """Steps 4–5 of every team in ``cores`` (of one configuration) after its physics: the
    instability check per team (:meth:`CarryCore.begin_conclusion`), then the metrics of all
    stable teams in one array pass (:func:`period_metrics`), each team's record made of its
    rows, and each team's period hooks. Returns the records in the order of ``cores``; a
    single environment is this with one team. The pass's wall time is shared equally among
    the stable teams' ``metrics`` profiles."""
    w0 = time.perf_counter()
    stable = [core for core in cores if core.begin_conclusion() is None]
    if stable:
        metrics = period_metrics(stable)
        for q, core in enumerate(stable):
            core.finish_conclusion(metrics, q)
        share = (time.perf_counter() - w0) / len(stable)
        for core in stable:
            profile = core.profile
            profile.totals["metrics"] += share
            profile.periods += 1
            profile.substeps += core.scene.n_substeps
    for core in cores:
        core.run_period_hooks()
    return [core.record for core in cores]
