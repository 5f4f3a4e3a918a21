"""Per-agent observations of ``carry_v1`` and ``carry_v2``: layout, bounds and assembly.

Each agent (humanoid ``i``) observes a flat float32 vector whose slices are named in
:func:`observation_structure`. It is the analytic controller's own view: sensors (encoders,
IMU, the wrist and ankle F/T) and what the controller computes from them and from its plan.
Nothing comes from the simulator's ground truth; the privileged quantities are in the team's
state (:mod:`coop_envs.envs.state`), for centralised critics.

**The ego frame.** Vectors are expressed in the frame of the robot's *planned* stance sole
(the controller's current stance foot; the right one before the first step): origin at the
sole centre, x forward, y to the left, z up, turned by the sole's planned yaw ψ. Two robots
facing each other therefore see their side of the object the same way, which a policy shared
across the agents needs (the ``role`` tells them apart where it matters).

==========================  =========  ===============================================  ========
name                        size       meaning                                          unit
==========================  =========  ===============================================  ========
``imu_quat``                4          waist orientation in {W}, w-x-y-z                –
``imu_gyro``                3          waist angular velocity, IMU frame                rad/s
``joint_pos``               28         encoders, ``ACTUATED_JOINTS`` order              rad
``joint_vel``               28                                                          rad/s
``hand_wrench``             12         right, left hand on object, grasp frame          N, N·m
``zmp``                     2          ZMP measured by the ankle F/T, ego frame; 0 if   m
                                       no foot is loaded
``zmp_valid``               1          1 when a foot carries load, else 0               –
``zmp_margin``              1          signed distance of that ZMP to the planned       m
                                       soles' support polygon of the loaded feet, +
                                       inside; 0 if invalid
``feet_contact``            2          right, left foot loaded (ankle F/T)              –
``com``                     3          CoM estimated by the controller, ego frame       m
``com_velocity``            3          its velocity, ego axes                           m/s
``gait_phase``              3          one-hot: right support, left support, double     –
``phase_fraction``          1          how far the gait segment under way has run       –
``segment_remaining``       1          time to the end of that segment                  s
``lift_off``                2          time to the right, left foot's next lift-off     s
``touch_down``              2          time to its next touch-down                      s
``next_footstep``           4          the swing under way or the next one planned:     m, rad,
                                       x, y, ψ in the ego frame, then +1 right foot,    –
                                       −1 left; all 0 when none is planned
``swing_sole``              3          the other sole's planned pose, ego frame         m, rad
``com_preview``             8          the pattern's planned CoM (x, y) at each of      m
                                       :data:`PREVIEW_TIMES` ahead, ego frame
``zmp_preview``             8          its planned ZMP at the same times                m
``role``                    4          the agent's place in the team, fixed at the      m, –
                                       grasp: its hands' mid-point in the object frame
                                       (x, y), and cos, sin of its heading there
``object_position_error``   3          object position as the hands see it (forward     m
                                       kinematics, :meth:`SymmetryLaw.object_pose`)
                                       minus r_O^des, ego axes
``object_rotation_error``   3          log(R_O,desᵀ R_O) of that estimate, ego axes     rad
``internal_error``          6(p−1)     the team's F^I − F^I,des as the controller       N, N·m
                                       measures it, the agent's own labels first
                                       (:func:`label_order`), each wrench in ego axes
``nominal_hands``           6          analytic hand reference − measured (forward      m
                                       kinematics) hand position, right then left, ego
                                       axes
==========================  =========  ===============================================  ========

**carry_v2** (``EnvConfig.version == 2``) changes four things, for a robot's honest view:

==========================  =========  ===============================================  ========
``gravity``                 3          replaces ``imu_quat``: the unit direction of     –
                                       gravity in the IMU frame, R_IMUᵀ (0, 0, −1),
                                       from the IMU's orientation estimate (through
                                       the sensor faults when they are on); no yaw
``internal_error``          6(p−1)     F^I − F^I,des against the *task's* setpoint      N, N·m
                                       (what the reward pays for), not the setpoint
                                       the agents' residual shifted; still F^I as the
                                       controller measures it (its FK poses, (6.38),
                                       (6.65))
``role``                    4          from the grasp plan (the scene's planned grasp   m, –
                                       points on the object and headings), not from
                                       the simulator's poses at the reset
``previous_action``         22         the agent's previous action, clipped to          –
                                       [−1, 1] (0 after a reset), appended last
==========================  =========  ===============================================  ========

and right after a reset (``settle_time=0``) every entry comes from the sensors and the
controller's own state: the planned soles (the controller's ``initial_feet``), the hands
where the controller's grasp plan has them (its first forward-kinematics estimate is
calibrated to them, :meth:`~coop_envs.controllers.carry.CarryController.hands_from_kinematics`)
and the CoM from the encoders and the IMU anchored on the planned soles, as the controller's
first period computes it; ``carry_v1`` reads the simulator's soles, hands and subtree CoM
there. Legged-RL environments (MuJoCo Playground's G1 joystick, Isaac Lab's velocity tasks)
observe the projected gravity and the gyro for the same reason: no IMU gives world yaw
without drift, and the task needs none (the ego frame is the planned stance sole's).

Times to events are capped at :data:`TIME_CAP` (also when no such event is planned). Bounds
are finite where the quantity is physically bounded (unit quaternion, flags, one-hots,
fractions, the capped times, joint angles within ±2π, rotation errors and yaws within ±π) and
infinite elsewhere.
"""

