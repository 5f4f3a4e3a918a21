"""B independent carrying teams stepped together: the one implementation of a decision step.

:class:`CarryBatch` holds B :class:`~coop_envs.envs.core.CarryCore` teams of one
:class:`~coop_envs.envs.config.EnvConfig` and runs the decision step of every team at once, as
arrays with a leading team axis (docs/design.md, "A batch of teams"). Every front end is a view
of it: the PettingZoo ``carry_v1`` and the Gymnasium ``CoopCarry-v1`` environments are a batch
of one, ``gymnasium.make_vec`` (:class:`~coop_envs.envs.vector_env.CoopCarryVectorEnv`) and the
SB3 adapter of ``training/`` hold B teams.

Within one control period every team's controller runs phase by phase, each phase of all
teams solved in one call (docs/design.md, "Phases"); then the physics of all teams in compiled
code (:func:`~coop_envs.envs.core.advance_teams`: ``mujoco.rollout`` on each team's data, no
Python per substep, on ``threads`` threads that release the GIL), and the metrics of all of
them in one array pass (:func:`~coop_envs.envs.core.conclude_teams`). Teams
share nothing but the read-only Pinocchio model, so team b of a batch follows exactly the
trajectory of a batch of one reset with the same seed, whatever B and ``threads``.

Actions here are already validated unit actions, (B, n, 22) in [−1, 1]; checking and clipping
belong to the front ends (their docstrings say what they accept). Their meaning (ego frames,
the labels each agent acts on, the footstep residual averaged over a step) is documented in
:class:`~coop_envs.envs.parallel_env.CarryParallelEnv` and implemented by
:meth:`CarryCore.residual` and :meth:`CarryBatch.step`.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
from gymnasium.utils import seeding

from coop_envs.controllers.carry import run_rounds
from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.core import CarryCore, CoreSnapshot, advance_teams, conclude_teams
from coop_envs.envs.observations import (
    agent_roles,
    ego_soles,
    observation_size,
    observe,
    planned_roles,
)
from coop_envs.envs.rewards import RewardInput, team_reward_terms, terms_of
from coop_envs.envs.state import StateExtras, holds_spike_memory, state_size, team_state
from coop_envs.envs.termination import episode_end, episode_ends
from coop_envs.robot.model import HumanoidModel
from coop_envs.sim.physics import BatchPhysics

__all__ = [
    "ACTION_STRUCTURE",
    "BatchStep",
    "CarryBatch",
    "InvalidActionError",
    "TeamSnapshot",
    "action_scale",
    "unit_actions",
]

ACTION_STRUCTURE = {
    "right_hand_position": slice(0, 3),
    "right_hand_rotation": slice(3, 6),
    "left_hand_position": slice(6, 9),
    "left_hand_rotation": slice(9, 12),
    "footstep_position": slice(12, 14),
    "footstep_yaw": slice(14, 15),
    "internal_force": slice(15, 18),
    "internal_moment": slice(18, 21),
    "force_gain": slice(21, 22),
}


class InvalidActionError(ValueError):
    """An action dict or array is malformed; the message says what was wrong and what is valid."""


def unit_actions(actions, config: EnvConfig, shape: tuple[int, ...], layout: str) -> np.ndarray:
    """Check an array of unit actions at a front end's boundary and return it as float64,
    clipped into [−1, 1] when ``config.out_of_range == "clip"``.

    ``shape`` is the shape expected and ``layout`` says in words what it holds (for the error).
    NaN or inf, a wrong shape, or (with ``out_of_range="error"``) components outside [−1, 1]
    raise :class:`InvalidActionError`.
    """
    try:
        values = np.asarray(actions, dtype=float)
    except (TypeError, ValueError) as error:
        raise InvalidActionError(
            f"actions must be a numeric array of shape {shape} ({layout}): {error}"
        ) from error
    if values.shape != shape:
        raise InvalidActionError(f"actions must have shape {shape} ({layout}), got {values.shape}")
    finite = np.isfinite(values)
    if not finite.all():
        bad = _first_indices(~finite)
        raise InvalidActionError(
            f"actions ({layout}) have NaN or inf at indices {bad} (first 5); actions must be "
            "finite numbers in [-1, 1]"
        )
    outside = np.abs(values) > 1.0
    if outside.any():
        if config.out_of_range == "error":
            bad = _first_indices(outside)
            raise InvalidActionError(
                f"actions ({layout}) are outside [-1, 1] at indices {bad} (first 5; max |a| = "
                f"{np.abs(values).max():.3g}); scale them into [-1, 1] or use out_of_range='clip'"
            )
        values = np.clip(values, -1.0, 1.0)
    return values


def _first_indices(mask: np.ndarray) -> list:
    """The first five indices where ``mask`` holds: ints for a vector, index lists otherwise."""
    if mask.ndim == 1:
        return np.flatnonzero(mask)[:5].tolist()
    return np.argwhere(mask)[:5].tolist()


def action_scale(config: EnvConfig) -> np.ndarray:
    """(22,) physical units per unit action: each component's bound (``*_bound`` fields)."""
    scale = np.empty(ACTION_SIZE)
    s = ACTION_STRUCTURE
    for side in ("right", "left"):
        scale[s[f"{side}_hand_position"]] = config.hand_position_bound
        scale[s[f"{side}_hand_rotation"]] = config.hand_rotation_bound
    scale[s["footstep_position"]] = config.footstep_position_bound
    scale[s["footstep_yaw"]] = config.footstep_yaw_bound
    scale[s["internal_force"]] = config.internal_force_bound
    scale[s["internal_moment"]] = config.internal_moment_bound
    scale[s["force_gain"]] = config.force_gain_bound
    return scale


