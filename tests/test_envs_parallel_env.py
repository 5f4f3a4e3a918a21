"""CarryParallelEnv: PettingZoo's own suites, determinism, pickling, actions, rewards, state."""

import os
import pickle

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from coop_envs.envs.config import ACTION_SIZE
from coop_envs.envs.observations import observation_size
from coop_envs.envs.parallel_env import ACTION_STRUCTURE, CarryParallelEnv, InvalidActionError
from coop_envs.envs.rewards import TERMS

FAST = {"decision_period": 0.005, "max_cycles": 8}


def _random_actions(env, rng):
    return {a: rng.uniform(-1, 1, ACTION_SIZE).astype(np.float32) for a in env.agents}


def test_parallel_api():
    parallel_api_test(CarryParallelEnv(**FAST), num_cycles=20)


def test_spaces_and_metadata():
    env = CarryParallelEnv(n_robots=4, max_cycles=2)
    assert env.metadata["name"] == "carry_v1"
    assert env.possible_agents == [f"humanoid_{i}" for i in range(4)]
    assert env.action_space("humanoid_3").shape == (22,)
    assert env.observation_space("humanoid_0").shape == (observation_size(4),)
    assert env.metadata["render_fps"] == 50
    covered = np.zeros(ACTION_SIZE, dtype=int)
    for s in ACTION_STRUCTURE.values():
        covered[s] += 1
    np.testing.assert_array_equal(covered, 1)  # every component owned by exactly one residual


def test_determinism_over_200_steps():
    runs = []
    for _ in range(2):
        env = CarryParallelEnv(decision_period=0.005, max_cycles=60, settle_time=0.05)
        rng = np.random.default_rng(1)
        obs, _ = env.reset(seed=11)
        trace = [np.concatenate(list(obs.values()))]
        for _ in range(200):
            if not env.agents:
                obs, _ = env.reset()
            obs, rewards, *_ = env.step(_random_actions(env, rng) if env.agents else {})
            trace.append(np.concatenate([*obs.values(), list(rewards.values())]))
        runs.append(trace)
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)


def test_reward_terms_sum_to_reward():
    env = CarryParallelEnv(**FAST)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(3):
        _, rewards, _, _, infos = env.step(_random_actions(env, rng))
        for agent, reward in rewards.items():
            terms = [infos[agent][f"reward_{k}"] for k in TERMS]
            assert sum(terms) == pytest.approx(reward, rel=1e-12, abs=1e-12)
            assert infos[agent]["termination_reason"] is None


def test_pickle_round_trip():
    env = CarryParallelEnv(**FAST)
    env.reset(seed=5)
    clone = pickle.loads(pickle.dumps(env))
    a, _ = env.reset(seed=9)
    b, _ = clone.reset(seed=9)
    for agent in a:
        np.testing.assert_array_equal(a[agent], b[agent])
    zero = {agent: np.zeros(ACTION_SIZE) for agent in env.agents}
    np.testing.assert_array_equal(
        env.step(zero)[0]["humanoid_1"], clone.step(zero)[0]["humanoid_1"]
    )


@pytest.fixture(scope="module")
def live_env():
    env = CarryParallelEnv(**FAST)
    env.reset(seed=0)
    return env


def _zero(env):
    return {a: np.zeros(ACTION_SIZE) for a in env.agents}


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (
            lambda a: a.pop("humanoid_1"),
            "actions must have exactly the live agents ['humanoid_0', 'humanoid_1'] as keys; "
            "missing ['humanoid_1'], unexpected []",
        ),
        (
            lambda a: a.update(humanoid_7=np.zeros(22)),
            "actions must have exactly the live agents ['humanoid_0', 'humanoid_1'] as keys; "
            "missing [], unexpected ['humanoid_7']",
        ),
        (
            lambda a: a.update(humanoid_0=np.zeros(20)),
            "actions must have shape (22,) (the action of humanoid_0), got (20,)",
        ),
        (
            lambda a: a["humanoid_1"].__setitem__(3, np.nan),
            "actions (the action of humanoid_1) have NaN or inf at indices [3] (first 5); "
            "actions must be finite numbers in [-1, 1]",
        ),
        (
            lambda a: a["humanoid_0"].__setitem__(20, np.inf),
            "actions (the action of humanoid_0) have NaN or inf at indices [20] (first 5); "
            "actions must be finite numbers in [-1, 1]",
        ),
        (
            lambda a: a.update(humanoid_0="fast"),
            "actions must be a numeric array of shape (22,) (the action of humanoid_0): could "
            "not convert string to float: 'fast'",
        ),
    ],
)
def test_bad_actions_raise(live_env, mutate, message):
    actions = _zero(live_env)
    mutate(actions)
    with pytest.raises(InvalidActionError) as error:
        live_env.step(actions)
    assert str(error.value) == message


def test_actions_must_be_a_dict(live_env):
    with pytest.raises(InvalidActionError, match=r"actions must be a dict"):
        live_env.step(np.zeros(42))