from __future__ import annotations

import copy
import functools
import math
import re
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from coop_envs.controllers.estimation import KinematicsRequest, anchored, measure_kinematics
from coop_envs.envs.config import ACTION_SIZE
from coop_envs.metrics import zmp_margins
from coop_envs.robot.registry import robot_spec
from coop_envs.spatial import so3_log
from coop_envs.walking.footsteps import Foot, SupportPhase, wrap_angle

__all__ = [
    "PREVIEW_TIMES",
    "TIME_CAP",
    "EgoFrames",
    "TeamView",
    "agent_roles",
    "ego_soles",
    "footstep_features",
    "gravity_in_imu",
    "label_order",
    "observation_bounds",
    "observation_size",
    "observation_structure",
    "observe",
    "observe_teams",
    "own_labels",
    "planned_roles",
    "team_view",
    "timing_features",
]

PREVIEW_TIMES = (0.05, 0.1, 0.2, 0.4)
"""Times ahead of the current period at which ``com_preview`` and ``zmp_preview`` sample the
pattern [s]: a touch-down's force transient rises within 20 ms and the steps come every 0.8 s,
so the window reaches half a step ahead."""

TIME_CAP = 2.0
"""The cap on ``segment_remaining``, ``lift_off`` and ``touch_down`` [s] (two steps)."""

_FIXED = (
    ("imu_quat", 4),
    ("imu_gyro", 3),
    ("joint_pos", None),  # one entry per actuated joint of the robot (RobotSpec)
    ("joint_vel", None),
    ("hand_wrench", 12),
    ("zmp", 2),
    ("zmp_valid", 1),
    ("zmp_margin", 1),
    ("feet_contact", 2),
    ("com", 3),
    ("com_velocity", 3),
    ("gait_phase", 3),
    ("phase_fraction", 1),
    ("segment_remaining", 1),
    ("lift_off", 2),
    ("touch_down", 2),
    ("next_footstep", 4),
    ("swing_sole", 3),
    ("com_preview", 2 * len(PREVIEW_TIMES)),
    ("zmp_preview", 2 * len(PREVIEW_TIMES)),
    ("role", 4),
    ("object_position_error", 3),
    ("object_rotation_error", 3),
)


def _check_version(version) -> int:
    if version not in (1, 2) or isinstance(version, bool):
        raise ValueError(f"version must be 1 (carry_v1) or 2 (carry_v2), got {version!r}")
    return int(version)


