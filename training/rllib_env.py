"""``carry_v1`` as the RLlib backend's env runners step it (:mod:`training.rllib_backend`).

Two forms, by the ``rllib.critic`` key:

- ``local`` (independent PPO, each agent's critic reads that agent's observation): RLlib's own
  ``ParallelPettingZooEnv`` around ``carry_v1.parallel_env``; each agent's observation is its
  ``Box`` of ``carry_v1``.
- ``central`` (MAPPO, the critic reads the team's global state): :class:`StateObservationEnv`,
  the same wrapper with the env's ``state()`` appended to each agent's observation::

      [the agent's own observation (obs_size entries) | parallel_env.state()]

  ``state()`` is taken after the same reset or step as the observation (all qpos and qvel,
  the object reference, the time, the real object mass, the push acting; its
  ``state_space``), the same array for every agent. The policy of
  :class:`training.rllib_module.ResidualPPOModule` reads only the first ``obs_size`` entries,
  its value function only the rest. RLlib's PPO learner, its GAE connector and its
  ``MeanStdFilter`` work on this ``Box`` as they are (the filter's statistics are per entry,
  so the observation part is normalised exactly as under ``local``).

  One flat ``Box`` rather than a ``Dict({"obs", "state"})``: in ray 2.61 the multi-agent
  ``MeanStdFilter`` fails on ``Dict`` observations (its output space and its filter shape are
  built wrongly for nested spaces).

This module imports ray; only the RLlib backend imports it (its env runners import it by name).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

__all__ = ["CRITIC_ENVS", "StateObservationEnv", "make_env", "make_state_env", "sizes"]


class StateObservationEnv(ParallelPettingZooEnv):
    """``ParallelPettingZooEnv`` whose agents observe ``[own observation | env.state()]``
    (module docstring). ``env`` is a PettingZoo parallel env with ``state()`` and
    ``state_space``."""

    def __init__(self, env) -> None:
        super().__init__(env)
        state = env.state_space
        self.observation_space = gym.spaces.Dict(
            {
                agent: gym.spaces.Box(
                    np.concatenate([space.low, state.low]).astype(np.float32),
                    np.concatenate([space.high, state.high]).astype(np.float32),
                    dtype=np.float32,
                )
                for agent, space in self.observation_space.items()
            }
        )

    def _with_state(self, observations: dict) -> dict:
        state = self.par_env.state()
        return {
            agent: np.concatenate([obs, state]).astype(np.float32)
            for agent, obs in observations.items()
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        observations, infos = super().reset(seed=seed, options=options)
        return self._with_state(observations), infos

    def step(self, action_dict):
        observations, rewards, terminateds, truncateds, infos = super().step(action_dict)
        return self._with_state(observations), rewards, terminateds, truncateds, infos


def make_env(env_config: dict) -> ParallelPettingZooEnv:
    """``critic: local``: ``carry_v1.parallel_env(**env_config)`` in ``ParallelPettingZooEnv``."""
    from coop_envs.carry_v1 import parallel_env

    return ParallelPettingZooEnv(parallel_env(**env_config))


def make_state_env(env_config: dict) -> StateObservationEnv:
    """``critic: central``: ``carry_v1.parallel_env(**env_config)`` in
    :class:`StateObservationEnv`."""
    from coop_envs.carry_v1 import parallel_env

    return StateObservationEnv(parallel_env(**env_config))


def sizes(env_config: dict) -> tuple[int, int]:
    """(an agent's observation size, the state's size) of
    ``carry_v1.parallel_env(**env_config)``."""
    from coop_envs.carry_v1 import parallel_env

    env = parallel_env(**env_config)
    try:
        agent = env.possible_agents[0]
        return int(env.observation_space(agent).shape[0]), int(env.state_space.shape[0])
    finally:
        env.close()


CRITIC_ENVS = {
    "local": ("coop_envs_carry_v1", make_env),
    "central": ("coop_envs_carry_v1_state", make_state_env),
}
"""``rllib.critic`` → (the name registered with Ray Tune, the env creator)."""
