"""Humanoids carrying one object together: the team controllers of §6.4.3–§6.4.6.

Three controllers share one interface (:class:`CarryController`); each reads only what the robots
read (encoders, IMU, ankle and wrist F/T — one :class:`~coop_envs.sim.sensors.SensorReading`
slice per robot) and its own Pinocchio model:

* ``"symmetry"`` (§6.4.5, Fig. 6.16): one central :class:`~coop_envs.controllers.symmetry.
  SymmetryLaw` moves the team's hand references (object motion under position control along the
  reference path, internal wrenches under force control to their setpoint); each robot's
  footstep planner (§6.4.1) follows the ground projection of the mid-point between its reference
  hands, and its walking controller (preview control, whole-body IK (6.89)) turns both into
  joint targets. The object's weight, shared by the load-sharing coefficients (6.48), is fed
  forward into each robot's inverse dynamics.
* ``"position_only"``: the same with S = 0 — the ablation of Fig. 6.25.
* ``"leader_follower"`` (§6.4.4): the leader walks at the commanded velocity with its arms under
  impedance control about their nominal pose; each follower's arms are under damping control and
  its steps come from the PD law (6.90) on the displacement of its hands from neutral, which
  sets the target of its on-line footstep planner.

The object reference is a path (:mod:`coop_envs.cooperation.path`: straight along +x, an arc,
or waypoints) followed at ``speed`` from ``start_time`` after the first period, the object's
heading turning with the path's tangent.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, NamedTuple

import numpy as np

from coop_envs._validation import as_finite_array, unchecked
from coop_envs.controllers.estimation import grasp_poses as estimated_grasp_poses
from coop_envs.controllers.estimation import hand_poses as estimated_hand_poses
from coop_envs.controllers.estimation import measure_kinematics
from coop_envs.controllers.leader_follower import (
    ArmDampingLaw,
    ArmImpedanceLaw,
    DampingConfig,
    ImpedanceConfig,
    hand_wrench_world,
    rotate_wrenches,
)
from coop_envs.controllers.symmetry import (
    LawRequest,
    SymmetryConfig,
    SymmetryLaw,
    grasp_sticks,
)
from coop_envs.controllers.symmetry import step_batch as law_step_batch
from coop_envs.controllers.walking import (
    WalkingCommand,
    WalkingController,
    WalkingControllerConfig,
    WalkingOutput,
    solve_walker_requests,
)
from coop_envs.cooperation import InternalWrenchBasis, team_basis
from coop_envs.cooperation.path import PATH_KINDS, make_path
from coop_envs.robot.ik import Pose
from coop_envs.robot.model import HumanoidModel
from coop_envs.robot.registry import team_gait_phase, team_law_parameters
from coop_envs.spatial import GRAVITY, so3_exp
from coop_envs.walking.footsteps import mean_heading, wrap_angle
from coop_envs.walking.planner import reference_pose_from_hands, reference_poses_from_hands

__all__ = [
    "CONTROLLERS",
    "FOUR_ROBOT_LABEL_GAIN_SCALE",
    "GAIT_PHASES",
    "CarryConfig",
    "CarryController",
    "CarryDiagnostics",
    "RobotReading",
    "TeamResidual",
    "carry_basis",
    "feet_from_hands",
    "run_rounds",
    "run_team_phases",
    "solve_team_requests",
]

CONTROLLERS = ("symmetry", "position_only", "leader_follower")
GAIT_PHASES = ("planner", "in_phase")
"""The values of :attr:`CarryConfig.gait_phase`."""

FOUR_ROBOT_LABEL_GAIN_SCALE = {
    label: (1.0, 3.0 if label == "(AB)(CD)" else 4.0, 1.0, 1.0, 1.0, 1.0)
    for label in ("(AB)(CD)", "AB", "CD", "12", "34", "56", "78")
}
"""The four-humanoid team's factors on K_F per label (:meth:`CarryConfig.symmetry_for`)."""

_SYMMETRY_FIELDS = tuple(f.name for f in fields(SymmetryConfig))
_SYMMETRY_SET_BY_TEAM = {
    "force_control": "controller ('position_only' is S = 0)",
    "period": "the control period (walking.period)",
}


def _symmetry_changes(changes) -> dict[str, Any]:
    """:attr:`CarryConfig.symmetry` checked: a copy of the mapping of field changes, whose
    names are SymmetryConfig fields the team does not set and whose values SymmetryConfig
    accepts."""
    if isinstance(changes, SymmetryConfig):
        raise TypeError(
            "CarryConfig.symmetry takes the SymmetryConfig fields to change, as a mapping merged "
            "onto the team default (CarryConfig.symmetry_for), e.g. symmetry={'force_gain': 1e-6}; "
            "a whole SymmetryConfig would replace the team's object_feedback_gain and "
            "four-humanoid gains"
        )
    if not isinstance(changes, Mapping):
        raise TypeError(
            "CarryConfig.symmetry must be a mapping of SymmetryConfig field changes or None (the "
            f"team default), got {type(changes).__name__}"
        )
    unknown = sorted(set(changes) - set(_SYMMETRY_FIELDS))
    if unknown:
        raise ValueError(
            f"CarryConfig.symmetry names no SymmetryConfig fields {unknown}; they are "
            f"{list(_SYMMETRY_FIELDS)}"
        )
    for name, setter in _SYMMETRY_SET_BY_TEAM.items():
        if name in changes:
            raise ValueError(f"CarryConfig.symmetry cannot set {name!r}: {setter} sets it")
    changes = dict(changes)
    SymmetryConfig(**changes)  # the values' own checks, before any team is built
    return changes