class BatchStep(NamedTuple):
    """The outcome of one decision step of the teams stepped (leading axis: those teams)."""

    observations: np.ndarray  # (k, n, size) float32
    rewards: np.ndarray  # (k, n) the sum of the weighted terms
    terms: dict[str, np.ndarray]  # term -> (k, n) weighted term (rewards module; the
    # version's terms, rewards.terms_of)
    terminated: np.ndarray  # (k,) bool
    truncated: np.ndarray  # (k,) bool: max_cycles reached without termination
    reasons: list[str | None]  # (k,) termination reason (termination module)
    times: np.ndarray  # (k,) [s] since each team's reset
    zmp_margins: np.ndarray  # (k, n) [m] at the step's last period, NaN without a valid ZMP
    internal_force_error: np.ndarray  # (k, n) [N] the largest ‖f^I − f^I,des‖ of each robot's
    # own labels (observations.own_labels) at the step's last period

    def agent_info(self, q: int, i: int) -> dict:
        """The info of robot ``i`` of row ``q``, as ``carry_v1`` gives it to its agent:
        ``reward_<term>``, ``termination_reason``, ``time``, ``zmp_margin`` (None without a
        valid ZMP) and ``internal_force_error``."""
        info = {f"reward_{k}": float(values[q, i]) for k, values in self.terms.items()}
        info["termination_reason"] = self.reasons[q]
        info["time"] = float(self.times[q])
        margin = float(self.zmp_margins[q, i])
        info["zmp_margin"] = margin if math.isfinite(margin) else None
        info["internal_force_error"] = float(self.internal_force_error[q, i])
        return info


class TeamSnapshot(NamedTuple):
    """One team of a batch between two decision steps (:meth:`CarryBatch.snapshot`)."""

    core: CoreSnapshot
    rng_state: dict  # the team's random generator (bit generator state)
    cycles: int
    previous: np.ndarray  # (n, 22) the last decision's residual, physical units
    force_error_last: np.ndarray | None
    roles: np.ndarray  # (n, 4)
    footstep_sum: np.ndarray  # (n, 3) footstep residuals summed since each robot's last plan
    footstep_count: np.ndarray  # (n,) decisions in that sum
    last_action: np.ndarray | None = None  # (n, 22) the last decision's clipped unit actions
    # (what carry_v2 observes); None in a snapshot that predates it: zeros
    force_error_max: np.ndarray | None = None  # (L,) each label's largest force error in the
    # episode so far (the "episode_max" spike term's memory); None in an older snapshot: zeros


