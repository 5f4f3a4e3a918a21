"""Per-agent observations of ``carry_v1``: layout, bounds and assembly.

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

Times to events are capped at :data:`TIME_CAP` (also when no such event is planned). Bounds
are finite where the quantity is physically bounded (unit quaternion, flags, one-hots,
fractions, the capped times, joint angles within ±2π, rotation errors and yaws within ±π) and
infinite elsewhere.
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np

from coop_envs.robot import constants as C
from coop_envs.spatial import so3_log
from coop_envs.walking.footsteps import Foot, SupportPhase, wrap_angle
from coop_envs.walking.support import zmp_margin

__all__ = [
    "PREVIEW_TIMES",
    "TIME_CAP",
    "agent_roles",
    "ego_soles",
    "footstep_features",
    "label_order",
    "observation_bounds",
    "observation_size",
    "observation_structure",
    "observe",
    "own_labels",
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
    ("joint_pos", C.NUM_ACTUATED),
    ("joint_vel", C.NUM_ACTUATED),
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


def observation_structure(n_robots: int) -> dict[str, slice]:
    """Name → slice of one agent's observation vector (the table in the module docstring)."""
    layout = [*_FIXED, ("internal_error", 6 * (2 * n_robots - 1)), ("nominal_hands", 6)]
    structure, start = {}, 0
    for name, size in layout:
        structure[name] = slice(start, start + size)
        start += size
    return structure


def observation_size(n_robots: int) -> int:
    """Length of one agent's observation."""
    return max(s.stop for s in observation_structure(n_robots).values())


def observation_bounds(n_robots: int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 bounds of one agent's observation."""
    structure = observation_structure(n_robots)
    size = observation_size(n_robots)
    low = np.full(size, -np.inf, dtype=np.float32)
    high = np.full(size, np.inf, dtype=np.float32)

    def bound(name, lo, hi, rows=slice(None)):
        s = structure[name]
        index = np.arange(s.start, s.stop)[rows]
        low[index], high[index] = lo, hi

    bound("imu_quat", -1.0, 1.0)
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


class _Ego:
    """The planned stance sole's frame ``[x, y, ψ]`` (module docstring)."""

    def __init__(self, sole: np.ndarray) -> None:
        self.origin = sole[:2]
        self.yaw = float(sole[2])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        self.rotation_t = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # {W} → ego

    def points(self, xy: np.ndarray) -> np.ndarray:
        """(…, 2) ground points in {W} → ego."""
        return (xy - self.origin) @ self.rotation_t[:2, :2].T

    def vectors(self, v: np.ndarray) -> np.ndarray:
        """(…, 3) vectors in {W} → ego axes."""
        return v @ self.rotation_t.T

    def pose(self, pose: np.ndarray) -> np.ndarray:
        """A planar pose ``[x, y, ψ]`` in {W} → ego, yaw wrapped to [−π, π)."""
        return np.array([*self.points(pose[:2]), wrap_angle(pose[2] - self.yaw)])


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
    docstring), the right sole as the simulator has it before the controller's first step."""
    record = core.record
    if record is None or record.unstable is not None:
        if record is None:
            return core.sole_poses()[:, 0].copy()
        return np.zeros((core.n, 3))
    return np.stack([w.feet_planned[int(w.stance_foot)] for w in record.diagnostics.walking])