class RobotReading(NamedTuple):
    """One robot's slice of a sensor read-out (what :class:`WalkingController` needs, plus the
    hand wrenches for the team law)."""

    joint_pos: np.ndarray  # (28,)
    joint_vel: np.ndarray  # (28,)
    imu_quat: np.ndarray  # (4,) w-x-y-z
    imu_gyro: np.ndarray  # (3,)
    ground_wrench: np.ndarray  # (2, 6) ground on foot, F/T frame
    hand_wrench: np.ndarray  # (2, 6) hand on object, grasp frame


class TeamResidual(NamedTuple):
    """Residuals added to what the analytic controller commands this period (the agents'
    actions, already scaled to physical units). Any field may be None (no residual).

    Attributes:
        hand_offsets: (p, 6) ``[δr; δφ]`` in {W} applied to each hand's reference pose before
            the IK [m, rad]: position added, rotation ``exp(δφ)`` applied on the left. Not fed
            back into the team law's state.
        footstep_offsets: (n, 3) ``[Δx, Δy, Δψ]`` composed onto each robot's footstep-planner
            reference pose, in that reference's own frame [m, m, rad]. The leader of
            leader–follower walks by velocity instead: it gets Δx and Δψ per single-support
            duration added to its forward speed and yaw rate.
        internal_setpoint_offsets: (p − 1, 6) added to F^I,des, one row per internal wrench of
            the team's basis (its label order), {W} [N, N·m]; ignored by leader–follower, which
            has no internal-wrench setpoint.
        force_gain_factors: (p − 1,) factors > 0 on each label's force-law gains K_F for this
            period (6.86); ignored by leader–follower.
    """

    hand_offsets: np.ndarray | None = None
    footstep_offsets: np.ndarray | None = None
    internal_setpoint_offsets: np.ndarray | None = None
    force_gain_factors: np.ndarray | None = None