def test_out_of_range_clip_and_error():
    clip = CarryParallelEnv(**FAST)
    big = {a: np.full(ACTION_SIZE, 5.0) for a in clip.possible_agents}
    one = {a: np.ones(ACTION_SIZE) for a in clip.possible_agents}
    clip.reset(seed=2)
    after_big = clip.step(big)
    clip.reset(seed=2)
    after_one = clip.step(one)
    for agent in clip.possible_agents:
        np.testing.assert_array_equal(after_big[0][agent], after_one[0][agent])
        assert after_big[1][agent] == after_one[1][agent]
    strict = CarryParallelEnv(out_of_range="error", **FAST)
    strict.reset(seed=2)
    actions = _zero(strict)
    actions["humanoid_1"][[2, 5]] = [1.5, -1.01]
    with pytest.raises(InvalidActionError) as error:
        strict.step(actions)
    assert str(error.value) == (
        "actions (the action of humanoid_1) are outside [-1, 1] at indices [2, 5] (first 5; "
        "max |a| = 1.5); scale them into [-1, 1] or use out_of_range='clip'"
    )


def test_action_scaling():
    env = CarryParallelEnv(hand_position_bound=0.01, internal_force_bound=4.0, **FAST)
    scale = env.action_scale
    assert scale[ACTION_STRUCTURE["right_hand_position"]].tolist() == [0.01] * 3
    assert scale[ACTION_STRUCTURE["internal_force"]].tolist() == [4.0] * 3
    assert scale[ACTION_STRUCTURE["footstep_yaw"]].tolist() == [0.1]
    per_axis = CarryParallelEnv(hand_position_bound=(1e-3, 2e-3, 3e-4), **FAST).action_scale
    assert per_axis[ACTION_STRUCTURE["left_hand_position"]].tolist() == [1e-3, 2e-3, 3e-4]


def test_truncation_at_max_cycles_and_step_after_end():
    env = CarryParallelEnv(decision_period=0.005, max_cycles=3)
    env.reset(seed=0)
    for k in range(3):
        _, _, terminations, truncations, _ = env.step(_zero(env))
        assert not any(terminations.values())
        assert all(truncations.values()) == (k == 2)
    assert env.agents == []
    with pytest.raises(RuntimeError, match=r"call reset\(\) first"):
        env.step({})


def test_grasp_overload_terminates_with_reason():
    env = CarryParallelEnv(max_internal_force=1.0, **FAST)
    env.reset(seed=0)
    _, _, terminations, _, infos = env.step(_zero(env))
    assert all(terminations.values())
    assert infos["humanoid_0"]["termination_reason"] == "grasp_overload"
    assert env.agents == []


def test_state():
    env = CarryParallelEnv(**FAST)
    env.reset(seed=0)
    state = env.state()
    assert state.dtype == np.float32 and env.state_space.contains(state)
    model = env.core.model
    np.testing.assert_allclose(state[: model.nq], env.core.data.qpos, rtol=1e-6)
    mass = state[model.nq + model.nv + 4]
    assert mass == pytest.approx(model.body_mass[env.core.object_body], rel=1e-6)


@pytest.mark.parametrize("controller", ["position_only", "leader_follower"])
def test_other_controllers_step(controller):
    env = CarryParallelEnv(controller=controller, **FAST)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    obs, rewards, *_ = env.step(_random_actions(env, rng))
    assert all(np.isfinite(r) for r in rewards.values())
    assert all(np.all(np.isfinite(o)) for o in obs.values())


@pytest.mark.skipif(
    os.environ.get("COOP_ENVS_SLOW") != "1", reason="slow (~30 s): set COOP_ENVS_SLOW=1"
)
def test_5000_random_steps_with_resets():
    env = CarryParallelEnv(decision_period=0.005, max_cycles=40, grasp_offset=0.002)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    resets, reasons = 0, set()
    for _ in range(5000):
        if not env.agents:
            env.reset()
            resets += 1
        obs, rewards, _, _, infos = env.step(_random_actions(env, rng))
        reasons.add(infos["humanoid_0"]["termination_reason"])
        for agent in obs:
            assert np.all(np.isfinite(obs[agent])) and np.isfinite(rewards[agent])
            assert env.observation_space(agent).contains(obs[agent])
        assert np.all(np.isfinite(env.state()))
    assert resets >= 5000 // 40 - 1
    documented = ("grasp_overload", "fall: humanoid_", "unstable: ")
    assert all(r is None or r.startswith(documented) for r in reasons), reasons


def test_unstable_physics_terminates_without_nan_escaping():
    env = CarryParallelEnv(**FAST)
    env.reset(seed=0)
    env.core.data.qvel[:] = 1e30  # blows the integrator up within the first substep
    obs, rewards, terminations, _, infos = env.step(_zero(env))
    assert all(terminations.values())
    assert infos["humanoid_0"]["termination_reason"].startswith("unstable: ")
    for agent in obs:
        assert np.all(np.isfinite(obs[agent])) and np.isfinite(rewards[agent])
    assert np.all(np.isfinite(env.state()))
    obs, _ = env.reset(seed=0)  # and the env resets cleanly
    assert all(np.all(np.isfinite(o)) for o in obs.values())
