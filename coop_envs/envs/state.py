"""The team's state for centralised critics (``state()`` of ``carry_v1`` and ``carry_v2``):
layout and assembly.

One vector per team: the physics, the task's hidden draws, the privileged quantities the
agents' observations leave out (ground truth), and the analytic controller's own state, the
variables it carries from one control period to the next.

**What it is not.** It is a critic's input, not a Markov state: the exact copy of everything
the episode's future depends on is :meth:`~coop_envs.envs.core.CarryCore.snapshot` (and
:meth:`~coop_envs.envs.batch.CarryBatch.snapshot` for the batch's memory), which restores it
bit for bit. ``carry_v1``'s vector is float32 (≈ 7 significant digits: qpos to ≈ 0.1 µm at
1 m), holds only the push acting now, not its schedule, and lacks the batch's footstep
accumulators, the reward's rate memory and the plan past the next footstep. ``carry_v2``
adds those (below) and is float64. Neither holds: the footstep planner's and the pattern
generator's internal buffers beyond the footsteps listed (the ZMP reference over the preview
window follows from the plan, but is not listed), the plan past :data:`PLAN_STEPS` footsteps
after the next, the estimators' Pinocchio data and the filter states other than the CoM
velocity and the F/T low-pass, MuJoCo's solver warm start (``qacc_warmstart``) and contact
state, the sensor faults' process (biases, drifts, latency buffer, its random generator), or
the team's random generator. Ground truth and plan of the world {W}; units SI.

Layout (:func:`state_structure`; {W} the world frame; p = 2n hands, L = p − 1 labels):

============================  ===========  ==============================================
name                          size         meaning
============================  ===========  ==============================================
``qpos``, ``qvel``            nq, nv       MuJoCo's generalised positions and velocities
``object_reference``          3            r_O^des(t) [m]
``time``                      1            since the reset [s]
``object_mass``               1            the real (randomised) mass [kg]
``push``                      3            the push acting on the object now [N]
``object_error``              12           true position, rotation (log), velocity and
                                           angular-velocity errors of the object, {W}
``internal_error_true``       6L           F^I − F^I,des from the true poses (the metric)
``hand_references``           6p           the law's reference grasp frames: positions [m]
                                           and rotation vectors [rad], {W}
``object_correction``         6            the law's correction c of the desired pose
``filtered_wrenches``         6p           the F/T low-pass's state (0 when off)
``previous_residual``         22n          the residual of the last decision, physical units
``robot_<i>/soles``           6            true right, left sole poses ``[x, y, ψ]``, {W}
``robot_<i>/zmp_margin``      2            true ZMP margin [m] and its validity flag
``robot_<i>/q_reference``     35           the whole-body IK's reference configuration
``robot_<i>/ankle_offsets``   4            foot damping offsets, right, left; pitch, roll
``robot_<i>/preview``         8            the preview controller's CoM state (c, ċ, c̈ ×
                                           x, y) and its integral Σe (x, y)
``robot_<i>/gait_timing``     6            phase fraction, segment remaining, lift-off and
                                           touch-down times per foot (capped as in the
                                           observation)
``robot_<i>/next_footstep``   4            x, y, ψ in {W}, +1 right / −1 left (0: none)
``robot_<i>/feet_planned``    6            the planned sole poses, {W}
``robot_<i>/com_velocity``    3            the controller's filtered CoM velocity estimate
``robot_<i>/leg_corrections`` 12           the swing levelling's leg-joint corrections,
                                           right then left leg [rad]
============================  ===========  ==============================================

``carry_v2`` appends (team, then per robot):

============================  ===========  ==============================================
``push_schedule``             5            the push's start time and duration [s] and its
                                           force in {W} [N] (all drawn at the reset)
``rate_memory``               L + 1        the previous step's last ‖f^I − f^I,des‖ per
                                           label [N] (the rate term's memory), then 1
                                           when it exists (0 right after a reset)
``previous_action``           22n          the last decision's clipped unit actions
``robot_<i>/footstep_sum``    3            the footstep residuals summed since the robot's
                                           last plan [m, m, rad]
``robot_<i>/footstep_count``  1            decisions in that sum
``robot_<i>/plan``            4·PLAN_STEPS the footsteps planned after the next one (x, y,
                                           ψ in {W}, ±1 foot; 0: none), committed first
============================  ===========  ==============================================

and with ``internal_spike_mode="episode_max"``, last:

============================  ===========  ==============================================
``spike_maximum``             L            each label's largest ‖f^I − f^I,des‖ in the
                                           episode so far [N] (the spike term's memory)
============================  ===========  ==============================================

Non-finite entries are 0.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from coop_envs.envs.config import ACTION_SIZE
from coop_envs.envs.observations import footstep_features, timing_features
from coop_envs.spatial import so3_log, so3_log_many

__all__ = [
    "PLAN_STEPS",
    "StateExtras",
    "holds_spike_memory",
    "state_size",
    "state_structure",
    "team_state",
]

PLAN_STEPS = 4
"""The footsteps after the next one that ``carry_v2``'s state lists (the planner looks
``CarryConfig.planner_steps`` ahead; 4 covers ≈ 3 s of walking)."""


class StateExtras(NamedTuple):
    """The batch's per-team memory that ``carry_v2``'s state adds
    (:class:`~coop_envs.envs.batch.CarryBatch`)."""

    footstep_sum: np.ndarray  # (n, 3) footstep residuals since each robot's last plan
    footstep_count: np.ndarray  # (n,) decisions in that sum
    force_error_last: np.ndarray | None  # (L,) the rate term's memory [N], None: none yet
    last_action: np.ndarray  # (n, 22) clipped unit actions
    force_error_max: np.ndarray | None = None  # (L,) the running maximum of the spike term
    # (internal_spike_mode "episode_max"; None: that mode is off)


_ROBOT = (
    ("soles", 6),
    ("zmp_margin", 2),
    ("q_reference", 35),
    ("ankle_offsets", 4),
    ("preview", 8),
    ("gait_timing", 6),
    ("next_footstep", 4),
    ("feet_planned", 6),
    ("com_velocity", 3),
    ("leg_corrections", 12),
)


def holds_spike_memory(config) -> bool:
    """Whether a team's state under ``config`` (an ``EnvConfig``) ends with the spike term's
    running maximum (``spike_maximum``): ``carry_v2`` with ``internal_spike_mode``
    ``"episode_max"``."""
    return config.version >= 2 and config.internal_spike_mode == "episode_max"


def state_structure(
    n_robots: int, nq: int, nv: int, version: int = 1, spike_memory: bool = False
) -> dict[str, slice]:
    """Name → slice of the team's state vector of ``carry_v{version}`` (the tables in the
    module docstring); ``spike_memory``: ``carry_v2`` with ``internal_spike_mode``
    ``"episode_max"``, whose state ends with the spike term's running maximum."""
    if version not in (1, 2) or isinstance(version, bool):
        raise ValueError(f"version must be 1 (carry_v1) or 2 (carry_v2), got {version!r}")
    if spike_memory and version != 2:
        raise ValueError("only carry_v2's state holds the spike term's memory (version 2)")
    p = 2 * n_robots
    layout = [
        ("qpos", nq),
        ("qvel", nv),
        ("object_reference", 3),
        ("time", 1),
        ("object_mass", 1),
        ("push", 3),
        ("object_error", 12),
        ("internal_error_true", 6 * (p - 1)),
        ("hand_references", 6 * p),
        ("object_correction", 6),
        ("filtered_wrenches", 6 * p),
        ("previous_residual", ACTION_SIZE * n_robots),
    ]
    for i in range(n_robots):
        layout += [(f"robot_{i}/{name}", size) for name, size in _ROBOT]
    if version == 2:
        layout += [
            ("push_schedule", 5),
            ("rate_memory", p),
            ("previous_action", ACTION_SIZE * n_robots),
        ]
        for i in range(n_robots):
            layout += [
                (f"robot_{i}/footstep_sum", 3),
                (f"robot_{i}/footstep_count", 1),
                (f"robot_{i}/plan", 4 * PLAN_STEPS),
            ]
        if spike_memory:
            layout.append(("spike_maximum", p - 1))
    structure, start = {}, 0
    for name, size in layout:
        structure[name] = slice(start, start + size)
        start += size
    return structure