def observe(core, roles: np.ndarray) -> np.ndarray:
    """(n, size) float32 observations of every agent from a reset or stepped :class:`CarryCore`
    (``roles``: :func:`agent_roles` of its reset).

    Right after a reset (no controller step yet) the controller-derived entries are the
    initial ones: double support, stance on the right sole, nothing planned, no ZMP measured,
    the CoM and the hands where the grasp plan put them (an environment steps the controller
    through ``settle_time`` before its first observation, so only ``settle_time=0`` shows
    this). Non-finite entries (only after the physics went unstable,
    which ends the episode) are 0.
    """
    n = core.n
    structure = observation_structure(n)
    out = np.zeros((n, observation_size(n)))
    record = core.record
    if record is not None and record.unstable:
        return out.astype(np.float32)
    reading = core.reading
    team = core.team
    t = core.time
    orders = [_label_order(team.basis.labels, i) for i in range(n)]
    timing_rows = slice(structure["phase_fraction"].start, structure["touch_down"].stop)
    ahead = np.array([max(1, round(tau / core.config.control_period)) for tau in PREVIEW_TIMES])
    if record is None:
        diagnostics = None
        soles0 = core.sole_poses()
        hand_positions = core.data.site_xpos[core.grasp_sites].reshape(-1, 3)
        hand_rotations = core.data.site_xmat[core.grasp_sites].reshape(-1, 3, 3)
        hands_reference = hand_positions
        internal_error = np.zeros(core.n_internal)
    else:
        diagnostics = record.diagnostics
        hand_positions = diagnostics.hand_positions_measured
        hand_rotations = diagnostics.hand_rotations_measured
        hands_reference = diagnostics.hand_positions_reference
        internal_error = diagnostics.internal_error
    object_position, object_rotation = team.law.object_pose(hand_positions, hand_rotations)
    position_error = object_position - team.object_reference(t)
    rotation_reference = team.object_rotation_reference(t)
    rotation_error = rotation_reference @ so3_log(rotation_reference.T @ object_rotation)  # {W}
    nominal_hands = (hands_reference - hand_positions).reshape(n, 2, 3)
    for i in range(n):
        row = out[i]
        walker = team.walkers[i]
        if diagnostics is None:
            walking = None
            feet = soles0[i]
            stance_foot = Foot.RIGHT
            phase = SupportPhase.DOUBLE
            in_contact = np.ones(2, dtype=bool)
            com = core.com[i]
            com_velocity = np.zeros(3)
        else:
            walking = diagnostics.walking[i]
            feet = walking.feet_planned
            stance_foot = walking.stance_foot
            phase = walking.phase
            in_contact = walking.feet_in_contact
            com = walking.com_estimated
            com_velocity = walking.com_velocity_estimated
        stance = int(stance_foot)
        ego = _Ego(feet[stance])
        row[structure["imu_quat"]] = reading.imu_quat[i]
        row[structure["imu_gyro"]] = reading.imu_gyro[i]
        row[structure["joint_pos"]] = reading.joint_pos[i]
        row[structure["joint_vel"]] = reading.joint_vel[i]
        row[structure["hand_wrench"]] = reading.hand_wrench[i].ravel()
        row[structure["feet_contact"]] = in_contact
        if walking is not None and np.all(np.isfinite(walking.zmp_measured)):
            row[structure["zmp"]] = ego.points(walking.zmp_measured)
            row[structure["zmp_valid"]] = 1.0
            row[structure["zmp_margin"]] = zmp_margin(
                walking.zmp_measured, feet, in_contact, walker.sole
            )
        row[structure["com"]] = [*ego.points(com[:2]), com[2]]
        row[structure["com_velocity"]] = ego.vectors(com_velocity)
        row[structure["gait_phase"].start + int(phase)] = 1.0
        row[structure["swing_sole"]] = ego.pose(feet[1 - stance])
        gait = walker.gait
        timing = None if gait is None else gait.timing()
        row[timing_rows] = timing_features(timing)
        if gait is not None:
            if timing.next_footstep is not None:
                step = footstep_features(timing.next_footstep)
                row[structure["next_footstep"]] = [*ego.pose(step[:3]), step[3]]
            com_ahead, zmp_ahead = gait.planned_ahead(ahead)
        else:
            com_ahead = np.repeat(com[None, :2], len(ahead), axis=0)
            zmp_ahead = np.repeat(0.5 * (feet[0, :2] + feet[1, :2])[None], len(ahead), axis=0)
        row[structure["com_preview"]] = ego.points(com_ahead).ravel()
        row[structure["zmp_preview"]] = ego.points(zmp_ahead).ravel()
        row[structure["role"]] = roles[i]
        row[structure["object_position_error"]] = ego.vectors(position_error)
        row[structure["object_rotation_error"]] = ego.vectors(rotation_error)
        wrenches = internal_error.reshape(-1, 2, 3)[orders[i]]
        row[structure["internal_error"]] = ego.vectors(wrenches).ravel()
        row[structure["nominal_hands"]] = ego.vectors(nominal_hands[i]).ravel()
    return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)
