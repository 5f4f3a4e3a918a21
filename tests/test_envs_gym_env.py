"""The Gymnasium view: registration, kwargs forwarding, Gymnasium's and SB3's env checkers."""

import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import coop_envs
from coop_envs.envs.gym_env import CoopCarryEnv
from coop_envs.envs.observations import observation_size
from coop_envs.envs.parallel_env import InvalidActionError
from coop_envs.envs.rewards import TERMS

FAST = {"decision_period": 0.005, "max_cycles": 6}

# A stale editable install can map ``coop_envs`` to a namespace package, so that its
# ``__init__`` (which registers the ids) never runs; a fresh ``pip install -e .`` fixes it.
registered = pytest.mark.skipif(
    getattr(coop_envs, "__file__", None) is None,
    reason="coop_envs imported as a namespace package (stale editable install): reinstall",
)


@registered
def test_registration_is_lazy():
    code = "import sys, coop_envs; print('mujoco' in sys.modules, 'pinocchio' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
    assert gym.spec("coop_envs/CoopCarry-v1").kwargs == {"n_robots": 2}
    assert gym.spec("coop_envs/CoopCarry4-v1").kwargs == {"n_robots": 4}


@registered
@pytest.mark.parametrize(
    ("env_id", "n"), [("coop_envs/CoopCarry-v1", 2), ("coop_envs/CoopCarry4-v1", 4)]
)
def test_make_forwards_kwargs(env_id, n):
    env = gym.make(env_id, **FAST)
    assert env.unwrapped.parallel.config.decision_period == 0.005
    assert env.action_space.shape == (22 * n,)
    assert env.observation_space.shape == (observation_size(n) * n,)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = env.step(np.zeros(22 * n, dtype=np.float32))
    assert sum(info[f"reward_{k}"] for k in TERMS) == pytest.approx(reward, abs=1e-12)
    assert not terminated and not truncated


def test_gymnasium_check_env():
    check_env(CoopCarryEnv(**FAST), skip_render_check=True)


def test_sb3_check_env():
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3.check_env(CoopCarryEnv(**FAST), warn=True)


def test_observation_structure_and_split():
    env = CoopCarryEnv(**FAST)
    obs, _ = env.reset(seed=3)
    inner = env.parallel.core
    joints = obs[env.observation_structure["humanoid_1/joint_pos"]]
    np.testing.assert_allclose(joints, inner.reading.joint_pos[1], rtol=1e-6)
    with pytest.raises(InvalidActionError, match=r"action must have shape \(44,\)"):
        env.step(np.zeros(22))


def test_truncation_and_pickle():
    env = CoopCarryEnv(decision_period=0.005, max_cycles=2)
    env.reset(seed=0)
    assert env.step(env.action_space.sample())[3] is False
    assert env.step(env.action_space.sample())[3] is True
    with pytest.raises(RuntimeError, match=r"call reset\(\) first"):
        env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(env.reset(seed=1)[0], clone.reset(seed=1)[0])