@dataclass(frozen=True)
class CarryConfig:
    """The team controller.

    Attributes:
        controller: one of :data:`CONTROLLERS`.
        speed: object reference speed along its path [m/s].
        start_time: the reference starts moving this long after the first period [s]; the
            default lets the gaits start (their first step waits for the preview horizon).
        start_ramp: the reference's speed rises from 0 to ``speed`` over this time [s] after
            ``start_time`` (a smoothstep, :mod:`coop_envs.cooperation.path`); 0 (default):
            a speed step, which gives the one-period internal-force transient at
            ``start_time`` measured in docs/design.md, "The path's start".
        path: the object's reference path, one of
            :data:`~coop_envs.cooperation.path.PATH_KINDS`: ``"straight"`` (along +x),
            ``"arc"`` (of ``radius`` [m], positive turns left) or ``"waypoints"`` (``waypoints``:
            ``(x, y, ψ)`` rows in the initial object frame, joined smoothly).
        symmetry: changes to the symmetry-type law's team default, a mapping from
            :class:`~coop_envs.controllers.symmetry.SymmetryConfig` field names to values,
            merged onto it by :meth:`symmetry_for` (e.g. ``{"force_gain": 1e-6}`` keeps the
            team's ``object_feedback_gain`` and four-humanoid gains); None (default): the team
            default. A field given replaces the default's whole value: a mapping field
            (``label_gain_scale``, ``internal_setpoint``) is not merged key by key.
            ``force_control`` and ``period`` are not accepted: ``controller`` and the control
            period set them.
        walking: each robot's walking controller; None (default): the robot's own
            (:meth:`walking_for`), without the null-space posture regulariser: the hand tasks
            fix the arms, and the regulariser's pull leaks through the damped null space into
            the hands (measured: with weight 0.1, toward either the half-sitting or the grasp
            posture, two robots fall within 7 s). A configuration given is used as it is, for
            any robot.
        leader: index of the leader robot (leader–follower only).
        impedance: the leader's arm impedance.
        damping: the followers' arm damping.
        step_gain: K_Pstep of (6.90) [–]; step_damping: K_Dstep [s].
        footsteps: how the symmetry-type robots choose their footsteps:

            * ``"planner"`` (default): each robot's on-line planner of §6.4.1 plans from the
              ground projection of the mid-point of its reference hands, with the e_p / e_A
              thresholds checked at every touch-down (start, stop, hysteresis), so lateral and
              yaw errors are corrected and no path is needed in advance. With
              ``planner_prediction`` (default) each footstep is planned for the mid-point
              predicted at the end of its own swing, the object reference previewed over the
              plan (docs/design.md, "Footsteps from the hands' mid-point");
            * ``"path"``: each robot walks the object's reference path as its commanded base
              path (§6.4.1, "for a robot walking free, from a commanded base path"), started
              early by the gait's start delay so that the first step lands when the object
              starts, and corrected by ``feet_gain`` times the forward error between the feet
              reference from the mid-point of its reference hands and its planned mid-feet.
              Straight paths only (it has no yaw rate or side-step).
        feet_gain: [1/s] the correction of the "path" mode.
        planner_prediction: the planner plans each footstep for the hands' mid-point predicted
            at its touch-down: the mid-point frame carried rigidly with the object reference
            over the next few seconds (:meth:`CarryController.reference_ahead`).
            False is §6.4.1 as printed: every footstep goes to the current mid-point; footsteps
            inside the 1.6 s preview window are committed, so the feet lag the hands by about
            2.4 s (0.24 m at 0.1 m/s, beyond the arms' reach).
        planner_steps: footsteps each plan holds (the planner's look-ahead): more than the
            preview window spans (two steps), so that a moving reference never lets a stop be
            committed.
        stop_position, stop_yaw: the footstep planners' stop thresholds [m], [rad] (unless
            ``walking.planner`` is given). Small, so that a robot keeps walking while the object
            moves: each restart from standing waits for the preview horizon again.
        max_step: the longest step forward or backward a carrying robot plans [m]: with the
            CoM at the carry height, a 0.25 m step straightens both knees onto their limit.
        gait_phase: how the symmetry-type robots (and position-only's) pick the foot that
            swings first when they start to walk (:data:`GAIT_PHASES`):

            * ``"planner"``: each robot's planner picks it (§6.4.1: the foot whose first step
              leaves the smaller error; on a straight start the two differ by a few 1e-4 of
              the thresholds, so the team's phase pattern is the draw of the reference's
              round-off);
            * ``"in_phase"``: every robot's first stance foot is the one on the object's +y
              side, so all of them shift their weight the same way at the same time and their
              sideways sway moves the object with them instead of squeezing it between them
              (docs/design.md, "The team's gait phase");
            * None (default): the robot's own (:meth:`gait_phase_for`): ``"in_phase"`` for
              the G1, ``"planner"`` for the generated robots, where it was measured to change
              nothing that matters.

            Leader–follower robots walk on their own and keep their planner's choice.
    """

    controller: str = "symmetry"
    speed: float = 0.1
    start_time: float = 2.0
    start_ramp: float = 0.0
    path: str = "straight"
    radius: float = 3.0
    waypoints: tuple = ()
    symmetry: Mapping[str, Any] | None = None
    walking: WalkingControllerConfig | None = None
    leader: int = 0
    impedance: ImpedanceConfig = field(default_factory=ImpedanceConfig)
    damping: DampingConfig = field(default_factory=DampingConfig)
    step_gain: float = 1.0
    step_damping: float = 0.1
    footsteps: str = "planner"
    feet_gain: float = 0.5
    planner_prediction: bool = True
    planner_steps: int = 3
    stop_position: float = 1e-3
    stop_yaw: float = 1e-3
    max_step: float = 0.15
    gait_phase: str | None = None

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValueError(
                f"controller must be one of {list(CONTROLLERS)}, got {self.controller!r}"
            )
        if not (math.isfinite(self.speed) and abs(self.speed) <= 0.5):
            raise ValueError(f"speed must be a finite |v| ≤ 0.5 m/s, got {self.speed}")
        if self.symmetry is not None:
            object.__setattr__(self, "symmetry", _symmetry_changes(self.symmetry))
        if self.footsteps not in ("path", "planner"):
            raise ValueError(f"footsteps must be 'path' or 'planner', got {self.footsteps!r}")
        if self.gait_phase is not None and self.gait_phase not in GAIT_PHASES:
            raise ValueError(
                f"gait_phase must be one of {list(GAIT_PHASES)} or None (the robot's own), "
                f"got {self.gait_phase!r}"
            )
        if not (math.isfinite(self.start_time) and self.start_time >= 0.0):
            raise ValueError(f"start_time must be ≥ 0 s, got {self.start_time}")
        for name in ("step_gain", "step_damping", "feet_gain"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and ≥ 0, got {value}")
        if int(self.planner_steps) != self.planner_steps or self.planner_steps < 1:
            raise ValueError(f"planner_steps must be an integer ≥ 1, got {self.planner_steps}")
        if self.path not in PATH_KINDS:
            raise ValueError(f"path must be one of {list(PATH_KINDS)}, got {self.path!r}")
        if self.footsteps == "path" and self.path != "straight":
            raise ValueError(
                f"footsteps='path' follows straight paths only (no yaw rate or side-step); "
                f"path={self.path!r} needs footsteps='planner'"
            )
        self.make_path()  # checks radius / waypoints

    def walking_for(self, robot: str = "hrp2_like") -> WalkingControllerConfig:
        """Each robot's walking controller in a team of humanoids ``robot``: :attr:`walking`
        when given, else the robot's configuration
        (:meth:`WalkingControllerConfig.for_robot`) without the posture regulariser."""
        if self.walking is not None:
            return self.walking
        return WalkingControllerConfig.for_robot(robot, posture_weight=0.0)

    def gait_phase_for(self, robot: str = "hrp2_like") -> str:
        """How a team of humanoids ``robot`` picks each first swing foot: :attr:`gait_phase`
        when given, else the robot's own (:func:`~coop_envs.robot.registry.team_gait_phase`)."""
        return self.gait_phase if self.gait_phase is not None else team_gait_phase(robot)

    def symmetry_for(self, n_robots: int, robot: str = "hrp2_like") -> SymmetryConfig:
        """The symmetry-type law's configuration for a team of ``n_robots`` humanoids ``robot``:
        the team default, then the robot folder's changes
        (:func:`~coop_envs.robot.registry.team_law_parameters`), then the changes of
        :attr:`symmetry`, each merged onto the one before. The team default, every team: the
        object pose measured through the hands' forward kinematics in the loop
        (``object_feedback_gain`` 0.02 per period, 4 s⁻¹ at 5 ms; docs/design.md, "The object
        pose in the loop"). Four humanoids also: the F/T low-pass at 10 ms and the lateral (y)
        force gains raised ×3 on (AB)(CD) and ×4 on every other label (docs/design.md, "Four
        humanoids: the levers measured"). The generated robots change nothing; the G1 sets its
        own force gains and filter for both team sizes (docs/g1.md, "The team law's gains")."""
        four = (
            {"wrench_filter": 0.01, "label_gain_scale": FOUR_ROBOT_LABEL_GAIN_SCALE}
            if n_robots == 4
            else {}
        )
        default = SymmetryConfig(
            object_feedback_gain=0.02, **{**four, **team_law_parameters(robot)}
        )
        return default if not self.symmetry else replace(default, **self.symmetry)

    def make_path(self):
        """The object's reference path (:func:`~coop_envs.cooperation.path.make_path`)."""
        return make_path(
            self.path, self.speed, self.start_time, self.radius, self.waypoints, self.start_ramp
        )


class CarryDiagnostics(NamedTuple):
    """The team's view of one period."""

    time: float  # [s] since the first period
    object_position_desired: np.ndarray  # (3,) [m]
    wrench_applied: np.ndarray  # (6,) F^A measured at O [N, N·m]
    wrench_internal: np.ndarray  # (6(p−1),) F^I measured, in the basis' label order
    internal_error: np.ndarray  # (6(p−1),) F^I − F^I,des
    hand_positions_reference: np.ndarray  # (p, 3)
    hand_positions_measured: np.ndarray  # (p, 3) grasp frames from the encoders (FK), {W}
    hand_rotations_measured: np.ndarray  # (p, 3, 3)
    walking: tuple  # per robot WalkingDiagnostics


def carry_basis(n_robots: int) -> InternalWrenchBasis:
    """The team's internal-wrench basis: (6.72) for two humanoids (F12, F34, FAB), (6.78) for
    four (F(AB)(CD), FAB, FCD, F12, F34, F56, F78)."""
    order = "bottom_up" if n_robots == 2 else "top_down"
    return team_basis([2] * n_robots, order=order)


def _planar_compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Planar poses ``[x, y, ψ]``: a ∘ b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2]])