def _ended(record, config: EnvConfig) -> bool:
    return record is not None and episode_end(record, config) is not None


class CarryBatch:
    """B carrying teams of one configuration (module docstring).

    Args:
        config: every team's configuration.
        num_teams: B ≥ 1.
        threads: threads that advance the teams' physics (1: this thread only;
            :class:`~coop_envs.sim.physics.BatchPhysics`).

    A batch does not render (``render_mode`` is None): render a single environment.

    Each team has its own random generator (:meth:`reset` with a seed replaces it, without one
    the generator goes on), decision-step counter and last residual.
    """

    render_mode = None

    def __init__(self, config: EnvConfig, num_teams: int, threads: int = 1) -> None:
        if not isinstance(num_teams, int | np.integer) or isinstance(num_teams, bool):
            raise TypeError(f"num_teams must be an integer ≥ 1, got {num_teams!r}")
        if num_teams < 1:
            raise ValueError(f"num_teams must be ≥ 1, got {num_teams}")
        if not isinstance(threads, int | np.integer) or isinstance(threads, bool) or threads < 1:
            raise ValueError(f"threads must be an integer ≥ 1, got {threads!r}")
        self.config = config
        self.num_teams = B = int(num_teams)
        self.n = n = config.n_robots
        humanoid = HumanoidModel(config.robot)
        self.cores = [CarryCore(config, humanoid=humanoid) for _ in range(B)]
        self.observation_size = observation_size(n, config.version, config.robot)
        self.terms = terms_of(config)
        self.action_scale = action_scale(config)
        self.rngs = [seeding.np_random(None)[0] for _ in range(B)]
        self.cycles = np.zeros(B, dtype=int)
        self._previous = np.zeros((B, n, ACTION_SIZE))
        self._last_action = np.zeros((B, n, ACTION_SIZE))  # clipped unit actions
        self._force_error_last: list[np.ndarray | None] = [None] * B
        # each label's largest ‖f^I − f^I,des‖ since the episode started (after the settle)
        self._force_error_max = np.zeros((B, self.cores[0].n_internal // 6))
        self._roles = np.zeros((B, n, 4))
        self._footstep_sum = np.zeros((B, n, 3))
        self._footstep_count = np.zeros((B, n))
        self.threads = int(threads)
        self._physics = BatchPhysics(self.threads)

    # ------------------------------------------------------------------ reset
    def reset(self, teams=None, seeds=None) -> np.ndarray:
        """Reset ``teams`` (indices; None: all), team ``teams[j]`` with ``seeds[j]`` (None, or
        a None entry: its generator goes on). Returns their (k, n, size) observations."""
        teams = range(self.num_teams) if teams is None else teams
        teams = [int(b) for b in teams]
        if seeds is None:
            seeds = [None] * len(teams)
        if len(seeds) != len(teams):
            raise ValueError(f"got {len(seeds)} seeds for {len(teams)} teams; give one each")
        out = np.empty((len(teams), self.n, self.observation_size), dtype=np.float32)
        for j, (b, seed) in enumerate(zip(teams, seeds, strict=True)):
            if seed is not None:
                self.rngs[b] = seeding.np_random(int(seed))[0]
            core = self.cores[b]
            core.reset(self.rngs[b])
            self.cycles[b] = 0
            self._previous[b] = 0.0
            self._last_action[b] = 0.0
            self._force_error_last[b] = None
            self._force_error_max[b] = 0.0
            self._footstep_sum[b] = 0.0
            self._footstep_count[b] = 0
            self._roles[b] = agent_roles(core) if self.config.version == 1 else planned_roles(core)
            self._settle(b)
            out[j] = observe(core, self._roles[b], self._observed_actions(b))
        return out

    def _settle(self, b: int) -> None:
        """The analytic controller alone for ``settle_time`` (EnvConfig); the step after it
        reports an episode that ended here."""
        core = self.cores[b]
        for _ in range(self.config.settle_periods):
            record = core.control_step()
            if _ended(record, self.config):
                return
        if core.record is not None and core.record.unstable is None:
            error = np.linalg.norm(core.record.internal_error.reshape(-1, 6)[:, :3], axis=1)
            self._force_error_last[b] = error[None]

    # ------------------------------------------------------------------ one decision step
    def step(self, actions: np.ndarray, teams=None) -> BatchStep:
        """One decision step of ``teams`` (indices; None: all) with their (k, n, 22) unit
        actions, already checked and in [−1, 1] (module docstring)."""
        teams = list(range(self.num_teams)) if teams is None else [int(b) for b in teams]
        cfg = self.config
        m = cfg.periods_per_decision
        interpolate = cfg.residual_mode == "interpolate"
        scaled = actions * self.action_scale  # (k, n, 22)
        cores = [self.cores[b] for b in teams]
        yaws = [ego_soles(core)[:, 2] for core in cores]  # the ego frames of this decision
        feet = slice(12, 15)
        for q, b in enumerate(teams):  # the footstep residual: averaged since the last plan
            self._footstep_sum[b] += scaled[q, :, feet]
            self._footstep_count[b] += 1
        # a team whose settle ended its episode reports it without stepping; reasons[q] is the
        # episode end after team q's last record
        reasons = [None if core.record is None else episode_end(core.record, cfg) for core in cores]
        records: list[list] = [
            [core.record] if reason is not None else []
            for core, reason in zip(cores, reasons, strict=True)
        ]
        live = [q for q in range(len(teams)) if not records[q]]
        for j in range(m):
            # every team's controller up to its robots' IK, all the IK problems solved at once,
            # then each team's controller finished and its physics advanced
            phases = []
            for q in live:
                b = teams[q]
                if interpolate:
                    previous = self._previous[b]
                    value = previous + (j + 1) / m * (scaled[q] - previous)
                else:
                    value = scaled[q].copy()
                value[:, feet] = self._footstep_sum[b] / self._footstep_count[b][:, None]
                phases.append(cores[q].command_phases(cores[q].residual(value, yaws[q])))
            _, solving = run_rounds(phases)
            for q, seconds in zip(live, solving, strict=True):
                cores[q].profile.totals["controller"] += seconds
            if self._physics is None:
                raise RuntimeError("the batch is closed: make a new CarryBatch")
            advance_teams([cores[q] for q in live], self._physics)
            still = []
            concluded = conclude_teams([cores[q] for q in live])
            ends = episode_ends(concluded, cfg)
            for q, record, end in zip(live, concluded, ends, strict=True):
                records[q].append(record)
                reasons[q] = end
                if record.unstable is None:  # footsteps were planned: a new average begins
                    b = teams[q]
                    for i, walking in enumerate(record.diagnostics.walking):
                        if walking.footsteps_planned:
                            self._footstep_sum[b, i] = scaled[q, i, feet]
                            self._footstep_count[b, i] = 1
                if end is None:
                    still.append(q)
            live = still
            if not live:
                break
        k = len(teams)
        out = BatchStep(
            np.empty((k, self.n, self.observation_size), dtype=np.float32),
            np.empty((k, self.n)),
            {term: np.empty((k, self.n)) for term in self.terms},
            np.empty(k, dtype=bool),
            np.empty(k, dtype=bool),
            [None] * k,
            np.empty(k),
            np.empty((k, self.n)),
            np.empty((k, self.n)),
        )
        w0 = time.perf_counter()
        self._last_action[teams] = actions
        observed = self._last_action[teams] if cfg.version >= 2 else None
        out.observations[:] = observe(cores, self._roles[teams], observed)
        w1 = time.perf_counter()
        self._previous[teams] = scaled
        self._outcomes(teams, records, reasons, actions, out)
        w2 = time.perf_counter()
        for core in cores:
            core.profile.totals["observation"] += (w1 - w0) / k
            core.profile.totals["reward"] += (w2 - w1) / k
        return out

    def _outcomes(
        self, teams: list, records: list, reasons: list, actions: np.ndarray, out: BatchStep
    ) -> None:
        """Reward terms and episode ends of ``teams`` into ``out`` (their observations are
        there already; ``reasons[q]``: the episode end after team q's last record, as the step
        found it): the internal-force errors of all their periods in one pass, each
        team's :class:`RewardInput`, the terms of all teams whose inputs have one shape in one
        :func:`team_reward_terms` call, then each team's row."""
        cfg = self.config
        counts = [len(r) for r in records]
        internal = np.stack([record.internal_error for team in records for record in team])
        wrenches = internal.reshape(len(internal), -1, 6)
        errors = np.linalg.norm(wrenches[..., :3], axis=-1)
        moments = np.linalg.norm(wrenches[..., 3:], axis=-1) if cfg.version >= 2 else None
        ends = np.cumsum(counts)
        inputs = [
            self._reward_input(
                b,
                records[q],
                errors[end - count : end],
                actions[q],
                None if moments is None else moments[end - count : end],
            )
            for q, (b, count, end) in enumerate(zip(teams, counts, ends, strict=True))
        ]
        groups: dict[tuple, list[int]] = {}
        for q, x in enumerate(inputs):
            groups.setdefault((x.force_error.shape, x.margins.shape), []).append(q)
        own = self.cores[0].own_labels
        for rows in groups.values():
            fields = zip(*(inputs[q] for q in rows), strict=True)
            stacked = RewardInput(
                *(np.stack(f) if len(rows) > 1 else np.asarray(f[0])[None] for f in fields)
            )
            terms = team_reward_terms(stacked, cfg, own)
            where = slice(None) if len(rows) == len(inputs) else np.array(rows)  # rows in order
            for term in self.terms:
                out.terms[term][where] = terms[term]
            out.rewards[where] = sum(terms.values())
        for q, b in enumerate(teams):
            self._end_of_step(q, b, records[q][-1], reasons[q], inputs[q].force_error[-1], out)

    def _reward_input(
        self,
        b: int,
        records: list,
        force_error: np.ndarray,
        clipped: np.ndarray,
        moment_error: np.ndarray | None = None,
    ) -> RewardInput:
        """Team ``b``'s :class:`RewardInput` from its step's records and their (K, L) force
        errors ‖f^I − f^I,des‖ (a NaN row where a period ended unstable) and, for
        ``carry_v2``, moment errors ‖m^I − m^I,des‖ (the same rows)."""
        finite = np.all(np.isfinite(force_error), axis=1)
        if moment_error is not None:
            width = moment_error.shape[1]
            moment_error = moment_error[finite] if finite.any() else np.zeros((1, width))
        force_error = force_error[finite] if finite.any() else np.zeros((1, force_error.shape[1]))
        last_error = self._force_error_last[b]
        previous = force_error[:1] if last_error is None else last_error
        self._force_error_last[b] = force_error[-1:]
        running_max = self._force_error_max[b].copy()  # before this step
        np.maximum(self._force_error_max[b], force_error.max(axis=0), out=self._force_error_max[b])
        core, last = self.cores[b], records[-1]
        position_error = (
            float(np.linalg.norm(core.data.xpos[core.object_body] - last.object_reference))
            if last.unstable is None
            else math.inf
        )
        return RewardInput(
            position_error=position_error if math.isfinite(position_error) else 1e3,
            force_error=np.concatenate([previous, force_error]),
            margins=np.stack([r.margins for r in records]),
            fell=last.fell,
            actions=clipped,
            moment_error=moment_error,
            force_error_max=running_max,
        )

    def _end_of_step(
        self, q: int, b: int, last, reason: str | None, force_error: np.ndarray, out: BatchStep
    ) -> None:
        """Row ``q`` of ``out`` for team ``b`` once its rewards are there: the episode's end
        (``reason``, that of its last record ``last``; a non-finite reward ends it and its
        terms count 0), the time, the last period's ZMP margins and each robot's largest
        own-label force error (``force_error`` (L,))."""
        cfg = self.config
        core = self.cores[b]
        self.cycles[b] += 1
        if not np.all(np.isfinite(out.rewards[q])):
            if reason is None:
                reason = "unstable: non-finite reward"
            for term in self.terms:
                out.terms[term][q] = np.nan_to_num(
                    out.terms[term][q], nan=0.0, posinf=0.0, neginf=0.0
                )
            out.rewards[q] = sum(out.terms[term][q] for term in self.terms)
        terminated = reason is not None
        out.terminated[q] = terminated
        out.truncated[q] = not terminated and self.cycles[b] >= cfg.max_cycles
        out.reasons[q] = reason
        out.times[q] = core.time
        out.zmp_margins[q] = last.margins
        out.internal_force_error[q] = force_error[core.own_labels].max(axis=1)

    # ------------------------------------------------------------------ state of a team
    def state(self, b: int) -> np.ndarray:
        """Team ``b``'s state for centralised critics (:mod:`coop_envs.envs.state`): float32
        in ``carry_v1``, float64 with the batch's own memory (:class:`StateExtras`) in
        ``carry_v2``."""
        if self.config.version == 1:
            return team_state(self.cores[b], self._previous[b])
        last = self._force_error_last[b]
        extras = StateExtras(
            self._footstep_sum[b],
            self._footstep_count[b],
            None if last is None else last[0],
            self._last_action[b],
            self._force_error_max[b] if holds_spike_memory(self.config) else None,
        )
        return team_state(self.cores[b], self._previous[b], extras)

    @property
    def state_size(self) -> int:
        core = self.cores[0]
        cfg = self.config
        return state_size(self.n, core.nq, core.nv, cfg.version, holds_spike_memory(cfg))

    def _observed_actions(self, b: int) -> np.ndarray | None:
        """Team ``b``'s previous clipped actions as ``carry_v2`` observes them (None in v1)."""
        return self._last_action[b] if self.config.version >= 2 else None

    def snapshot(self, b: int) -> TeamSnapshot:
        """Team ``b`` between two decision steps, copied: :meth:`restore` continues from it."""
        return TeamSnapshot(
            self.cores[b].snapshot(),
            self.rngs[b].bit_generator.state,
            int(self.cycles[b]),
            self._previous[b].copy(),
            None if self._force_error_last[b] is None else self._force_error_last[b].copy(),
            self._roles[b].copy(),
            self._footstep_sum[b].copy(),
            self._footstep_count[b].copy(),
            self._last_action[b].copy(),
            self._force_error_max[b].copy(),
        )

    def restore(self, b: int, snapshot: TeamSnapshot) -> np.ndarray:
        """Put team ``b`` where ``snapshot`` was taken (in this batch or another one of an equal
        configuration): its next decision step is the one that followed the snapshot, bit for
        bit. Returns its (n, size) observations."""
        if not isinstance(snapshot, TeamSnapshot):
            raise TypeError(f"snapshot must be a TeamSnapshot, got {type(snapshot).__name__}")
        self.cores[b].restore(snapshot.core)
        self.rngs[b].bit_generator.state = snapshot.rng_state
        self.cycles[b] = snapshot.cycles
        self._previous[b] = snapshot.previous
        last = snapshot.force_error_last
        self._force_error_last[b] = None if last is None else last.copy()
        self._roles[b] = snapshot.roles
        self._footstep_sum[b] = snapshot.footstep_sum
        self._footstep_count[b] = snapshot.footstep_count
        last_action = snapshot.last_action
        self._last_action[b] = 0.0 if last_action is None else last_action
        running_max = snapshot.force_error_max
        self._force_error_max[b] = 0.0 if running_max is None else running_max
        return observe(self.cores[b], self._roles[b], self._observed_actions(b))

    def close(self) -> None:
        """Stop the physics threads (the batch cannot step afterwards)."""
        if self._physics is not None:
            self._physics.close()
            self._physics = None
