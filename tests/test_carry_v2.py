"""carry_v2 (issue 30 §1): the versioned entry points and ids, PettingZoo's and Gymnasium's
suites, what its observation, reward, termination and state change against carry_v1, and that
v1 and v2 share one physics and controller."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test

import coop_envs  # noqa: F401  (registers the ids)
from coop_envs import carry_v1, carry_v2
from coop_envs.envs.batch import CarryBatch
from coop_envs.envs.config import EnvConfig, EnvConfigError
from coop_envs.envs.gym_env import CoopCarryEnv
from coop_envs.envs.observations import (
    gravity_in_imu,
    observation_bounds,
    observation_size,
    observation_structure,
)
from coop_envs.envs.parallel_env import CarryParallelEnv
from coop_envs.envs.rewards import TERMS, TERMS_V2
from coop_envs.envs.state import PLAN_STEPS, state_structure
from coop_envs.envs.termination import termination_reason
from coop_envs.envs.vector_env import CoopCarryVectorEnv

FAST = {"decision_period": 0.005, "max_cycles": 8}


def _random_actions(env, rng, scale=1.0):
    return {a: rng.uniform(-scale, scale, 22).astype(np.float32) for a in env.agents}


def test_entry_points_and_version():
    par = carry_v2.parallel_env(max_cycles=3)
    assert isinstance(par, CarryParallelEnv) and par.config.version == 2
    assert par.metadata["name"] == "carry_v2"
    assert carry_v1.parallel_env(max_cycles=3).metadata["name"] == "carry_v1"
    aec, raw = carry_v2.env(max_cycles=3), carry_v2.raw_env(max_cycles=3)
    assert aec.metadata["name"] == raw.metadata["name"] == "carry_v2"
    assert carry_v2.parallel_env(n_robots=4).possible_agents[-1] == "humanoid_3"
    with pytest.raises(EnvConfigError) as error:
        carry_v2.parallel_env(version=1)
    assert str(error.value) == (
        "carry_v2 is version 2, got version=1; use coop_envs.carry_v1 for version 1"
    )


def test_version_and_v2_only_fields_are_checked():
    with pytest.raises(EnvConfigError) as error:
        EnvConfig(version=3)
    assert str(error.value) == "version must be one of [1, 2], got 3"
    with pytest.raises(EnvConfigError) as error:
        EnvConfig(max_internal_moment=50.0)
    assert str(error.value) == (
        "['max_internal_moment'] are read only by version 2 (carry_v2, the internal-moment "
        "term and limit); pass version=2 or leave them at their defaults"
    )
    with pytest.raises(EnvConfigError, match="internal_moment_scale must be a finite number > 0"):
        EnvConfig(version=2, internal_moment_scale=0.0)
    assert EnvConfig(version=2, max_internal_moment=50.0).max_internal_moment == 50.0


def test_parallel_api():
    parallel_api_test(carry_v2.parallel_env(**FAST), num_cycles=20)


def test_aec_api():
    api_test(carry_v2.env(decision_period=0.005, max_cycles=10), num_cycles=20)


def test_gymnasium_check_env():
    check_env(CoopCarryEnv(version=2, **FAST), skip_render_check=True)


def test_sb3_check_env():
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3.check_env(CoopCarryEnv(version=2, **FAST), warn=True)


@pytest.mark.parametrize(
    ("env_id", "n"), [("coop_envs/CoopCarry-v2", 2), ("coop_envs/CoopCarry4-v2", 4)]
)
def test_gymnasium_ids_make_and_make_vec(env_id, n):
    assert gym.spec(env_id).kwargs == {"n_robots": n, "version": 2}
    env = gym.make(env_id, **FAST)
    assert env.unwrapped.parallel.config.version == 2
    assert env.observation_space.shape == (observation_size(n, 2) * n,)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(np.zeros(22 * n, dtype=np.float32))
    assert sum(info[f"reward_{k}"] for k in TERMS_V2) == pytest.approx(reward, abs=1e-12)
    assert not terminated and not truncated
    env.close()
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", **FAST)
    assert isinstance(envs, CoopCarryVectorEnv) and envs.num_envs == 2
    single = CoopCarryEnv(n_robots=n, version=2)
    assert envs.single_observation_space == single.observation_space
    assert envs.single_action_space == single.action_space
    obs, _ = envs.reset(seed=5)
    assert obs.shape == (2, single.observation_space.shape[0])
    obs, reward, _, _, infos = envs.step(np.zeros((2, 22 * n), dtype=np.float32))
    assert "reward_internal_moment" in infos and envs.observation_space.contains(obs)
    envs.close()


def test_spaces_and_layout():
    for n, size in ((2, 174), (4, 198)):  # v1's 153 and 177, −1 (gravity for the quaternion)
        assert observation_size(n, 2) == size == observation_size(n) - 1 + 22
        structure = observation_structure(n, 2)
        assert "imu_quat" not in structure and structure["gravity"] == slice(0, 3)
        assert structure["previous_action"] == slice(size - 22, size)
        low, high = observation_bounds(n, 2)
        assert np.all(low[structure["previous_action"]] == -1.0)
        assert np.all(high[structure["gravity"]] == 1.0)
    with pytest.raises(ValueError, match=r"version must be 1 .* or 2"):
        observation_structure(2, 3)


def test_zero_actions_give_v1s_trajectory():
    """The physics and the controller are shared: a zero action is the analytic controller in
    both versions (the same qpos bit for bit), only what is observed and paid for differs."""
    envs = [CarryParallelEnv(version=v, **FAST) for v in (1, 2)]
    for env in envs:
        env.reset(seed=3)
        for _ in range(6):
            out = env.step({a: np.zeros(22) for a in env.agents})
    np.testing.assert_array_equal(envs[0].core.data.qpos, envs[1].core.data.qpos)
    assert set(out[4]["humanoid_0"]) >= {f"reward_{t}" for t in TERMS_V2}


def test_gravity_is_the_imus_down_direction_without_yaw():
    rng = np.random.default_rng(0)
    tilts = rng.normal(size=(5, 4))
    tilts /= np.linalg.norm(tilts, axis=1, keepdims=True)
    gravity = gravity_in_imu(tilts)
    for q, g in zip(tilts, gravity, strict=True):
        w, x, y, z = q
        rotation = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        np.testing.assert_allclose(g, rotation.T @ [0.0, 0.0, -1.0], atol=1e-12)
    # a turn about the world's z (yaw) leaves it as it was
    yaw = 0.7
    turn = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    w1, v1 = turn[0], turn[1:]
    turned = np.array(
        [
            [w1 * w - v1 @ v, *(w1 * v + w * v1 + np.cross(v1, v))]
            for w, v in ((q[0], q[1:]) for q in tilts)
        ]
    )
    np.testing.assert_allclose(gravity_in_imu(turned), gravity, atol=1e-12)
    np.testing.assert_allclose(gravity_in_imu(2.0 * tilts), gravity, atol=1e-12)  # normalised


def test_observation_values_of_a_step():
    """After a step with an internal-force residual: the error against the task's setpoint
    (not the shifted one the controller's diagnostics hold), the previous clipped action,
    gravity from the IMU reading, the roles from the grasp plan."""
    env = carry_v2.parallel_env(max_cycles=40, out_of_range="clip")
    env.reset(seed=1)
    rng = np.random.default_rng(2)
    for _ in range(5):
        env.step(_random_actions(env, rng, 0.5))
    actions = _random_actions(env, rng, 0.5)
    actions["humanoid_0"][15] = 3.0  # clipped to 1: 10 N on F_AB's x in the ego frame
    obs = env.step(actions)[0]
    core, s = env.core, env.observation_structure
    diagnostics = core.record.diagnostics
    task_error = diagnostics.wrench_internal - core.internal_desired
    shifted_error = diagnostics.internal_error
    assert np.abs(task_error - shifted_error).max() > 1.0  # the residual moved the setpoint
    for i, agent in enumerate(env.possible_agents):
        walking = diagnostics.walking[i]
        yaw = walking.feet_planned[int(walking.stance_foot)][2]
        c, si = np.cos(yaw), np.sin(yaw)
        rotation_t = np.array([[c, si, 0.0], [-si, c, 0.0], [0.0, 0.0, 1.0]])
        from coop_envs.envs.observations import label_order

        order = label_order(core.team.basis.labels, i)
        expected = (task_error.reshape(-1, 2, 3)[order] @ rotation_t.T).ravel()
        np.testing.assert_allclose(obs[agent][s["internal_error"]], expected, rtol=1e-5, atol=1e-3)
        clipped = np.clip(actions[agent], -1.0, 1.0)
        np.testing.assert_array_equal(obs[agent][s["previous_action"]], clipped)
        np.testing.assert_allclose(
            obs[agent][s["gravity"]], gravity_in_imu(core.reading.imu_quat[i : i + 1])[0], atol=1e-6
        )
    heading = core.headings_planned
    middle = core.grasp_points_planned.mean(axis=1)[:, :2]
    roles = np.stack([obs[a][s["role"]] for a in env.possible_agents])
    np.testing.assert_allclose(
        roles, np.column_stack([middle, np.cos(heading), np.sin(heading)]), atol=1e-7
    )
    assert roles[0, 0] < -0.1 and roles[1, 0] > 0.1  # the two sides told apart


def test_roles_ignore_the_drawn_grasp_offsets():
    """The plan, not where the seed moved the grasp: the roles of a reset with grasp offsets
    are those without."""
    a = carry_v2.parallel_env(settle_time=0, grasp_offset=0.01, max_cycles=2)
    b = carry_v2.parallel_env(settle_time=0, max_cycles=2)
    s = a.observation_structure
    first, second = a.reset(seed=0)[0], b.reset(seed=0)[0]
    for agent in a.possible_agents:
        np.testing.assert_array_equal(first[agent][s["role"]], second[agent][s["role"]])


def test_the_imu_entries_come_through_the_sensor_faults():
    batch = CarryBatch(EnvConfig(version=2, **FAST, sensor_faults="datasheet"), 1)
    observation = batch.reset(seeds=[0])[0]
    core = batch.cores[0]
    structure = observation_structure(2, 2)
    np.testing.assert_array_equal(
        observation[:, structure["gravity"]],
        gravity_in_imu(core.reading.imu_quat).astype(np.float32),
    )
    np.testing.assert_array_equal(
        observation[:, structure["imu_gyro"]], core.reading.imu_gyro.astype(np.float32)
    )
    assert not np.array_equal(core.reading.imu_quat, core.true_reading.imu_quat)
    truth = gravity_in_imu(core.true_reading.imu_quat).astype(np.float32)
    assert not np.array_equal(observation[:, structure["gravity"]], truth)


def test_the_moment_term_pays_for_the_internal_moments():
    """Moment residuals at the bound: v2's ``internal_moment`` term is negative and the terms
    sum to the reward; v1 has no such term and its reward does not see the moments."""
    v2_only = {"internal_moment_deadband": 1.0}  # the moments move by ≈ 5 N·m here
    envs = {
        v: CarryParallelEnv(
            version=v, internal_moment_bound=20.0, max_cycles=30, **(v2_only if v == 2 else {})
        )
        for v in (1, 2)
    }
    for v, env in envs.items():
        env.reset(seed=0)
        actions = {a: np.zeros(22, dtype=np.float32) for a in env.agents}
        for a in actions.values():
            a[18:21] = 1.0
        for _ in range(10):
            _, rewards, _, _, infos = env.step(actions)
        info = infos["humanoid_0"]
        terms = TERMS if v == 1 else TERMS_V2
        assert sum(info[f"reward_{t}"] for t in terms) == pytest.approx(rewards["humanoid_0"])
        if v == 1:
            assert "reward_internal_moment" not in info
        else:
            assert info["reward_internal_moment"] < 0.0


def test_moment_overload_terminates_v2_only():
    record = type(
        "Record",
        (),
        {
            "unstable": None,
            "internal": np.array([0, 0, 0, 0, 0, 60.0] * 3),
            "soles": np.zeros((2, 2, 3)),
            "fell": np.zeros(2, dtype=bool),
        },
    )()
    assert termination_reason(record, 100.0) is None
    assert termination_reason(record, 100.0, 50.0) == "grasp_overload"
    assert termination_reason(record, 100.0, 70.0) is None
    env = carry_v2.parallel_env(max_internal_moment=1e-3, max_cycles=5)
    env.reset(seed=0)
    _, _, terminations, _, infos = env.step({a: np.zeros(22) for a in env.agents})
    assert all(terminations.values())
    assert infos["humanoid_0"]["termination_reason"] == "grasp_overload"


def test_state_is_float64_and_holds_the_batchs_memory():
    env = carry_v2.parallel_env(max_cycles=200, push_force=30.0)
    env.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(60):  # 1.2 s after the settle: the first steps are planned
        last = _random_actions(env, rng, 0.5)
        env.step(last)
    state = env.state()
    assert state.dtype == np.float64 and state.shape == env.state_space.shape
    assert env.state_space.dtype == np.float64 and env.state_space.contains(state)
    core, batch = env.core, env.batch
    s = state_structure(2, core.nq, core.nv, 2)
    assert len(state) == max(v.stop for v in s.values())
    np.testing.assert_array_equal(state[s["qpos"]], core.data.qpos)  # not rounded to float32
    push = state[s["push_schedule"]]
    assert push[0] == core.perturbation.push_time and push[1] == env.config.push_duration
    np.testing.assert_array_equal(push[2:], core.push)
    np.testing.assert_array_equal(
        state[s["previous_action"]], np.stack([np.clip(last[a], -1, 1) for a in env.agents]).ravel()
    )
    assert state[s["rate_memory"]][-1] == 1.0
    np.testing.assert_array_equal(state[s["rate_memory"]][:-1], batch._force_error_last[0][0])
    for i, walker in enumerate(core.team.walkers):
        np.testing.assert_array_equal(
            state[s[f"robot_{i}/footstep_sum"]], batch._footstep_sum[0, i]
        )
        assert state[s[f"robot_{i}/footstep_count"]][0] == batch._footstep_count[0, i]
        plan = state[s[f"robot_{i}/plan"]].reshape(PLAN_STEPS, 4)
        gait = walker.gait
        future = [*gait.committed_footsteps, *gait.pending_footsteps]
        if future and future[0] is gait.timing().next_footstep:
            future = future[1:]
        assert len(future) >= 1  # walking: something is planned past the next footstep
        for k, step in enumerate(future[:PLAN_STEPS]):
            np.testing.assert_array_equal(plan[k, :3], [step.x, step.y, step.yaw])


def test_a_restored_v2_snapshot_continues_bit_for_bit():
    kwargs = {"max_cycles": 40, "version": 2}
    env = CarryParallelEnv(**kwargs)
    env.reset(seed=4)
    rng = np.random.default_rng(1)
    for _ in range(8):
        env.step(_random_actions(env, rng))
    snapshot, state = env.snapshot(), env.state()
    actions = [_random_actions(env, rng) for _ in range(4)]
    original = [env.step(a) for a in actions]
    fresh = CarryParallelEnv(**kwargs)
    restored = fresh.restore(snapshot)
    np.testing.assert_array_equal(fresh.state(), state)
    s = fresh.observation_structure
    assert np.any(restored["humanoid_0"][s["previous_action"]] != 0.0)
    for a, (obs, rewards, *_) in zip(actions, original, strict=True):
        again = fresh.step(a)
        for agent in fresh.possible_agents:
            np.testing.assert_array_equal(again[0][agent], obs[agent])
            assert again[1][agent] == rewards[agent]