def state_size(
    n_robots: int, nq: int, nv: int, version: int = 1, spike_memory: bool = False
) -> int:
    """Length of the team's state vector (:func:`state_structure`'s arguments)."""
    return max(s.stop for s in state_structure(n_robots, nq, nv, version, spike_memory).values())


def team_state(
    core, previous_residual: np.ndarray, extras: StateExtras | None = None
) -> np.ndarray:
    """The (size,) state of a reset or stepped :class:`CarryCore`; ``previous_residual``
    (n, 22) is the last decision's residual in physical units. ``carry_v1`` (``extras``
    None): float32; ``carry_v2`` (``core.config.version == 2``, ``extras`` required): float64
    with the entries it appends."""
    n, data = core.n, core.data
    version = core.config.version
    if (version >= 2) != (extras is not None):
        raise ValueError(
            "carry_v2's state needs the batch's StateExtras and carry_v1's takes none; got "
            f"version {version} with extras {'given' if extras is not None else 'None'}"
        )
    spike_memory = holds_spike_memory(core.config)
    if spike_memory and extras.force_error_max is None:
        raise ValueError(
            'internal_spike_mode "episode_max": the state needs StateExtras.force_error_max'
        )
    structure = state_structure(n, core.nq, core.nv, version, spike_memory)
    out = np.zeros(max(s.stop for s in structure.values()))

    def put(name, value):
        out[structure[name]] = np.ravel(value)

    t = core.time
    team = core.team
    put("qpos", data.qpos)
    put("qvel", data.qvel)
    put("object_reference", team.object_reference(t))
    put("time", t)
    put("object_mass", core.nominal_mass * core.perturbation.mass_factor)
    last_start = t - core.config.control_period
    put("push", core.push if t > 0 and core.push_on(last_start) else np.zeros(3))
    obj = core.object_body
    rotation = data.xmat[obj].reshape(3, 3)
    rotation_reference = team.object_rotation_reference(t)
    velocity, angular = core.object_velocity()
    velocity_reference = team.object_velocity(t)
    put(
        "object_error",
        [
            *(data.xpos[obj] - team.object_reference(t)),
            *(rotation_reference @ so3_log(rotation_reference.T @ rotation)),
            *(velocity - velocity_reference),
            *angular,
        ],
    )
    record = core.record
    if record is not None:
        put("internal_error_true", record.internal_error)
    positions, rotations = team.law.hand_references
    put("hand_references", np.concatenate([positions, so3_log_many(rotations)], axis=1))
    put("object_correction", team.law.object_correction)
    filtered = team.law.filtered_wrenches
    if filtered is not None:
        put("filtered_wrenches", filtered)
    put("previous_residual", previous_residual)
    soles = core.sole_poses() if record is None else record.soles
    for i, walker in enumerate(team.walkers):
        key = f"robot_{i}/"
        put(key + "soles", soles[i])
        if record is not None and math.isfinite(record.margins[i]):
            put(key + "zmp_margin", [record.margins[i], 1.0])
        put(key + "q_reference", walker.reference_configuration)
        put(key + "leg_corrections", walker.leg_corrections)
        gait = walker.gait
        if record is not None:
            walking = record.diagnostics.walking[i]
            put(key + "ankle_offsets", walking.ankle_offsets)
            put(key + "feet_planned", walking.feet_planned)
            put(key + "com_velocity", walking.com_velocity_estimated)
        else:
            put(key + "feet_planned", soles[i])
        timing = None if gait is None else gait.timing()
        put(key + "gait_timing", timing_features(timing))
        if gait is None:
            continue
        put(key + "preview", [*gait.preview.state.ravel(), *gait.preview.error_sum])
        if timing.next_footstep is not None:
            put(key + "next_footstep", footstep_features(timing.next_footstep))
    if extras is not None:
        _put_extras(core, extras, put)
        return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0)
    return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)


def _put_extras(core, extras: StateExtras, put) -> None:
    """``carry_v2``'s entries (module docstring) through ``put(name, value)``."""
    cfg = core.config
    put(
        "push_schedule",
        [core.perturbation.push_time, cfg.push_duration, *core.push],
    )
    if extras.force_error_last is not None:
        put("rate_memory", [*extras.force_error_last, 1.0])
    put("previous_action", extras.last_action)
    if holds_spike_memory(cfg):
        put("spike_maximum", extras.force_error_max)
    for i, walker in enumerate(core.team.walkers):
        key = f"robot_{i}/"
        put(key + "footstep_sum", extras.footstep_sum[i])
        put(key + "footstep_count", extras.footstep_count[i])
        gait = walker.gait
        if gait is None:
            continue
        steps = [*gait.committed_footsteps, *gait.pending_footsteps]
        if steps and steps[0] is gait.timing().next_footstep:  # listed as next_footstep
            steps = steps[1:]
        steps = steps[:PLAN_STEPS]
        plan = np.zeros((PLAN_STEPS, 4))
        for k, step in enumerate(steps):
            plan[k] = footstep_features(step)
        put(key + "plan", plan)