def observation_structure(
    n_robots: int, version: int = 1, robot: str = "hrp2_like"
) -> dict[str, slice]:
    """Name → slice of one agent's observation vector of ``carry_v{version}`` (the tables in
    the module docstring) for humanoids ``robot`` (its joint count sizes ``joint_pos`` and
    ``joint_vel``: 28 on the generated robots, 29 on the G1)."""
    joints = robot_spec(robot).num_actuated
    fixed = tuple((name, joints if size is None else size) for name, size in _FIXED)
    if _check_version(version) == 2:
        fixed = (("gravity", 3), *fixed[1:])
    layout = [*fixed, ("internal_error", 6 * (2 * n_robots - 1)), ("nominal_hands", 6)]
    if version == 2:
        layout.append(("previous_action", ACTION_SIZE))
    structure, start = {}, 0
    for name, size in layout:
        structure[name] = slice(start, start + size)
        start += size
    return structure


def observation_size(n_robots: int, version: int = 1, robot: str = "hrp2_like") -> int:
    """Length of one agent's observation."""
    return max(s.stop for s in observation_structure(n_robots, version, robot).values())


def observation_bounds(
    n_robots: int, version: int = 1, robot: str = "hrp2_like"
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 bounds of one agent's observation."""
    structure = observation_structure(n_robots, version, robot)
    size = observation_size(n_robots, version, robot)
    low = np.full(size, -np.inf, dtype=np.float32)
    high = np.full(size, np.inf, dtype=np.float32)

    def bound(name, lo, hi, rows=slice(None)):
        s = structure[name]
        index = np.arange(s.start, s.stop)[rows]
        low[index], high[index] = lo, hi

    if version == 1:
        bound("imu_quat", -1.0, 1.0)
    else:
        bound("gravity", -1.0, 1.0)
        bound("previous_action", -1.0, 1.0)
    for name in ("zmp_valid", "feet_contact", "gait_phase", "phase_fraction"):
        bound(name, 0.0, 1.0)
    for name in ("segment_remaining", "lift_off", "touch_down"):
        bound(name, 0.0, TIME_CAP)
    bound("joint_pos", -2 * np.pi, 2 * np.pi)
    bound("object_rotation_error", -np.pi, np.pi)
    bound("next_footstep", -np.pi, np.pi, slice(2, 3))
    bound("next_footstep", -1.0, 1.0, slice(3, 4))
    bound("swing_sole", -np.pi, np.pi, slice(2, 3))
    bound("role", -1.0, 1.0, slice(2, 4))
    return low, high


def _label_arms(label: str) -> set[int]:
    """The 0-based arms a label of :func:`~coop_envs.controllers.carry.carry_basis` joins:
    digits name arms (1-based), letters name robots (A: arms 1 and 2, B: 3 and 4, …)."""
    arms: set[int] = set()
    for char in re.sub(r"[()]", "", label):
        if char.isdigit():
            arms.add(int(char) - 1)
        else:
            robot = ord(char.upper()) - ord("A")
            arms.update((2 * robot, 2 * robot + 1))
    return arms


def own_labels(labels: tuple[str, ...], robot: int) -> np.ndarray:
    """The indices of the labels that involve robot ``robot``'s hands, from the most local
    (its own arm pair) to the team's: two humanoids ``("12", "34", "AB")``, robot 1: 34, AB."""
    own = {2 * robot, 2 * robot + 1}
    arms = [_label_arms(label) for label in labels]
    return np.array(
        sorted((k for k in range(len(labels)) if own & arms[k]), key=lambda k: len(arms[k]))
    )


def label_order(labels: tuple[str, ...], robot: int) -> np.ndarray:
    """The order in which robot ``robot`` observes the internal wrenches: its
    :func:`own_labels`, then the others in the basis order. E.g. two humanoids
    ``("12", "34", "AB")``: robot 0 sees 12, AB, 34 and robot 1 sees 34, AB, 12."""
    mine = own_labels(labels, robot).tolist()
    return np.array([*mine, *(k for k in range(len(labels)) if k not in mine)])


@functools.lru_cache(maxsize=64)
def _label_order(labels: tuple[str, ...], robot: int) -> np.ndarray:
    order = label_order(labels, robot)
    order.flags.writeable = False
    return order


def agent_roles(core) -> np.ndarray:
    """(n, 4) each agent's ``role`` from a freshly reset :class:`CarryCore`: its hands'
    mid-point in the object frame (x, y) [m] and cos, sin of its heading there (the planar
    angle of its right sole's x axis relative to the object's)."""
    data, obj = core.data, core.object_body
    rotation = data.xmat[obj].reshape(3, 3)
    hands = data.site_xpos[core.grasp_sites].mean(axis=1)  # (n, 3)
    middle = (hands - data.xpos[obj]) @ rotation  # in {O}
    soles = core.sole_poses()
    heading = soles[:, 0, 2] - math.atan2(rotation[1, 0], rotation[0, 0])
    return np.column_stack([middle[:, :2], np.cos(heading), np.sin(heading)])


def planned_roles(core) -> np.ndarray:
    """(n, 4) each agent's ``role`` in ``carry_v2``, from the grasp plan of a reset
    :class:`CarryCore` (no simulator pose): the mid-point of its planned grasp points on the
    object, in {O} (x, y) [m], and cos, sin of its planned heading relative to the object
    (the scene places the object's axes along {W}'s)."""
    middle = core.grasp_points_planned.mean(axis=1)  # (n, 3) in {O}
    heading = core.headings_planned
    return np.column_stack([middle[:, :2], np.cos(heading), np.sin(heading)])


def gravity_in_imu(quaternions: np.ndarray) -> np.ndarray:
    """(R, 3) the unit direction of gravity in the IMU frame, R_IMUᵀ (0, 0, −1), from the
    IMU orientations ``quaternions`` (R, 4) w-x-y-z in {W} (normalised here): minus the third
    row of the rotation matrix. Yaw does not enter it."""
    q = np.asarray(quaternions, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return -np.column_stack(
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)]
    )


