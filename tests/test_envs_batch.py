"""CarryBatch: B teams stepped together follow the single environment exactly."""

from __future__ import annotations

import numpy as np
import pytest

from coop_envs.envs.batch import CarryBatch, InvalidActionError, unit_actions
from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.parallel_env import CarryParallelEnv

FAST = {"decision_period": 0.01, "max_cycles": 6}


def _single_run(seed: int, actions: np.ndarray):
    env = CarryParallelEnv(**FAST)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [np.stack(list(obs.values()))], []
    for a in actions:
        obs, rew, *_ = env.step({f"humanoid_{i}": a[i] for i in range(2)})
        observations.append(np.stack(list(obs.values())))
        rewards.append(list(rew.values()))
    return np.array(observations), np.array(rewards)


@pytest.mark.parametrize("threads", [1, 2])
def test_team_b_follows_the_single_env_reset_with_its_seed(threads):
    B, steps = 3, 4
    actions = np.random.default_rng(5).uniform(-1, 1, (steps, B, 2, 22))
    batch = CarryBatch(EnvConfig(**FAST), B, threads=threads)
    first = batch.reset(seeds=[10, 11, 12])
    observations, rewards = [first], []
    for a in actions:
        out = batch.step(a)
        observations.append(out.observations)
        rewards.append(out.rewards)
    observations, rewards = np.array(observations), np.array(rewards)
    batch.close()
    for b in (0, 2):
        single_obs, single_rew = _single_run(10 + b, actions[:, b])
        np.testing.assert_array_equal(observations[:, b], single_obs)
        np.testing.assert_array_equal(rewards[:, b], single_rew)


def test_stepping_a_subset_leaves_the_others_untouched():
    batch = CarryBatch(EnvConfig(**FAST), 2)
    batch.reset(seeds=[0, 1])
    time_before = batch.cores[1].time
    out = batch.step(np.zeros((1, 2, 22)), teams=[0])
    assert out.observations.shape[0] == 1 and out.times[0] == pytest.approx(0.3 + 0.01)
    assert batch.cores[1].time == time_before and batch.cycles.tolist() == [1, 0]


def test_truncation_and_early_termination_per_team():
    batch = CarryBatch(EnvConfig(decision_period=0.01, max_cycles=2), 2)
    batch.reset(seeds=[0, 1])
    batch.step(np.zeros((2, 2, 22)))
    out = batch.step(np.zeros((2, 2, 22)))
    assert out.truncated.tolist() == [True, True] and not out.terminated.any()
    overloaded = CarryBatch(EnvConfig(decision_period=0.02, max_internal_force=1e-3), 2)
    overloaded.reset(seeds=[0, 1])
    out = overloaded.step(np.zeros((2, 2, 22)))
    assert out.terminated.all() and all(r == "grasp_overload" for r in out.reasons)
    assert out.times.tolist() == [0.005, 0.005]  # stopped after the first control period


def test_residual_changes_the_trajectory():
    batch = CarryBatch(EnvConfig(decision_period=0.005, max_cycles=20), 2)
    batch.reset(seeds=[0, 0])
    actions = np.zeros((2, 2, 22))
    # team 1: both hands of both robots 0.25 mm along +x of {W}: forward for robot A, backward
    # in robot B's ego frame
    actions[1, 0, [0, 6]] = 0.5
    actions[1, 1, [0, 6]] = -0.5
    for _ in range(20):
        batch.step(actions)
    x = [core.data.xpos[core.object_body][0] for core in batch.cores]
    assert x[1] - x[0] > 1e-4


def test_interpolated_residual_ramps():
    batch = CarryBatch(EnvConfig(max_cycles=10, residual_mode="interpolate"), 1)
    batch.reset(seeds=[0])
    core = batch.cores[0]
    seen = []
    residual = core.residual
    core.residual = lambda value, yaws: seen.append(value[0, 15]) or residual(value, yaws)
    actions = np.zeros((1, 2, 22))
    actions[0, :, 15] = 1.0  # internal force along x at its bound
    bound = batch.action_scale[15]
    batch.step(actions)
    np.testing.assert_allclose(seen, bound * np.array([0.25, 0.5, 0.75, 1.0]))
    batch.step(actions)
    np.testing.assert_allclose(seen[4:], [bound] * 4)


def test_bad_arguments_say_what_is_valid():
    cfg = EnvConfig(**FAST)
    with pytest.raises(ValueError, match="num_teams must be ≥ 1, got 0"):
        CarryBatch(cfg, 0)
    with pytest.raises(ValueError, match="threads must be an integer ≥ 1"):
        CarryBatch(cfg, 1, threads=0)
    with pytest.raises(InvalidActionError, match=r"shape \(2, 42\) \(two rows\), got \(2, 41\)"):
        unit_actions(np.zeros((2, 41)), cfg, (2, 42), "two rows")
    with pytest.raises(InvalidActionError, match=r"NaN or inf at indices \[\[1, 3\]\]"):
        bad = np.zeros((2, 42))
        bad[1, 3] = np.nan
        unit_actions(bad, cfg, (2, 42), "two rows")
    assert unit_actions(np.full((1, 2), 3.0), cfg, (1, 2), "x").tolist() == [[1.0, 1.0]]
    strict = EnvConfig(out_of_range="error", **FAST)
    with pytest.raises(InvalidActionError, match=r"outside \[-1, 1\] at indices \[\[0, 1\]\]"):
        unit_actions(np.array([[0.0, 1.5]]), strict, (1, 2), "x")