def _planar_compose_many(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`_planar_compose` of (n, 3) poses row by row (the same operations)."""
    c = np.array([math.cos(yaw) for yaw in a[:, 2].tolist()])
    s = np.array([math.sin(yaw) for yaw in a[:, 2].tolist()])
    out = np.empty(a.shape)
    out[:, 0] = a[:, 0] + c * b[:, 0] - s * b[:, 1]
    out[:, 1] = a[:, 1] + s * b[:, 0] + c * b[:, 1]
    out[:, 2] = a[:, 2] + b[:, 2]
    return out


def _planar_inverse(a: np.ndarray) -> np.ndarray:
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2]])


def solve_team_requests(requests: list) -> list:
    """The answers to a list of phase requests, in order: the law's
    (:class:`~coop_envs.controllers.symmetry.LawRequest`) solved in one batch by
    :func:`~coop_envs.controllers.symmetry.step_batch`, the walking controllers' by
    :func:`~coop_envs.controllers.walking.solve_walker_requests` (each kind in one batch)."""
    if requests and type(requests[0]) is LawRequest:  # the law's round: its requests alone
        if all(type(r) is LawRequest for r in requests):
            return law_step_batch(requests)
    else:
        if all(type(r) is not LawRequest for r in requests):
            return solve_walker_requests(requests)
    answers: list = [None] * len(requests)
    law = [k for k, r in enumerate(requests) if type(r) is LawRequest]
    if law:
        for k, answer in zip(law, law_step_batch([requests[k] for k in law]), strict=True):
            answers[k] = answer
    rest = [k for k, r in enumerate(requests) if type(r) is not LawRequest]
    if rest:
        solved = solve_walker_requests([requests[k] for k in rest])
        for k, answer in zip(rest, solved, strict=True):
            answers[k] = answer
    return answers


def run_rounds(phases: list) -> tuple[list, list[float]]:
    """Drive generators that yield lists of phase requests (:meth:`CarryController.step_phases`,
    :meth:`~coop_envs.envs.core.CarryCore.command_phases`) to their end. Each round, the
    pending requests of every generator are solved together (:func:`solve_team_requests`: one
    call per kind) and the answers sent back. Returns what each generator returns and its
    share of the solves' wall time [s] (each round's time split evenly among the generators
    still running)."""
    values: list = [None] * len(phases)
    seconds = [0.0] * len(phases)
    pending = [next(phase) for phase in phases]
    running = list(range(len(phases)))
    clock = time.perf_counter
    while running:
        if len(running) == 1:
            requests = pending[running[0]]
        else:
            requests = [r for k in running for r in pending[k]]
        t0 = clock()
        answers = solve_team_requests(requests)
        share = (clock() - t0) / len(running)
        first = 0
        still = []
        for k in running:
            count = len(pending[k])
            seconds[k] += share
            try:
                pending[k] = phases[k].send(answers[first : first + count])
            except StopIteration as stop:
                values[k] = stop.value
            else:
                still.append(k)
            first += count
        running = still
    return values, seconds


def run_team_phases(phases):
    """One generator of :func:`run_rounds`' kind driven on its own; returns what it returns."""
    return run_rounds([phases])[0][0]


def _walk(walkers, readings, commands):
    """Every robot's walking period (its kinematics measured already this period), each phase
    solved with the other robots': a generator that yields the robots' requests of a phase
    (one list per phase) and returns their :class:`WalkingOutput` in order."""
    phases = [
        walker.step_phases(reading, command, kinematics_measured=True)
        for walker, reading, command in zip(walkers, readings, commands, strict=True)
    ]
    requests = [next(phase) for phase in phases]
    while True:
        answers = yield requests
        requests, outputs = [], []
        for phase, answer in zip(phases, answers, strict=True):
            try:
                requests.append(phase.send(answer))
            except StopIteration as stop:
                outputs.append(stop.value)
        if outputs:
            if requests:
                raise RuntimeError("the walking controllers of a team ran different phases")
            return outputs