class EgoFrames(NamedTuple):
    """The planned stance soles' frames ``[x, y, ψ]`` of R robots (module docstring)."""

    origin: np.ndarray  # (R, 2) [m]
    yaw: np.ndarray  # (R,) [rad]
    rotation_t: np.ndarray  # (R, 3, 3) {W} → ego

    @classmethod
    def of(cls, soles: np.ndarray) -> EgoFrames:
        """The frames of the planar sole poses ``soles`` (R, 3)."""
        yaw = soles[:, 2].copy()
        c, s = np.cos(yaw), np.sin(yaw)
        rotation_t = np.zeros((len(yaw), 3, 3))
        rotation_t[:, 0, 0], rotation_t[:, 0, 1] = c, s
        rotation_t[:, 1, 0], rotation_t[:, 1, 1] = -s, c
        rotation_t[:, 2, 2] = 1.0
        return cls(soles[:, :2].copy(), yaw, rotation_t)

    def points(self, xy: np.ndarray) -> np.ndarray:
        """(R, …, m, 2) ground points in {W} → each robot's ego frame, one (m, 2) product per
        robot and middle index (the middle axes, if any, broadcast)."""
        origin = self.origin.reshape(len(self.origin), *(1,) * (xy.ndim - 2), 2)
        return _turn(xy - origin, self.rotation_t[:, :2, :2])

    def vectors(self, v: np.ndarray) -> np.ndarray:
        """(R, …, m, 3) vectors in {W} → ego axes, one (m, 3) product per robot and middle
        index."""
        return _turn(v, self.rotation_t)


def _turn(v: np.ndarray, rotation_t: np.ndarray) -> np.ndarray:
    """``v @ rotation_tᵀ`` per robot: v (R, …, m, d), rotation_t (R, d, d) broadcast over the
    middle axes; each (m, d) block one product, as the per-robot code of one block does it
    (another grouping of the rows changes BLAS's rounding)."""
    rotation = rotation_t.transpose(0, 2, 1)
    return v @ rotation.reshape(len(rotation), *(1,) * (v.ndim - 3), *rotation.shape[1:])


