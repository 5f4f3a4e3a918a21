"""The carrying environment on the Unitree G1 (``robot="g1"``): the same entry points and the
same PettingZoo, Gymnasium and SB3 checks as ``hrp2_like``'s, on the same controller.

Needs the ``g1`` extra (example-robot-data); CI installs it (.ci/setup)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

from coop_envs import carry_v1, carry_v2
from coop_envs.controllers.carry import CarryConfig
from coop_envs.controllers.walking import WalkingControllerConfig
from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.observations import observation_size, observation_structure
from coop_envs.robot.g1 import source

FAST = {"decision_period": 0.005, "max_cycles": 6, "robot": "g1"}


pytestmark = pytest.mark.skipif(not source.installed(), reason="needs the g1 extra")


def test_the_observation_holds_the_g1_s_29_joints():
    for version in (1, 2):
        structure = observation_structure(2, version, "g1")
        hrp2 = observation_structure(2, version)
        assert structure["joint_pos"].stop - structure["joint_pos"].start == 29
        assert observation_size(2, version, "g1") == observation_size(2, version) + 2
        assert structure.keys() == hrp2.keys()


@pytest.mark.parametrize("module", [carry_v1, carry_v2])
def test_pettingzoo_parallel_api(module):
    env = module.parallel_env(**FAST)
    assert env.observation_space("humanoid_0").shape == (
        observation_size(2, env.core.config.version, "g1"),
    )
    parallel_api_test(env, num_cycles=20)


def test_gymnasium_make_and_check_env():
    env = gym.make("coop_envs/CoopCarry-v1", **FAST)
    assert env.observation_space.shape == (2 * observation_size(2, 1, "g1"),)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    check_env(env.unwrapped, skip_render_check=True)


def test_sb3_check_env():
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3.check_env(gym.make("coop_envs/CoopCarry-v1", **FAST).unwrapped, warn=True)


def test_make_vec_runs_a_batch_of_g1_teams():
    envs = gym.make_vec(
        "coop_envs/CoopCarry-v1", num_envs=2, vectorization_mode="vector_entry_point", **FAST
    )
    obs, _ = envs.reset(seed=3)
    assert obs.shape == (2, 2 * observation_size(2, 1, "g1"))
    for _ in range(3):
        obs, reward, terminated, _, _ = envs.step(np.zeros((2, 44), dtype=np.float32))
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
    assert not terminated.any()
    envs.close()


def test_the_walking_parameters_come_from_the_robot_folder():
    core = CarryCore(EnvConfig(robot="g1"), duration=1.0)
    assert core.carry_config.walking.ankle_damping == 48.0  # robot/g1/constants.WALKING
    assert core.carry_config.walking.posture_weight == 0.0  # the carrying default
    assert core.humanoid.robot.name == "g1" and core.humanoid.nq == 36
    # a team configuration that names no walking configuration still gets the robot's (it got
    # HRP-2's ankle damping of 400 before)
    tuned = CarryCore(
        EnvConfig(robot="g1", carry_config=CarryConfig(symmetry={"wrench_filter": 0.02}))
    )
    assert tuned.carry_config.walking.ankle_damping == 48.0
    assert tuned.carry_config.walking.posture_weight == 0.0
    # one that names it is used as it is
    own = WalkingControllerConfig(ankle_damping=100.0, posture_weight=0.0)
    mine = CarryCore(EnvConfig(robot="g1", carry_config=CarryConfig(walking=own)))
    assert mine.carry_config.walking.ankle_damping == 100.0
