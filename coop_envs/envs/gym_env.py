"""The single-agent centralised Gymnasium view of ``carry_v1`` (ids ``coop_envs/CoopCarry-v1``
and ``coop_envs/CoopCarry4-v1``) and ``carry_v2`` (``coop_envs/CoopCarry-v2``,
``coop_envs/CoopCarry4-v2``: ``version=2``), for single-agent libraries."""

from __future__ import annotations

from typing import ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from coop_envs.envs.config import ACTION_SIZE
from coop_envs.envs.parallel_env import CarryParallelEnv

__all__ = ["CoopCarryEnv"]


class CoopCarryEnv(gym.Env):
    """All humanoids of ``carry_v1`` (or ``carry_v2``, ``version=2``) driven by one agent.

    ## Description
    The environment of :class:`~coop_envs.envs.parallel_env.CarryParallelEnv` (its docstring
    is the full documentation: action table, observation layout, rewards, episode end,
    arguments), seen by one centralised agent.

    ## Action space
    ``Box(-1, 1, (22·n,), float32)``: the agents' actions concatenated in agent order,
    ``humanoid_0`` first (:meth:`split_action` maps back).

    ## Observation space
    ``Box((size·n,), float32)``: the agents' observations concatenated in agent order;
    :attr:`observation_structure` maps ``"humanoid_<i>/<name>"`` to its slice.

    ## Rewards
    The mean of the agents' rewards; ``info["reward_<term>"]`` is the mean of the agents'
    terms, so the terms sum to the reward.

    ## Episode end
    ``terminated`` when the agents terminate (``info["termination_reason"]``), ``truncated``
    at ``max_cycles``.

    ## Arguments
    As ``carry_v1.parallel_env`` (``gymnasium.make(id, **kwargs)`` forwards them).

    ## Version history
    * v2 (``CoopCarry-v2``, ``CoopCarry4-v2``): ``carry_v2``'s observation, reward and
      termination (:mod:`coop_envs.carry_v2`).
    * v1: ``carry_v1``.
    * v0: initial version (removed).
    """

    metadata: ClassVar[dict] = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(self, **kwargs) -> None:
        self._kwargs = dict(kwargs)
        self.parallel = CarryParallelEnv(**kwargs)
        self.render_mode = self.parallel.render_mode
        self.metadata = {**self.metadata, "render_fps": self.parallel.metadata["render_fps"]}
        self.agents = list(self.parallel.possible_agents)
        n = len(self.agents)
        single = self.parallel.observation_space(self.agents[0])
        self.observation_space = spaces.Box(
            np.tile(single.low, n), np.tile(single.high, n), dtype=np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE * n,), dtype=np.float32)
        size = single.shape[0]
        self.observation_structure = {
            f"{agent}/{name}": slice(i * size + s.start, i * size + s.stop)
            for i, agent in enumerate(self.agents)
            for name, s in self.parallel.observation_structure.items()
        }
        self._done = True

    def split_action(self, action) -> dict[str, np.ndarray]:
        """The centralised action as the agents' action dict (shape checked by the adapter)."""
        flat = np.asarray(action, dtype=float)
        if flat.shape != self.action_space.shape:
            from coop_envs.envs.parallel_env import InvalidActionError

            raise InvalidActionError(
                f"action must have shape {self.action_space.shape} (the {len(self.agents)} "
                f"agents' {ACTION_SIZE} components concatenated), got {flat.shape}"
            )
        return {a: flat[i * ACTION_SIZE : (i + 1) * ACTION_SIZE] for i, a in enumerate(self.agents)}

    def _join(self, observations: dict) -> np.ndarray:
        return np.concatenate([observations[a] for a in self.agents]).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        observations, _ = self.parallel.reset(seed=seed, options=options)
        self._done = False
        return self._join(observations), {}

    def step(self, action):
        if self._done:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        observations, rewards, terminations, truncations, infos = self.parallel.step(
            self.split_action(action)
        )
        reward = float(np.mean([rewards[a] for a in self.agents]))
        info = {
            f"reward_{k}": float(np.mean([infos[a][f"reward_{k}"] for a in self.agents]))
            for k in self.parallel.batch.terms
        }
        info["termination_reason"] = infos[self.agents[0]]["termination_reason"]
        info["time"] = infos[self.agents[0]]["time"]
        terminated = any(terminations.values())
        truncated = any(truncations.values())
        self._done = terminated or truncated
        return self._join(observations), reward, terminated, truncated, info

    def state(self) -> np.ndarray:
        """The global state (:meth:`CarryParallelEnv.state`)."""
        return self.parallel.state()

    def render(self):
        return self.parallel.render()

    def close(self) -> None:
        self.parallel.close()

    def __getstate__(self):
        return {"kwargs": self._kwargs, "parallel": self.parallel.__getstate__()}

    def __setstate__(self, state) -> None:
        self.__init__(**state["kwargs"])
        self.parallel.__setstate__(state["parallel"])
