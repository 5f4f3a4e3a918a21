"""``coop_envs/DualArmShake-v0``: the same checks as the carry environment."""

import gymnasium
import numpy as np
import pytest

import coop_envs  # noqa: F401  (registers the ids)
from coop_envs.dualarm.env import ActionError, DualArmShakeEnv


@pytest.fixture
def env():
    environment = gymnasium.make("coop_envs/DualArmShake-v0", periods_per_step=2).unwrapped
    yield environment
    environment.close()


def test_gymnasium_check_env(env):
    from gymnasium.utils.env_checker import check_env

    check_env(env, skip_render_check=True)


def test_sb3_check_env(env):
    from stable_baselines3.common.env_checker import check_env

    check_env(env, warn=True)


def test_same_seed_same_trajectory():
    runs = []
    for _ in range(2):
        environment = DualArmShakeEnv(periods_per_step=2)
        obs, _ = environment.reset(seed=3)
        trace = [obs]
        for k in range(3):
            action = np.full(7, 0.1 * k, dtype=np.float32)
            trace.append(environment.step(action)[0])
        runs.append(np.array(trace))
    assert np.array_equal(runs[0], runs[1])


def test_reward_terms_sum_to_the_reward(env):
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(7, dtype=np.float32))
    terms = [v for k, v in info.items() if k.startswith("reward_")]
    assert reward == pytest.approx(sum(terms))
    assert {"reward_slip", "reward_cone", "reward_tracking", "reward_zmp"} <= set(info)


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.zeros(6), r"action must have shape \(7,\), got \(6,\)"),
        (np.full(7, np.nan), "action must be finite"),
        (np.full(7, 1.5), r"action must lie in \[-1, 1\]"),
    ],
)
def test_bad_actions_are_refused(env, action, message):
    env.reset(seed=0)
    with pytest.raises(ActionError, match=message):
        env.step(action)


def test_instability_is_detected_and_no_nan_is_passed_on(env):
    obs, _ = env.reset(seed=0)
    env._episode.data.qvel[:] = 1e12  # blow the physics up
    obs, reward, terminated, _, info = env.step(np.zeros(7, dtype=np.float32))
    assert terminated
    assert info["end_reason"] is not None and info["end_reason"] != "dropped"
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_zero_action_is_the_analytic_controller():
    from coop_envs.dualarm.episode import EpisodeConfig, ShakeEpisode

    environment = DualArmShakeEnv(periods_per_step=5)
    _, info = environment.reset(seed=1)
    environment.step(np.zeros(7, dtype=np.float32))
    reference = ShakeEpisode(
        EpisodeConfig(
            seed=info["episode_seed"],
            trajectory=environment._config.trajectory,
            scene=environment._config.scene,
        )
    )
    for _ in range(5):
        reference.period()
    assert np.array_equal(reference.data.qpos, environment._episode.data.qpos)