def timing_features(timing) -> np.ndarray:
    """(6,) a :class:`~coop_envs.walking.gait.GaitTiming` as the observation and the state hold
    it: phase fraction, segment remaining, lift-off (right, left), touch-down (right, left),
    times capped at :data:`TIME_CAP`; ``timing`` None (no gait yet): 0, 0 and the caps."""
    if timing is None:
        return np.array([0.0, 0.0, TIME_CAP, TIME_CAP, TIME_CAP, TIME_CAP])
    times = np.minimum([timing.segment_remaining, *timing.lift_off, *timing.touch_down], TIME_CAP)
    return np.array([timing.phase_fraction, *times])


def footstep_features(step) -> np.ndarray:
    """(4,) a :class:`~coop_envs.walking.footsteps.Footstep`: x, y, ψ in {W}, then +1 for the
    right foot, −1 for the left."""
    return np.array([step.x, step.y, step.yaw, 1.0 if step.foot == Foot.RIGHT else -1.0])


def ego_soles(core) -> np.ndarray:
    """(n, 3) each robot's ego frame ``[x, y, ψ]`` in {W}: its planned stance sole (module
    docstring); before the controller's first step the right sole as the simulator has it
    (``carry_v1``) or as the controller's plan has it (``carry_v2``)."""
    record = core.record
    if record is None or record.unstable is not None:
        if record is None:
            if core.config.version >= 2:
                return np.stack([w.initial_feet[0] for w in core.team.walkers])
            return core.sole_poses()[:, 0].copy()
        return np.zeros((core.n, 3))
    return np.stack([w.feet_planned[int(w.stance_foot)] for w in record.diagnostics.walking])


def observe(core, roles: np.ndarray, previous_actions: np.ndarray | None = None) -> np.ndarray:
    """(n, size) float32 observations of every agent from a reset or stepped :class:`CarryCore`
    (``roles``: :func:`agent_roles` of its reset, :func:`planned_roles` in ``carry_v2``); with
    ``core`` a sequence of k cores of one configuration and ``roles`` (k, n, 4): their
    (k, n, size) observations, every robot of every team in one array pass
    (:func:`observe_teams`). ``previous_actions`` (n, 22), or (k, n, 22) with k cores: the
    agents' previous clipped actions, which ``carry_v2`` observes (None: zeros); ``carry_v1``
    takes none.

    Right after a reset (no controller step yet) the controller-derived entries are the
    initial ones: double support, stance on the right sole, nothing planned, no ZMP measured,
    the CoM and the hands where the grasp plan put them (an environment steps the controller
    through ``settle_time`` before its first observation, so only ``settle_time=0`` shows
    this). Non-finite entries (only after the physics went unstable,
    which ends the episode) are 0.
    """
    if isinstance(core, Sequence):
        return observe_teams(core, roles, previous_actions)
    if previous_actions is not None:
        previous_actions = np.asarray(previous_actions)[None]
    return observe_teams([core], np.asarray(roles)[None], previous_actions)[0]


class TeamView(NamedTuple):
    """What one team's observation takes from its core, controller and plan (per robot rows
    stacked: n rows)."""

    feet: np.ndarray  # (n, 2, 3) planned soles [x, y, ψ]
    stance: np.ndarray  # (n,) int, the planned stance foot
    phase: np.ndarray  # (n,) int, SupportPhase
    in_contact: np.ndarray  # (n, 2) bool
    com: np.ndarray  # (n, 3) estimated [m]
    com_velocity: np.ndarray  # (n, 3) [m/s]
    zmp: np.ndarray  # (n, 2) measured [m], NaN without a valid ZMP
    timing: np.ndarray  # (n, 6) timing_features
    next_footstep: np.ndarray  # (n, 4) footstep_features, NaN when none is planned
    com_ahead: np.ndarray  # (n, len(PREVIEW_TIMES), 2) [m]
    zmp_ahead: np.ndarray  # (n, len(PREVIEW_TIMES), 2) [m]
    position_error: np.ndarray  # (3,) object position estimate − r_O^des [m]
    rotation_error: np.ndarray  # (3,) log(R_O,desᵀ R_O) in {W} [rad]
    internal_error: np.ndarray  # (6(p−1),) F^I − F^I,des as the controller measures it (v2:
    # against the task's F^I,des)
    nominal_hands: np.ndarray  # (n, 2, 3) analytic hand reference − measured [m]