def test_a_one_decision_footstep_pulse_moves_the_next_footstep_planned():
    """The footstep residual is averaged over the decisions since the robot last planned: a
    pulse of one decision moves the footsteps planned at its next touch-down by its share,
    within one step cycle."""
    from coop_envs.carry_v1 import parallel_env

    env = parallel_env(max_cycles=300)
    env.reset(seed=0)
    zero = {a: np.zeros(22) for a in env.agents}
    for _ in range(100):  # 2.3 s: both robots walk
        env.step(zero)
    snapshot = env.snapshot()

    def planned_after(first) -> np.ndarray:
        env.restore(snapshot)
        env.step(first)
        for _ in range(45):  # 0.9 s: every robot has touched down and planned since
            env.step(zero)
        gait = env.core.team.walkers[0].gait
        steps = gait.committed_footsteps + gait.pending_footsteps
        return np.array([[s.x, s.y] for s in steps])

    plain = planned_after(zero)
    pulse = dict(zero)
    pulse["humanoid_0"] = np.zeros(22)
    pulse["humanoid_0"][13] = 1.0  # Δy of the next footstep, one decision
    moved = planned_after(pulse)
    shift = np.abs(moved - plain)[:, 1].max()  # lateral [m]
    bound = env.config.footstep_position_bound
    assert 1e-4 < shift < bound / 10


@pytest.mark.parametrize("n_robots", [2, 4])
def test_a_batch_solves_every_teams_law_and_ik_together_bit_for_bit(n_robots):
    """The batch solves the symmetry law (symmetry.step_batch) and the IK (ik.step_batch) of
    all its teams in one pass each; under random residuals (setpoint offsets and gain factors
    on, four humanoids with the wrench filter) every team stays the single env bit for bit."""
    config = EnvConfig(n_robots=n_robots)
    batch = CarryBatch(config, 2)
    batch.reset([0, 1], [21, 22])
    singles = [CarryBatch(config, 1) for _ in range(2)]
    for b, single in enumerate(singles):
        single.reset([0], [21 + b])
    rng = np.random.default_rng(5)
    for _ in range(8):
        actions = rng.uniform(-1, 1, (2, n_robots, ACTION_SIZE))
        together = batch.step(actions)
        for b, single in enumerate(singles):
            alone = single.step(actions[b : b + 1])
            np.testing.assert_array_equal(together.observations[b], alone.observations[0])
            np.testing.assert_array_equal(together.rewards[b], alone.rewards[0])


def test_episode_max_spike_term_sums_to_the_episodes_largest_error():
    """internal_spike_mode "episode_max" on a real episode (carry_v2, a residual that moves the
    force): each agent's spike terms sum to −w·((1 − β)·g(own maximum) + β·g(team maximum)),
    g of the episode's largest per-period error after the settle, read by a period hook; the
    state ends with that running maximum, and a snapshot taken mid-episode continues bit for
    bit in another batch."""
    cfg = EnvConfig(
        version=2,
        decision_period=0.01,
        max_cycles=12,
        internal_spike_mode="episode_max",
        internal_deadband=2.0,
        internal_scale=1.0,
        internal_spike_power=2.0,
        internal_spike_weight=3.0,
        team_ratio=0.25,
    )
    batch = CarryBatch(cfg, 1)
    errors = []

    def hook(core, record):
        errors.append(np.linalg.norm(record.internal_error.reshape(-1, 6)[:, :3], axis=1))

    batch.reset(seeds=[4])
    batch.cores[0].add_period_hook(hook)
    actions = np.zeros((1, 2, ACTION_SIZE))
    actions[0, :, 15] = [-0.6, 0.6]  # the internal-force setpoint along x
    spikes, snapshot, after = [], None, []
    for step in range(cfg.max_cycles):
        if step == 5:
            snapshot = batch.snapshot(0)
        out = batch.step(actions)
        spikes.append(out.terms["internal_spike"][0])
        if step >= 5:
            after.append(out.rewards[0].copy())
    assert out.truncated[0]
    maximum = np.max(errors, axis=0)  # (L,) per label, over the episode's periods
    g = np.maximum(maximum - 2.0, 0.0) ** 2
    own = batch.cores[0].own_labels
    expected = -3.0 * (0.75 * g[own].max(axis=1) + 0.25 * g.max())
    assert g.max() > 0.0  # the episode did exceed the dead band
    np.testing.assert_allclose(np.sum(spikes, axis=0), expected, rtol=1e-12)
    # the state's last L entries are that maximum
    state = batch.state(0)
    assert len(state) == batch.state_size
    np.testing.assert_array_equal(state[-len(maximum) :], maximum)
    # the running maximum travels with a snapshot
    other = CarryBatch(cfg, 1)
    other.reset(seeds=[9])
    other.restore(0, snapshot)
    again = [other.step(actions).rewards[0] for _ in range(len(after))]
    np.testing.assert_array_equal(np.array(again), np.array(after))
    # the per-step mode's state has no such entry
    plain = CarryBatch(EnvConfig(version=2, decision_period=0.01, max_cycles=12), 1)
    assert plain.state_size == batch.state_size - len(maximum)
