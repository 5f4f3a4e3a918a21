"""gymnasium.make_vec of the carrying ids: a VectorEnv over one CarryBatch, seeded as Gymnasium's
vector envs are (team i ← seed s + i), with the three autoreset modes."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import coop_envs  # noqa: F401  (registers the ids)
from coop_envs.envs.batch import InvalidActionError
from coop_envs.envs.config import EnvConfigError
from coop_envs.envs.gym_env import CoopCarryEnv
from coop_envs.envs.vector_env import CoopCarryVectorEnv

FAST = {"decision_period": 0.01, "max_cycles": 2}


def test_make_vec_returns_the_batched_vector_env_for_both_ids():
    for env_id, n in (("coop_envs/CoopCarry-v1", 2), ("coop_envs/CoopCarry4-v1", 4)):
        envs = gymnasium.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
        assert isinstance(envs, CoopCarryVectorEnv) and envs.num_envs == 2
        single = CoopCarryEnv(n_robots=n)
        assert envs.single_observation_space == single.observation_space
        assert envs.single_action_space == single.action_space
        assert envs.action_space.shape == (2, 22 * n)
        assert envs.observation_space.shape == (2, single.observation_space.shape[0])
        envs.close()


def test_team_i_follows_the_single_env_reset_with_seed_s_plus_i():
    envs = gymnasium.make_vec(
        "coop_envs/CoopCarry-v1", num_envs=3, max_cycles=3, decision_period=0.01
    )
    actions = np.random.default_rng(1).uniform(-1, 1, (3, 3, 44)).astype(np.float32)
    obs, _ = envs.reset(seed=20)
    series = [(obs, None, None)]
    for a in actions:
        obs, reward, _, truncated, infos = envs.step(a)
        series.append((obs, reward, infos))
    envs.close()
    single = CoopCarryEnv(max_cycles=3, decision_period=0.01)
    for i in (0, 2):
        obs, _ = single.reset(seed=20 + i)
        np.testing.assert_array_equal(series[0][0][i], obs)
        for k, a in enumerate(actions):
            obs, reward, _, truncated, info = single.step(a[i])
            vec_obs, vec_reward, vec_infos = series[k + 1]
            np.testing.assert_array_equal(vec_obs[i], obs)
            assert vec_reward[i] == reward
            assert vec_infos["reward_tracking"][i] == info["reward_tracking"]
            assert vec_infos["time"][i] == info["time"]
    assert truncated  # the third step reached max_cycles


def _continued_reset_obs(seed: int) -> np.ndarray:
    """A single env's second episode's first observation (its generator went on)."""
    single = CoopCarryEnv(**FAST)
    single.reset(seed=seed)
    return single.reset()[0]


def test_next_step_autoreset_ignores_the_action_and_returns_the_reset():
    envs = CoopCarryVectorEnv(2, **FAST)
    mode = envs.metadata["autoreset_mode"]
    assert getattr(mode, "name", mode).lower() == "next_step"
    envs.reset(seed=4)
    zero = np.zeros((2, 44))
    envs.step(zero)
    _, _, terminated, truncated, _ = envs.step(zero)
    assert truncated.all() and not terminated.any()
    obs, reward, terminated, truncated, infos = envs.step(np.ones((2, 44)))
    assert reward.tolist() == [0.0, 0.0] and not (terminated | truncated).any()
    assert "reward_tracking" not in infos
    np.testing.assert_array_equal(obs[1], _continued_reset_obs(5))
    envs.close()


def test_same_step_autoreset_reports_the_final_observation():
    envs = CoopCarryVectorEnv(2, autoreset_mode="same_step", **FAST)
    envs.reset(seed=4)
    zero = np.zeros((2, 44))
    envs.step(zero)
    obs, _, _, truncated, infos = envs.step(zero)
    assert truncated.all() and infos["_final_obs"].all()
    assert infos["final_info"][0]["termination_reason"] is None
    np.testing.assert_array_equal(obs[0], _continued_reset_obs(4))
    assert not np.array_equal(infos["final_obs"][0], obs[0])
    envs.close()


def test_disabled_autoreset_needs_a_reset_mask():
    envs = CoopCarryVectorEnv(2, autoreset_mode="disabled", **{**FAST, "max_cycles": 1})
    first, _ = envs.reset(seed=0)
    envs.step(np.zeros((2, 44)))
    with pytest.raises(RuntimeError, match=r"teams \[0, 1\] ended their episode"):
        envs.step(np.zeros((2, 44)))
    envs.reset(options={"reset_mask": np.array([True, False])})
    with pytest.raises(RuntimeError, match=r"teams \[1\] ended"):
        envs.step(np.zeros((2, 44)))
    envs.reset(seed=0, options={"reset_mask": np.array([False, True])})
    np.testing.assert_array_equal(envs.step(np.zeros((2, 44)))[0].shape, (2, first.shape[1]))
    envs.close()


@pytest.mark.filterwarnings("error::pytest.PytestUnraisableExceptionWarning")
def test_bad_arguments_are_refused_with_what_is_valid():
    with pytest.raises(EnvConfigError, match="num_envs must be an integer ≥ 1, got 0"):
        CoopCarryVectorEnv(0)
    with pytest.raises(EnvConfigError, match="autoreset_mode must be one of"):
        CoopCarryVectorEnv(1, autoreset_mode="sometimes")
    with pytest.raises(EnvConfigError, match="does not render"):
        CoopCarryVectorEnv(1, render_mode="rgb_array")
    envs = CoopCarryVectorEnv(2, **FAST)
    envs.reset(seed=0)
    with pytest.raises(InvalidActionError, match=r"shape \(2, 44\)"):
        envs.step(np.zeros((2, 22)))
    with pytest.raises(ValueError, match="a list of 2 seeds"):
        envs.reset(seed=[1, 2, 3])
    envs.close()