def team_view(core) -> TeamView:
    """The :class:`TeamView` of a reset or stepped, stable :class:`CarryCore` (:func:`observe`
    says what a reset core shows; the module docstring what ``carry_v2`` changes)."""
    n = core.n
    team = core.team
    t = core.time
    record = core.record
    honest = core.config.version >= 2
    ahead = _preview_samples(core.config.control_period)
    if record is None:
        diagnostics = None
        internal_error = np.zeros(core.n_internal)
        if honest:
            soles0 = np.stack([w.initial_feet for w in team.walkers])
            hand_positions, hand_rotations = team.hand_positions0, team.hand_rotations0
            hands_reference = team.law.hand_references[0]
            coms0 = _initial_coms(core)
        else:
            soles0 = core.sole_poses()
            hand_positions = core.data.site_xpos[core.grasp_sites].reshape(-1, 3)
            hand_rotations = core.data.site_xmat[core.grasp_sites].reshape(-1, 3, 3)
            hands_reference = hand_positions
            coms0 = core.com
    else:
        diagnostics = record.diagnostics
        hand_positions = diagnostics.hand_positions_measured
        hand_rotations = diagnostics.hand_rotations_measured
        hands_reference = diagnostics.hand_positions_reference
        if honest:  # against the task's setpoint, not the one the residual shifted
            internal_error = diagnostics.wrench_internal - core.internal_desired
        else:
            internal_error = diagnostics.internal_error
    object_position, object_rotation = team.law.object_pose(hand_positions, hand_rotations)
    rotation_reference = team.object_rotation_reference(t)
    rows = []
    for i in range(n):
        if diagnostics is None:
            feet, stance, phase = soles0[i], Foot.RIGHT, SupportPhase.DOUBLE
            in_contact = np.ones(2, dtype=bool)
            com, com_velocity, zmp = coms0[i], np.zeros(3), _NO_ZMP
        else:
            walking = diagnostics.walking[i]
            feet, stance, phase = walking.feet_planned, walking.stance_foot, walking.phase
            in_contact = walking.feet_in_contact
            com, com_velocity = walking.com_estimated, walking.com_velocity_estimated
            zmp = walking.zmp_measured
        gait = team.walkers[i].gait
        timing = None if gait is None else gait.timing()
        step = _NO_FOOTSTEP
        if gait is not None:
            if timing.next_footstep is not None:
                step = footstep_features(timing.next_footstep)
            com_ahead, zmp_ahead = gait.planned_ahead(ahead)
        else:
            com_ahead = np.repeat(com[None, :2], len(ahead), axis=0)
            zmp_ahead = np.repeat(0.5 * (feet[0, :2] + feet[1, :2])[None], len(ahead), axis=0)
        rows.append(
            (
                feet,
                int(stance),
                int(phase),
                in_contact,
                com,
                com_velocity,
                zmp,
                timing_features(timing),
                step,
                com_ahead,
                zmp_ahead,
            )
        )
    columns = [np.array(column) for column in zip(*rows, strict=True)]
    return TeamView(
        *columns,
        object_position - team.object_reference(t),
        rotation_reference @ so3_log(rotation_reference.T @ object_rotation),  # {W}
        internal_error,
        (hands_reference - hand_positions).reshape(n, 2, 3),
    )


