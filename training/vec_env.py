"""Parameter sharing for Stable-Baselines3: every agent of a PettingZoo ParallelEnv is one slot
of an SB3 :class:`~stable_baselines3.common.vec_env.VecEnv`, over several environment copies
(in subprocesses, one per copy, or in this process).

Slot ``c · n_agents + i`` is agent ``i`` (``possible_agents`` order) of copy ``c``. What SB3
needs and SuperSuit does not give:

* **truncation stays distinct from termination**: when a copy's episode ends, each of its slots
  gets ``done = terminated or truncated``, ``info["TimeLimit.truncated"] = truncated and not
  terminated`` and ``info["terminal_observation"]`` (the last observation before the automatic
  reset), so PPO bootstraps on time-outs and not on falls;
* **seeding through SB3's** :meth:`seed`: ``seed(s)`` makes the next :meth:`reset` reset copy
  ``c`` with seed ``s + c``; later automatic resets continue each copy's own generator, so a
  run is reproducible from ``s``.

The agents of a copy must end their episode together (as ``carry_v0``'s do): an agent that
leaves alone raises :class:`AgentSetError`, since SB3 slots cannot be left empty.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

__all__ = ["AgentSetError", "AgentSlots", "ParallelEnvVecEnv"]


class AgentSetError(RuntimeError):
    """The live agents of a copy are not all its possible agents (an agent ended alone)."""


class AgentSlots:
    """One ParallelEnv seen as ``n_agents`` slots with automatic reset (used in a worker process
    or in place)."""

    def __init__(self, env_fn: Callable[[], Any]) -> None:
        self.env = env_fn()
        self.agents = list(self.env.possible_agents)
        self.n_agents = len(self.agents)

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, list[dict]]:
        observations, infos = self.env.reset(seed=seed)
        return self._stack(observations), [dict(infos.get(a, {})) for a in self.agents]

    def _stack(self, observations: dict) -> np.ndarray:
        return np.stack([np.asarray(observations[a]) for a in self.agents])  # (n_agents, obs)

    def step(self, actions: np.ndarray):
        """Step with (n_agents, act) actions; returns stacked obs, rewards, dones and infos, the
        copy reset automatically when its episode ended."""
        if sorted(self.env.agents) != sorted(self.agents):
            raise AgentSetError(
                f"live agents {self.env.agents} differ from possible agents {self.agents}; "
                "parameter sharing needs all agents to end their episode together"
            )
        observations, rewards, terminations, truncations, infos = self.env.step(
            {a: actions[i] for i, a in enumerate(self.agents)}
        )
        obs = self._stack(observations)
        reward = np.array([rewards[a] for a in self.agents], dtype=np.float32)
        terminated = np.array([bool(terminations[a]) for a in self.agents])
        truncated = np.array([bool(truncations[a]) for a in self.agents])
        done = terminated | truncated
        out_infos = [dict(infos.get(a, {})) for a in self.agents]
        if done.any():
            if not done.all() or self.env.agents:
                raise AgentSetError(
                    f"agents {[a for a, d in zip(self.agents, done, strict=True) if not d]} are "
                    "still live while others ended; parameter sharing needs all agents to end "
                    "their episode together"
                )
            for i, info in enumerate(out_infos):
                info["terminal_observation"] = obs[i]
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            obs, reset_infos = self.reset()
            for info, reset_info in zip(out_infos, reset_infos, strict=True):
                info["reset_info"] = reset_info
        return obs, reward, done, out_infos

    def close(self) -> None:
        self.env.close()


def _worker(remote, parent_remote, env_fn) -> None:
    parent_remote.close()
    slots = None
    try:
        slots = AgentSlots(env_fn)
        remote.send(
            (
                "ok",
                (
                    slots.n_agents,
                    slots.env.observation_space(slots.agents[0]),
                    slots.env.action_space(slots.agents[0]),
                ),
            )
        )
        while True:
            command, payload = remote.recv()
            if command == "step":
                remote.send(("ok", slots.step(payload)))
            elif command == "reset":
                remote.send(("ok", slots.reset(payload)))
            elif command == "getattr":
                remote.send(("ok", getattr(slots.env, payload)))
            elif command == "setattr":
                remote.send(("ok", setattr(slots.env, *payload)))
            elif command == "method":
                name, args, kwargs = payload
                remote.send(("ok", getattr(slots.env, name)(*args, **kwargs)))
            elif command == "close":
                slots.close()
                remote.send(("ok", None))
                break
    except EOFError:
        pass
    except Exception as error:  # forwarded to the parent, which re-raises it
        remote.send(("error", error))
    finally:
        remote.close()


class _InProcess:
    """The same protocol as a worker, without the process (for tests and ``n_processes=0``)."""

    def __init__(self, env_fn) -> None:
        self.slots = AgentSlots(env_fn)
        self._result = None

    def send(self, message) -> None:
        command, payload = message
        env = self.slots.env
        if command == "step":
            self._result = self.slots.step(payload)
        elif command == "reset":
            self._result = self.slots.reset(payload)
        elif command == "getattr":
            self._result = getattr(env, payload)
        elif command == "setattr":
            self._result = setattr(env, *payload)
        elif command == "method":
            name, args, kwargs = payload
            self._result = getattr(env, name)(*args, **kwargs)
        elif command == "close":
            self._result = self.slots.close()

    def recv(self):
        return "ok", self._result


class ParallelEnvVecEnv(VecEnv):
    """PettingZoo ParallelEnv copies as one SB3 VecEnv of ``n_copies · n_agents`` slots.

    Args:
        env_fns: one callable per copy returning a fresh ParallelEnv (picklable when
            ``subprocess``; the copies must share the agents' observation and action spaces).
        subprocess: run each copy in its own process (``start_method``, default ``"spawn"``,
            which MuJoCo and torch tolerate) instead of in this one.
    """

    def __init__(
        self,
        env_fns: Sequence[Callable[[], Any]],
        subprocess: bool = True,
        start_method: str = "spawn",
    ) -> None:
        if len(env_fns) == 0:
            raise ValueError("env_fns must hold at least one environment constructor")
        self.subprocess = subprocess
        self.closed = False
        self._waiting = False
        if subprocess:
            context = mp.get_context(start_method)
            self._remotes, self._processes = [], []
            for env_fn in env_fns:
                remote, work_remote = context.Pipe()
                process = context.Process(
                    target=_worker, args=(work_remote, remote, env_fn), daemon=True
                )
                process.start()
                work_remote.close()
                self._remotes.append(remote)
                self._processes.append(process)
            specs = [self._receive(r) for r in self._remotes]
        else:
            self._remotes = [_InProcess(fn) for fn in env_fns]
            self._processes = []
            specs = [
                (
                    r.slots.n_agents,
                    r.slots.env.observation_space(r.slots.agents[0]),
                    r.slots.env.action_space(r.slots.agents[0]),
                )
                for r in self._remotes
            ]
        n_agents, observation_space, action_space = specs[0]
        for spec in specs[1:]:
            if spec[0] != n_agents or spec[1] != observation_space or spec[2] != action_space:
                raise ValueError(
                    "all environment copies must have the same number of agents and the same "
                    f"spaces; got {specs[0]} and {spec}"
                )
        self.n_copies = len(env_fns)
        self.n_agents = n_agents
        self._copy_seeds: list[int | None] = [None] * self.n_copies
        super().__init__(self.n_copies * n_agents, observation_space, action_space)

    # ------------------------------------------------------------------ plumbing
    @staticmethod
    def _receive(remote):
        status, value = remote.recv()
        if status == "error":
            raise value
        return value

    def _broadcast(self, command: str, payloads: Sequence[Any]) -> list[Any]:
        for remote, payload in zip(self._remotes, payloads, strict=True):
            remote.send((command, payload))
        return [self._receive(r) for r in self._remotes]

    def _copies(self, indices) -> list[int]:
        """Copies holding the slots ``indices`` (each copy once, in slot order)."""
        if indices is None:
            slots = range(self.num_envs)
        elif isinstance(indices, int):
            slots = [indices]
        else:
            slots = list(indices)
        copies = []
        for slot in slots:
            if not 0 <= slot < self.num_envs:
                raise IndexError(f"slot {slot} is outside [0, {self.num_envs})")
            copies.append(slot // self.n_agents)
        return copies

    def _query(self, command: str, payload, indices) -> list[Any]:
        copies = self._copies(indices)
        cache = {}
        for c in dict.fromkeys(copies):
            self._remotes[c].send((command, payload))
            cache[c] = self._receive(self._remotes[c])
        return [cache[c] for c in copies]

    # ------------------------------------------------------------------ VecEnv API
    def seed(self, seed: int | None = None) -> list[int | None]:
        """Copy ``c`` resets with ``seed + c`` at the next :meth:`reset` (None: a fresh random
        ``seed``); returns the seed of each slot."""
        if seed is None:
            seed = int(np.random.default_rng().integers(2**31 - 1))
        self._copy_seeds = [seed + c for c in range(self.n_copies)]
        return [s for s in self._copy_seeds for _ in range(self.n_agents)]

    def reset(self) -> np.ndarray:
        results = self._broadcast("reset", self._copy_seeds)
        self._copy_seeds = [None] * self.n_copies
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [info for _, infos in results for info in infos]
        return np.concatenate([obs for obs, _ in results])  # (num_envs, obs)

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions).reshape(self.n_copies, self.n_agents, -1)
        for remote, action in zip(self._remotes, actions, strict=True):
            remote.send(("step", action))
        self._waiting = True

    def step_wait(self):
        results = [self._receive(r) for r in self._remotes]
        self._waiting = False
        obs = np.concatenate([r[0] for r in results])
        rewards = np.concatenate([r[1] for r in results])
        dones = np.concatenate([r[2] for r in results])
        infos = [info for r in results for info in r[3]]
        return obs, rewards, dones, infos

    def close(self) -> None:
        if self.closed:
            return
        if self._waiting:
            for remote in self._remotes:
                self._receive(remote)
        self._broadcast("close", [None] * self.n_copies)
        for process in self._processes:
            process.join(timeout=10)
        self.closed = True

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return self._query("getattr", attr_name, indices)

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        self._query("setattr", (attr_name, value), indices)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        return self._query("method", (method_name, method_args, method_kwargs), indices)

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._copies(indices)]
