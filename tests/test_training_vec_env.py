"""The parameter-sharing adapter: slots, truncation vs termination, seeding, subprocesses."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from gymnasium import spaces

from coop_envs.carry_v1 import parallel_env
from coop_envs.robot.g1 import source as g1_source
from training.vec_env import AgentSetError, AgentSlots, ParallelEnvVecEnv, carry_vec_env


class CountingEnv:
    """A two-agent ParallelEnv double: the observation is [seed, step, agent index]; it
    terminates after ``terminate_at`` steps, truncates after ``truncate_at``; with ``lone``
    agent 1 leaves alone at the first step."""

    possible_agents = ("a", "b")
    render_mode = None

    def __init__(self, terminate_at=None, truncate_at=3, lone=False) -> None:
        self.terminate_at, self.truncate_at, self.lone = terminate_at, truncate_at, lone
        self.space = spaces.Box(-np.inf, np.inf, (3,), np.float32)
        self.action = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.agents = []
        self.seed = -1
        self.resets = 0

    def observation_space(self, agent):
        return self.space

    def action_space(self, agent):
        return self.action

    def _obs(self):
        return {
            a: np.array([self.seed, self.k, i], np.float32)
            for i, a in enumerate(self.possible_agents)
        }

    def reset(self, seed=None, options=None):
        self.resets += 1
        if seed is not None:
            self.seed = seed
        self.k = 0
        self.agents = list(self.possible_agents)
        return self._obs(), {a: {"reset": self.resets} for a in self.agents}

    def step(self, actions):
        self.k += 1
        terminated = self.terminate_at is not None and self.k >= self.terminate_at
        truncated = not terminated and self.k >= self.truncate_at
        obs = self._obs()
        rewards = {a: float(actions[a][0]) for a in self.agents}
        terms = {a: terminated for a in self.agents}
        truncs = {a: truncated for a in self.agents}
        if self.lone:
            terms["b"] = True
        infos = {a: {} for a in self.agents}
        if terminated or truncated:
            self.agents = []
        elif self.lone:
            self.agents = ["a"]
        return obs, rewards, terms, truncs, infos

    def close(self):
        pass


def _venv(n_copies=2, **kwargs):
    return ParallelEnvVecEnv(
        [functools.partial(CountingEnv, **kwargs)] * n_copies, subprocess=False
    )


def test_slots_are_agents_of_copies_in_order():
    venv = _venv()
    assert venv.num_envs == 4 and venv.n_agents == 2 and venv.n_copies == 2
    venv.seed(10)
    obs = venv.reset()
    np.testing.assert_array_equal(obs[:, 0], [10, 10, 11, 11])  # copy c seeded 10 + c
    np.testing.assert_array_equal(obs[:, 2], [0, 1, 0, 1])  # agent index within its copy
    actions = np.array([[0.1, 0], [0.2, 0], [0.3, 0], [0.4, 0]], np.float32)
    _, rewards, dones, _ = venv.step(actions)
    np.testing.assert_allclose(rewards, [0.1, 0.2, 0.3, 0.4], rtol=1e-6)
    assert rewards.dtype == np.float32 and not dones.any()


def test_truncation_is_not_termination_and_keeps_the_terminal_observation():
    venv = _venv(truncate_at=3)
    venv.seed(0)
    venv.reset()
    actions = np.zeros((4, 2), np.float32)
    for _ in range(2):
        _, _, dones, infos = venv.step(actions)
        assert not dones.any() and all("terminal_observation" not in i for i in infos)
    obs, _, dones, infos = venv.step(actions)
    assert dones.all()
    assert all(info["TimeLimit.truncated"] is True for info in infos)
    for i, info in enumerate(infos):
        np.testing.assert_array_equal(info["terminal_observation"], [i // 2, 3, i % 2])
        assert info["reset_info"] == {"reset": 2}
    np.testing.assert_array_equal(obs[:, 1], 0)  # automatically reset: step counter back to 0
    np.testing.assert_array_equal(obs[:, 0], [0, 0, 1, 1])  # the copy keeps its seed stream


def test_termination_is_not_flagged_as_a_time_limit():
    venv = _venv(terminate_at=2, truncate_at=5)
    venv.reset()
    actions = np.zeros((4, 2), np.float32)
    venv.step(actions)
    _, _, dones, infos = venv.step(actions)
    assert dones.all()
    assert all(info["TimeLimit.truncated"] is False for info in infos)
    assert all("terminal_observation" in info for info in infos)


def test_an_agent_ending_alone_is_rejected():
    venv = _venv(lone=True)
    venv.reset()
    with pytest.raises(AgentSetError) as error:
        venv.step(np.zeros((4, 2), np.float32))
    assert str(error.value) == (
        "agents ['a'] are still live while others ended; parameter sharing needs all agents "
        "to end their episode together"
    )


def test_seed_applies_to_the_next_reset_only():
    venv = _venv()
    assert venv.seed(5) == [5, 5, 6, 6]
    venv.reset()
    obs = venv.reset()  # no new seed: each copy's own generator goes on (double: keeps it)
    np.testing.assert_array_equal(obs[:, 0], [5, 5, 6, 6])
    assert venv.get_attr("resets") == [2, 2, 2, 2]


def test_attributes_and_methods_map_slots_to_copies():
    venv = _venv()
    venv.reset()
    venv.set_attr("truncate_at", 9, indices=[2, 3])
    assert venv.get_attr("truncate_at") == [3, 3, 9, 9]
    assert venv.env_method("action_space", "a", indices=1)[0].shape == (2,)
    assert venv.env_is_wrapped(object) == [False] * 4
    with pytest.raises(IndexError, match=r"slot 4 is outside \[0, 4\)"):
        venv.get_attr("truncate_at", indices=[4])


def test_carry_env_truncates_and_seeds_like_the_raw_env():
    kwargs = {"max_cycles": 3}
    venv = ParallelEnvVecEnv([functools.partial(parallel_env, **kwargs)], subprocess=False)
    venv.seed(7)
    obs = venv.reset()
    reference = parallel_env(**kwargs)
    ref_obs, _ = reference.reset(seed=7)
    np.testing.assert_array_equal(obs, np.stack([ref_obs[a] for a in reference.agents]))
    core = venv.get_attr("core")[0]
    assert core.perturbation.mass_factor == reference.core.perturbation.mass_factor
    zero = np.zeros((2, 22), np.float32)
    for _ in range(3):
        ref_obs, ref_rewards, _, ref_trunc, _ = reference.step(
            {a: np.zeros(22) for a in reference.agents}
        )
        obs, rewards, dones, infos = venv.step(zero)
    assert dones.all() and all(ref_trunc.values())
    assert all(info["TimeLimit.truncated"] for info in infos)
    np.testing.assert_array_equal(
        np.stack([i["terminal_observation"] for i in infos]),
        np.stack([ref_obs[a] for a in ("humanoid_0", "humanoid_1")]),
    )
    np.testing.assert_allclose(rewards, [ref_rewards["humanoid_0"], ref_rewards["humanoid_1"]])


def test_subprocess_copies_match_in_process_ones():
    fns = [functools.partial(parallel_env, max_cycles=2)] * 2
    results = []
    for subprocess in (False, True):
        venv = ParallelEnvVecEnv(fns, subprocess=subprocess)
        venv.seed(3)
        trace = [venv.reset()]
        actions = np.full((4, 22), 0.3, np.float32)
        for _ in range(2):
            obs, rewards, dones, _ = venv.step(actions)
            trace += [obs, rewards, dones]
        venv.close()
        results.append(trace)
    for a, b in zip(*results, strict=True):
        np.testing.assert_array_equal(a, b)


def test_agent_slots_stack_in_possible_agents_order():
    slots = AgentSlots(CountingEnv)
    obs, infos = slots.reset([4])
    assert obs.shape == (2, 3) and infos == [{"reset": 1}, {"reset": 1}]


def test_no_env_constructor_is_an_error():
    with pytest.raises(ValueError, match="env_fns must hold at least one environment constructor"):
        ParallelEnvVecEnv([], subprocess=False)


def test_batched_teams_are_the_copies_of_single_envs_slot_for_slot():
    """carry_vec_env (2 copies × 2 teams) against ParallelEnvVecEnv of 4 single envs, through
    an automatic reset: observations, rewards, dones and terminal infos bit for bit."""
    kwargs = {"max_cycles": 2, "decision_period": 0.01}
    actions = np.random.default_rng(2).uniform(-1, 1, (3, 8, 22)).astype(np.float32)
    batched = carry_vec_env(kwargs, n_processes=2, teams=2, subprocess=False)
    single = ParallelEnvVecEnv([functools.partial(parallel_env, **kwargs)] * 4, subprocess=False)
    assert batched.num_envs == single.num_envs == 8
    assert batched.teams_per_copy == 2 and batched.n_agents == 2
    assert batched.seed(30) == single.seed(30) == [30, 30, 31, 31, 32, 32, 33, 33]
    np.testing.assert_array_equal(batched.reset(), single.reset())
    ended = []
    for a in actions:
        obs_b, rew_b, done_b, infos_b = batched.step(a)
        ended.append(done_b.all())
        obs_s, rew_s, done_s, infos_s = single.step(a)
        np.testing.assert_array_equal(obs_b, obs_s)
        np.testing.assert_array_equal(rew_b, rew_s)
        np.testing.assert_array_equal(done_b, done_s)
        for info_b, info_s in zip(infos_b, infos_s, strict=True):
            assert info_b.keys() == info_s.keys()
            assert info_b["reward_tracking"] == info_s["reward_tracking"]
            if "terminal_observation" in info_s:
                np.testing.assert_array_equal(
                    info_b["terminal_observation"], info_s["terminal_observation"]
                )
                assert info_b["TimeLimit.truncated"] is info_s["TimeLimit.truncated"] is True
    assert ended == [False, True, False]  # the second step ended every team (max_cycles)
    batched.close()
    single.close()


def test_carry_vec_env_refuses_bad_sizes():
    with pytest.raises(ValueError, match="teams must be an integer ≥ 1, got 0"):
        carry_vec_env({}, teams=0, subprocess=False)


@pytest.mark.parametrize("kwargs", [{"version": 2}, {"robot": "g1"}], ids=["carry_v2", "g1"])
def test_batched_slots_take_the_spaces_of_their_version_and_robot(kwargs):
    """The slots' observation space is the single environment's for the same version and
    robot (carry_v2's 174 entries, the G1's 29 joints), and their observations fit it."""
    if kwargs.get("robot") == "g1" and not g1_source.installed():
        pytest.skip("the G1 needs the g1 extra (example-robot-data)")
    kwargs = {"max_cycles": 2, "decision_period": 0.01, **kwargs}
    batched = carry_vec_env(kwargs, n_processes=1, teams=1, subprocess=False)
    single = parallel_env(**kwargs)
    space = single.observation_space(single.possible_agents[0])
    assert batched.observation_space == space
    obs = batched.reset()
    assert obs.shape == (2, *space.shape)
    assert all(space.contains(row) for row in obs)
    batched.close()
    single.close()