def _initial_coms(core) -> np.ndarray:
    """(n, 3) each robot's CoM before the controller's first period, as that period computes
    it (:meth:`~coop_envs.controllers.walking.WalkingController._start`): the forward
    kinematics of the encoders and the IMU (the controller's view of the sensors,
    ``core.reading``), anchored half on each planned sole. It runs on copies of the
    estimators, so the controller's own state is untouched."""
    estimators = []
    for walker in core.team.walkers:
        estimator = copy.copy(walker.estimator)
        estimator.data = estimator.model.createData()
        estimators.append(estimator)
    reading = core.reading
    answers = measure_kinematics(
        [
            KinematicsRequest(
                e,
                reading.joint_pos[i],
                reading.joint_vel[i],
                reading.imu_quat[i],
                reading.imu_gyro[i],
            )
            for i, e in enumerate(estimators)
        ]
    )
    kinematics = answers[0].batch
    feet = np.stack([w.initial_feet for w in core.team.walkers])
    return anchored(kinematics, np.full((core.n, 2), 0.5), feet).com


_NO_ZMP = np.full(2, np.nan)
_NO_FOOTSTEP = np.full(4, np.nan)


@functools.lru_cache(maxsize=16)
def _preview_samples(period: float) -> tuple[int, ...]:
    """The periods ahead at which the previews sample the plan (:data:`PREVIEW_TIMES`)."""
    return tuple(max(1, round(tau / period)) for tau in PREVIEW_TIMES)


@functools.lru_cache(maxsize=16)
def _layout(n_robots: int, version: int, robot: str) -> tuple[dict[str, slice], int]:
    return (
        observation_structure(n_robots, version, robot),
        observation_size(n_robots, version, robot),
    )


def observe_teams(cores, roles, previous_actions=None) -> np.ndarray:
    """(k, n, size) float32 observations of k cores of one configuration (``roles`` (k, n, 4),
    ``previous_actions`` (k, n, 22) or None, :func:`observe`), as :func:`observe` of each, bit
    for bit: each team's :func:`team_view` (its controller's and plan's values, a Python pass
    per robot), then the ego frames of all R = k·n robots, every vector turned by one product
    per robot, the ZMP margins to the planned soles (:func:`~coop_envs.metrics.zmp_margins`)
    and the columns written for all rows at once."""
    cores = list(cores)
    k, n = len(cores), cores[0].n
    version = cores[0].config.version
    structure, size = _layout(n, version, cores[0].config.robot)
    out = np.zeros((k, n, size))
    live = [q for q, core in enumerate(cores) if core.record is None or not core.record.unstable]
    if live:
        teams = [cores[q] for q in live]
        views = [team_view(core) for core in teams]
        out[live] = _observation_rows(teams, views, np.asarray(roles)[live], structure, size)
    if version >= 2 and previous_actions is not None:
        previous = np.asarray(previous_actions, dtype=float)
        if previous.shape != (k, n, ACTION_SIZE):
            raise ValueError(
                f"previous_actions must have shape {(k, n, ACTION_SIZE)} (teams, robots, "
                f"action), got {previous.shape}"
            )
        out[:, :, structure["previous_action"]] = previous
    elif version == 1 and previous_actions is not None:
        raise ValueError("carry_v1 does not observe the previous action: pass None")
    return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)


def _stack(views, field: str) -> np.ndarray:
    """The per-robot field of every view stacked over robots: (R, …)."""
    if len(views) == 1:
        return getattr(views[0], field)
    values = np.stack([getattr(view, field) for view in views])
    return values.reshape(-1, *values.shape[2:])