def feet_from_hands(right_hand, left_hand, feet) -> np.ndarray:
    """The mid-feet frame seen from the hands' mid-point frame, planar ``[x, y, ψ]``.

    The mid-feet frame sits at the mid-point of the two soles with their mean heading (wrapped:
    a robot facing −x has sole yaws near ±π, and they may straddle it); the hands' frame is
    :func:`~coop_envs.walking.planner.reference_pose_from_hands`. §6.4.1 plans the feet from
    the hands' mid-point: the team controller keeps this offset, measured at the grasp.

    Args:
        right_hand, left_hand: (3,) hand positions in {W} [m].
        feet: (2, 3) planar sole poses ``[x, y, ψ]``, rows right, left.
    """
    hands = reference_pose_from_hands(right_hand, left_hand)
    middle = 0.5 * (feet[0, :2] + feet[1, :2])
    offset = _planar_compose(_planar_inverse(hands), np.array([*middle, mean_heading(feet[:, 2])]))
    offset[2] = wrap_angle(offset[2])
    return offset


class CarryController:
    """The team controller (module docstring).

    Args:
        model: the robots' Pinocchio model (all robots share it).
        feet_poses: (n, 2, 3) planar sole poses ``[x, y, ψ]`` of each robot at the start (its
            initial localisation), rows right, left.
        hand_poses: ``(positions (n, 2, 3), rotations (n, 2, 3, 3))`` of the grasp frames at the
            start (the grasp plan), in {W}.
        object_position, object_rotation: the object's pose at the start (perception) in {W}.
        object_mass: M_O [kg] (known or estimated from the wrist F/T).
        config: the team controller's configuration.
    """

    def __init__(
        self,
        model: HumanoidModel,
        feet_poses,
        hand_poses,
        object_position,
        object_rotation,
        object_mass: float,
        config: CarryConfig | None = None,
    ) -> None:
        config = CarryConfig() if config is None else config
        # the robots' walking configuration and gait phase resolved for this team's robot
        robot = model.robot.name
        self.config = replace(
            config, walking=config.walking_for(robot), gait_phase=config.gait_phase_for(robot)
        )
        cfg = self.config
        feet = as_finite_array(feet_poses, (None, 2, 3), "feet_poses")
        n = feet.shape[0]
        if n < 2:
            raise ValueError(f"a carrying team needs at least 2 robots, got {n}")
        if cfg.controller == "leader_follower" and not 0 <= cfg.leader < n:
            raise ValueError(f"leader must be a robot index in [0, {n}), got {cfg.leader}")
        hand_positions = as_finite_array(hand_poses[0], (n, 2, 3), "hand_poses[0]")
        hand_rotations = as_finite_array(hand_poses[1], (n, 2, 3, 3), "hand_poses[1]")
        self.n = n
        self.p = 2 * n
        self.period = cfg.walking.period
        self.object_position0 = as_finite_array(object_position, (3,), "object_position").copy()
        self.object_rotation0 = np.asarray(object_rotation, dtype=float).copy()
        self.object_mass = float(object_mass)
        self.basis = carry_basis(n)
        self.walkers = [WalkingController(model, feet[i], cfg.walking) for i in range(n)]
        if cfg.walking.planner is None:
            for walker in self.walkers:
                planner = walker.planner_config
                walker.planner_config = replace(
                    planner,
                    stop_position=cfg.stop_position,
                    stop_yaw=min(cfg.stop_yaw, planner.start_yaw),
                    lookahead=int(cfg.planner_steps),
                    limits=replace(
                        planner.limits,
                        max_forward=min(planner.limits.max_forward, cfg.max_step),
                        max_backward=min(planner.limits.max_backward, cfg.max_step),
                    ),
                )
        positions = hand_positions.reshape(self.p, 3)
        rotations = hand_rotations.reshape(self.p, 3, 3)
        self.hand_positions0 = positions.copy()
        self.hand_rotations0 = rotations.copy()
        sticks, rho = grasp_sticks(positions, rotations, self.object_position0, object_rotation)
        symmetry = replace(
            cfg.symmetry_for(n, robot),
            force_control=cfg.controller == "symmetry",
            period=self.period,
        )
        self.law = SymmetryLaw(self.basis, sticks, rho, self.object_mass, symmetry)
        self.law.reset(positions, rotations)
        # the grasp frames as the arms' forward kinematics sees them (measure_hands): each hand's
        # grasp frame is fixed in its wrist at the pose the grasp plan gives at the first period
        self._grasp_in_fk: tuple[np.ndarray, np.ndarray] | None = None
        # the planner's reference frame sits at the mid-feet; keep its pose relative to the
        # hands' mid-point frame at the grasp (§6.4.1: targets from the hands' mid-point)
        self._feet_from_hands = np.array(
            [feet_from_hands(positions[2 * i], positions[2 * i + 1], feet[i]) for i in range(n)]
        )
        self._impedance = ArmImpedanceLaw(1, cfg.impedance)
        self._damping = [ArmDampingLaw(1, cfg.damping) for _ in range(n)]
        self._lf_hands = positions.copy()  # world hand references of the leader–follower mode
        self._com0: list[np.ndarray | None] = [None] * n
        self._com_last: list[np.ndarray | None] = [None] * n
        self._feet_mid: list[np.ndarray | None] = [None] * n
        self._step_error_prev = np.zeros((n, 3))
        self._time = 0.0
        self.path = cfg.make_path()
        # the gait's first step from standing waits start_delay + start_double_support: the
        # velocity-walking robots (path mode, the leader) walk the reference velocity commanded
        # that much later
        self._gait_lead = cfg.walking.start_delay + cfg.walking.start_double_support

    # ------------------------------------------------------------------ references
    def object_reference(self, t: float) -> np.ndarray:
        """r_O^des(t) [m]: the initial object position moved along :attr:`path`."""
        offset = self.path.pose(t)
        return self.object_position0 + np.array([offset[0], offset[1], 0.0])

    def object_rotation_reference(self, t: float) -> np.ndarray:
        """R_O^des(t): the initial object rotation turned about z by the path's heading."""
        psi = float(self.path.pose(t)[2])
        if psi == 0.0:
            return self.object_rotation0
        c, s = math.cos(psi), math.sin(psi)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ self.object_rotation0

    def object_velocity(self, t: float) -> np.ndarray:
        """ṙ_O^des(t) [m/s]."""
        velocity = self.path.velocity(t)
        return np.array([velocity[0], velocity[1], 0.0])

    def _object_planar(self, t: float) -> np.ndarray:
        """The object reference's planar pose at ``t``: ``[x, y, ψ]`` with ψ the path's
        heading change (the initial yaw cancels in :meth:`reference_ahead`)."""
        offset = self.path.pose(t)
        return np.array(
            [self.object_position0[0] + offset[0], self.object_position0[1] + offset[1], offset[2]]
        )

    def reference_ahead(self, frame: np.ndarray, t: float, inverse_now: np.ndarray | None = None):
        """The planner's prediction of a reference frame carried rigidly with the object: the
        function τ ↦ O(t+τ) ∘ O(t)⁻¹ ∘ frame, O the object reference's planar pose — the
        planner previews the object's reference motion over its footsteps, as the ZMP preview
        controller previews its ZMP reference (docs/design.md, "Footsteps from the hands'
        mid-point"). ``inverse_now``: O(t)⁻¹, when the caller has it."""
        if inverse_now is None:
            inverse_now = _planar_inverse(self._object_planar(t))
        relative = _planar_compose(inverse_now, frame)

        def ahead(tau: float) -> np.ndarray:
            return _planar_compose(self._object_planar(t + tau), relative)

        return ahead

    def _path_velocity(self, i: int, reference_pose: np.ndarray, t_next: float) -> tuple:
        """Forward speed and yaw rate of robot i in the "path" footstep mode."""
        cfg = self.config
        velocity = self.object_velocity(t_next + self._gait_lead)
        heading = float(self.walkers[i].initial_feet[0, 2])
        forward = np.array([math.cos(heading), math.sin(heading)])
        speed = float(velocity[:2] @ forward)
        # correct only once the object moves: a correction while standing would start the gait
        # early, stepping in place, and every later speed change would then wait for the
        # footsteps already committed in the preview window
        if self._feet_mid[i] is not None and t_next >= cfg.start_time:
            error = reference_pose[:2] - self._feet_mid[i]
            speed += cfg.feet_gain * float(error @ forward)
        return speed, 0.0

    def _feet_reference(self, i: int, right: np.ndarray, left: np.ndarray) -> np.ndarray:
        return self._feet_references(np.stack([right, left]), [i])[0]

    def _feet_references(self, hand_positions: np.ndarray, robots) -> np.ndarray:
        """The planner's reference frames (k, 3) of the robots ``robots`` from their hands'
        positions (2k, 3), rows right, left of each: the hands' mid-point frame composed with
        the offset kept from the grasp."""
        hands = reference_poses_from_hands(hand_positions[0::2], hand_positions[1::2])
        return _planar_compose_many(hands, self._feet_from_hands[robots])

    # ------------------------------------------------------------------ measurement
    def measure_hands(self, readings: list[RobotReading]) -> tuple[np.ndarray, np.ndarray]:
        """The grasp frames' poses measured through each robot's forward kinematics (encoders,
        IMU, anchored on its planned support), ((p, 3), (p, 3, 3)) in {W}: the kinematics of
        the readings measured (:func:`~coop_envs.controllers.estimation.measure_kinematics`)
        and :meth:`hands_from_kinematics`."""
        pairs = zip(self.walkers, readings, strict=True)
        measure_kinematics([walker.kinematics_request(reading) for walker, reading in pairs])
        return self.hands_from_kinematics()

    def hands_from_kinematics(self) -> tuple[np.ndarray, np.ndarray]:
        """The grasp frames' poses ((p, 3), (p, 3, 3)) in {W} from each robot's last measured
        kinematics (:func:`~coop_envs.controllers.estimation.hand_poses`: anchored on the
        support of its last estimate). The grasp frame's pose in the FK's wrist frame is
        calibrated at the first call (the grasp plan against the FK of that instant), so the
        grasp's offset from the model's nominal grasp site and the base estimate's initial
        error cancel. The calibration is handed to the robots' estimators, so that the next
        :func:`~coop_envs.controllers.estimation.measure_kinematics` composes every team's
        grasp frames at once (:func:`~coop_envs.controllers.estimation.grasp_poses`)."""
        estimators = [w.estimator for w in self.walkers]
        if self._grasp_in_fk is not None:
            poses = estimated_grasp_poses(estimators)  # the pass's, for the whole batch
            if poses is not None:
                return poses
        positions, rotations = estimated_hand_poses(estimators)
        positions = positions.reshape(self.p, 3)
        rotations = rotations.reshape(self.p, 3, 3)
        if self._grasp_in_fk is None:
            rotations_t = np.transpose(rotations, (0, 2, 1))
            self._grasp_in_fk = (
                np.einsum("pij,pj->pi", rotations_t, self.hand_positions0 - positions),
                rotations_t @ self.hand_rotations0,
            )
            for i, estimator in enumerate(estimators):
                rows = slice(2 * i, 2 * i + 2)
                estimator.grasp_in_fk = (self._grasp_in_fk[0][rows], self._grasp_in_fk[1][rows])
        offset, rotation = self._grasp_in_fk
        return positions + np.einsum("pij,pj->pi", rotations, offset), rotations @ rotation

    # ------------------------------------------------------------------ one period
    def _check_residual(self, residual: TeamResidual | None) -> TeamResidual:
        if residual is None:
            return TeamResidual()
        n, p = self.n, self.p
        hand = residual.hand_offsets
        feet = residual.footstep_offsets
        internal = residual.internal_setpoint_offsets
        gains = residual.force_gain_factors
        if gains is not None:
            gains = as_finite_array(gains, (p - 1,), "force_gain_factors")
            if np.any(gains <= 0.0):
                raise ValueError(
                    f"force_gain_factors must be > 0 (a factor on K_F), got {gains.tolist()}"
                )
        return TeamResidual(
            None if hand is None else as_finite_array(hand, (p, 6), "hand_offsets"),
            None if feet is None else as_finite_array(feet, (n, 3), "footstep_offsets"),
            None
            if internal is None
            else as_finite_array(internal, (p - 1, 6), "internal_setpoint_offsets").ravel(),
            gains,
        )

    def _hand_pose(self, position, rotation, hand: int, residual: TeamResidual) -> Pose:
        # unchecked: the law's own references (rotations kept orthonormal by construction)
        if residual.hand_offsets is None:
            return unchecked(Pose, position=position, rotation=rotation)
        offset = residual.hand_offsets[hand]
        return unchecked(
            Pose, position=position + offset[:3], rotation=so3_exp(offset[3:]) @ rotation
        )

    @staticmethod
    def _offset_reference(reference: np.ndarray, i: int, residual: TeamResidual) -> np.ndarray:
        if residual.footstep_offsets is None:
            return reference
        return _planar_compose(reference, residual.footstep_offsets[i])

    def step(
        self, readings: list[RobotReading], residual: TeamResidual | None = None
    ) -> tuple[list[WalkingOutput], CarryDiagnostics]:
        """One control period of the whole team from its robots' readings: :meth:`step_phases`
        with the team's IK problems solved together (:func:`run_team_phases`).

        Args:
            readings: one :class:`RobotReading` per robot.
            residual: optional residuals on the analytic commands (:class:`TeamResidual`);
                None or all-None fields reproduce the analytic controller exactly.
        """
        return run_team_phases(self.step_phases(readings, residual))

    def step_phases(self, readings: list[RobotReading], residual: TeamResidual | None = None):
        """:meth:`step` as a generator: it yields lists of requests and takes the lists of
        answers sent back (:func:`solve_team_requests`): first the robots' kinematics
        (:meth:`WalkingController.kinematics_request`: the hands' poses of the law come from
        it), then the symmetry law's period (:class:`~coop_envs.controllers.symmetry.LawRequest`,
        the symmetry type only), then the robots' walking phases
        (:meth:`WalkingController.step_phases`); it returns ``(outputs, diagnostics)``. A batch
        of teams gathers every team's requests of a kind into one solve."""
        if len(readings) != self.n:
            raise ValueError(f"expected {self.n} robot readings, got {len(readings)}")
        residual = self._check_residual(residual)
        # (p, 6) hand on object, in {H_j}; trusted: our own sensors' read-out
        hand_wrenches = np.concatenate([r.hand_wrench for r in readings])
        pairs = zip(self.walkers, readings, strict=True)
        yield [walker.kinematics_request(reading) for walker, reading in pairs]
        hand_positions, hand_rotations = self.hands_from_kinematics()
        t_next = self._time + self.period
        r_des = self.object_reference(t_next)
        rot_des = self.object_rotation_reference(t_next)
        if self.config.controller == "leader_follower":
            outputs, reference = yield from self._step_leader_follower(
                readings, hand_wrenches, residual
            )
            applied, internal = self.law.measure(hand_positions, hand_rotations, hand_wrenches)
            internal_error = internal - self.law.internal_desired
        else:
            (law,) = yield [
                LawRequest(
                    self.law,
                    r_des,
                    rot_des,
                    hand_positions,
                    hand_rotations,
                    hand_wrenches,
                    residual.internal_setpoint_offsets,
                    residual.force_gain_factors,
                )
            ]
            applied, internal, internal_error = (
                law.wrench_applied,
                law.wrench_internal,
                law.internal_error,
            )
            reference = law.hand_positions
            env_on_hands = -rotate_wrenches(law.hand_rotations, law.hand_wrench_feedforward)
            feet_references = self._feet_references(law.hand_positions, slice(None))
            inverse_now = None
            if self.config.footsteps != "path" and self.config.planner_prediction:
                inverse_now = _planar_inverse(self._object_planar(t_next))
            # the object's +y axis in the ground plane: the side of every first stance foot
            stance_side = rot_des[:2, 1] if self.config.gait_phase == "in_phase" else None
            commands = []
            for i in range(self.n):
                right, left = 2 * i, 2 * i + 1
                if self.config.footsteps == "path":
                    reference_pose = self._offset_reference(feet_references[i], i, residual)
                    base_velocity = self._path_velocity(i, reference_pose, t_next)
                    planner_reference = ahead = None
                else:
                    base_velocity = None
                    planner_reference = self._offset_reference(feet_references[i], i, residual)
                    ahead = (
                        self.reference_ahead(planner_reference, t_next, inverse_now)
                        if self.config.planner_prediction
                        else None
                    )
                command = unchecked(
                    WalkingCommand,
                    base_velocity=base_velocity,
                    reference_pose=planner_reference,
                    reference_ahead=ahead,
                    hand_targets=(
                        self._hand_pose(
                            law.hand_positions[right], law.hand_rotations[right], right, residual
                        ),
                        self._hand_pose(
                            law.hand_positions[left], law.hand_rotations[left], left, residual
                        ),
                    ),
                    hand_wrenches=env_on_hands[right : left + 1],
                    first_stance_side=stance_side,
                )
                commands.append(command)
            outputs = yield from _walk(self.walkers, readings, commands)
            for i, output in enumerate(outputs):
                feet = output.diagnostics.feet_planned
                self._feet_mid[i] = 0.5 * (feet[0, :2] + feet[1, :2])
        self._time = t_next
        diagnostics = CarryDiagnostics(
            time=self._time,
            object_position_desired=r_des,
            wrench_applied=applied,
            wrench_internal=internal,
            internal_error=internal_error,
            hand_positions_reference=np.asarray(reference).copy(),
            hand_positions_measured=hand_positions,
            hand_rotations_measured=hand_rotations,
            walking=tuple(o.diagnostics for o in outputs),
        )
        return outputs, diagnostics

    def _step_leader_follower(self, readings, hand_wrenches, residual: TeamResidual):
        """§6.4.4. The arm laws act on each robot's resultant hand force: both hands of a robot
        move together and keep their orientations. (Per-hand laws are unstable here: the two
        hands of one robot are coupled through the welded object with a stiffness of order
        1e6 N/m, far beyond what a damping law at a 5 ms period can follow.)"""
        cfg = self.config
        weight_share = self.object_mass * GRAVITY / self.p  # each hand holds this up [N]
        force_world = hand_wrench_world(self.hand_rotations0, hand_wrenches)[:, :3]  # (p, 3)
        commands = []
        for i, walker in enumerate(self.walkers):
            rows = slice(2 * i, 2 * i + 2)
            moved = np.zeros(3)  # the body's planned travel since the start (planned CoM)
            if self._com0[i] is not None:
                moved[:2] = self._com_last[i][:2] - self._com0[i][:2]
            nominal = self.hand_positions0[rows] + moved  # hands carried with the body
            error = np.zeros((1, 6))  # resultant hand-on-object force minus the weight share
            error[0, :3] = force_world[rows].sum(axis=0)
            error[0, 2] -= 2.0 * weight_share
            if i == cfg.leader:
                offset = self._impedance.step(error).translation[0]
                self._lf_hands[rows] = nominal + offset
                heading = float(walker.initial_feet[0, 2])
                # the path's speed and yaw rate, started one gait start delay early (as the
                # footstep planners' preview) so that its first step lands when the object
                # reference starts
                t_ahead = self._time + self.period + self._gait_lead
                path_velocity = self.path.velocity(t_ahead)
                moving = float(np.hypot(path_velocity[0], path_velocity[1])) > 0.0
                velocity = (self.path.speed_at(t_ahead) if moving else 0.0, float(path_velocity[2]))
                if residual.footstep_offsets is not None:  # the leader walks by velocity
                    velocity = (
                        velocity[0] + residual.footstep_offsets[i, 0] / cfg.walking.single_support,
                        velocity[1] + residual.footstep_offsets[i, 2] / cfg.walking.single_support,
                    )
                velocity = (velocity[0] * (1.0 if math.cos(heading) >= 0 else -1.0), velocity[1])
                command = WalkingCommand(base_velocity=velocity)
            else:
                offset = self._damping[i].step(error).translation[0]  # ΔX of (6.90)
                self._lf_hands[rows] = nominal + offset
                rate = (offset - self._step_error_prev[i]) / self.period
                self._step_error_prev[i] = offset
                step = cfg.step_gain * offset + cfg.step_damping * rate  # (6.90), planar part
                neutral = self._feet_reference(i, nominal[0], nominal[1])
                reference_pose = neutral + np.array([step[0], step[1], 0.0])
                command = WalkingCommand(
                    base_velocity=None,
                    reference_pose=self._offset_reference(reference_pose, i, residual),
                )
            command = replace(
                command,
                hand_targets=(
                    self._hand_pose(
                        self._lf_hands[2 * i], self.hand_rotations0[2 * i], 2 * i, residual
                    ),
                    self._hand_pose(
                        self._lf_hands[2 * i + 1],
                        self.hand_rotations0[2 * i + 1],
                        2 * i + 1,
                        residual,
                    ),
                ),
                hand_wrenches=np.tile([0.0, 0.0, -weight_share, 0.0, 0.0, 0.0], (2, 1)),
            )
            commands.append(command)
        outputs = yield from _walk(self.walkers, readings, commands)
        for i, output in enumerate(outputs):
            self._com_last[i] = output.diagnostics.com_planned.copy()
            if self._com0[i] is None:
                self._com0[i] = self._com_last[i].copy()
        return outputs, self._lf_hands.copy()