def _observation_rows(teams, views, roles, structure, size) -> np.ndarray:
    """(k, n, size) float64 observation rows of stable teams from their views. Entries that
    stay 0 (no valid ZMP, no footstep planned) are written NaN here: :func:`observe_teams`
    turns them into 0."""
    k, n = len(teams), teams[0].n
    R = k * n
    rows = np.arange(R)
    out = np.zeros((R, size))

    def put(name: str, values, where=slice(None)) -> None:
        out[where, structure[name]] = values

    reading = [core.reading for core in teams]
    imu = ("imu_quat", "imu_gyro", "joint_pos", "joint_vel")
    if "gravity" in structure:  # carry_v2: no world yaw from the IMU
        put("gravity", gravity_in_imu(np.concatenate([r.imu_quat for r in reading])))
        imu = imu[1:]
    for name in imu:
        put(name, np.concatenate([getattr(r, name) for r in reading]))
    put("hand_wrench", np.stack([r.hand_wrench for r in reading]).reshape(R, 12))
    feet = _stack(views, "feet")  # (R, 2, 3)
    stance = _stack(views, "stance")
    ego = EgoFrames.of(feet[rows, stance])
    in_contact = _stack(views, "in_contact")
    put("feet_contact", in_contact)
    zmp, com, step = _stack(views, "zmp"), _stack(views, "com"), _stack(views, "next_footstep")
    swing = feet[rows, 1 - stance]
    # the ground points, one (1, 2) product each: ZMP, CoM, swing sole, next footstep
    ground = ego.points(np.stack([zmp, com[:, :2], swing[:, :2], step[:, :2]], axis=1)[:, :, None])
    yaws = wrap_angle(np.column_stack([swing[:, 2], step[:, 2]]) - ego.yaw[:, None])
    put("zmp", ground[:, 0, 0])
    valid = np.all(np.isfinite(zmp), axis=1)
    put("zmp_valid", valid[:, None])
    put("zmp_margin", _planned_margins(teams, zmp, feet, in_contact, valid)[:, None])
    put("com", np.column_stack([ground[:, 1, 0], com[:, 2]]))
    out[rows, structure["gait_phase"].start + _stack(views, "phase")] = 1.0
    put("swing_sole", np.column_stack([ground[:, 2, 0], yaws[:, 0]]))
    put("next_footstep", np.column_stack([ground[:, 3, 0], yaws[:, 1], step[:, 3]]))
    timing = slice(structure["phase_fraction"].start, structure["touch_down"].stop)
    out[:, timing] = _stack(views, "timing")
    ahead = np.stack([_stack(views, "com_ahead"), _stack(views, "zmp_ahead")], axis=1)
    ahead = ego.points(ahead).reshape(R, 2, -1)  # one (4, 2) product per preview
    put("com_preview", ahead[:, 0])
    put("zmp_preview", ahead[:, 1])
    put("role", roles.reshape(R, 4))
    # the vectors, one (1, 3) product each: CoM velocity, object position and rotation error
    team = np.stack([np.stack([v.position_error, v.rotation_error]) for v in views])  # (k, 2, 3)
    vectors = np.concatenate([_stack(views, "com_velocity")[:, None], np.repeat(team, n, 0)], 1)
    vectors = ego.vectors(vectors[:, :, None])[:, :, 0]
    put("com_velocity", vectors[:, 0])
    put("object_position_error", vectors[:, 1])
    put("object_rotation_error", vectors[:, 2])
    # the wrench pairs, one (2, 3) product each: the internal errors, the hands' offsets
    orders = np.stack([_label_order(teams[0].team.basis.labels, i) for i in range(n)])  # (n, L)
    internal = np.stack([v.internal_error for v in views]).reshape(k, -1, 2, 3)
    wrenches = internal[np.arange(k)[:, None, None], orders[None]].reshape(R, -1, 2, 3)
    hands = _stack(views, "nominal_hands")[:, None]  # (R, 1, 2, 3)
    turned = ego.vectors(np.concatenate([wrenches, hands], axis=1))
    put("internal_error", turned[:, :-1].reshape(R, -1))
    put("nominal_hands", turned[:, -1].reshape(R, -1))
    return out.reshape(k, n, size)


def _planned_margins(teams, zmp, feet, in_contact, valid) -> np.ndarray:
    """(R,) each robot's ZMP margin to its planned soles' support polygon where ``valid``,
    NaN elsewhere (:func:`~coop_envs.metrics.zmp_margins`, one call per sole geometry)."""
    n = teams[0].n
    margins = np.full(len(zmp), np.nan)
    rows = np.flatnonzero(valid)
    soles = [teams[r // n].team.walkers[r % n].sole for r in rows.tolist()]
    for sole in dict.fromkeys(soles):  # one robot model: one sole
        group = rows[[j for j, other in enumerate(soles) if other == sole]]
        margins[group] = zmp_margins(zmp[group], feet[group], in_contact[group], sole)
    return margins
