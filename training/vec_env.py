"""Parameter sharing for Stable-Baselines3: every agent is one slot of an SB3
:class:`~stable_baselines3.common.vec_env.VecEnv`, over several copies (in subprocesses, one
per copy, or in this process).

A copy is either a batch of B carrying teams (:class:`TeamSlots` over one
:class:`~coop_envs.envs.batch.CarryBatch`: ``B · n`` slots, team j's agent i at slot
``j · n + i``; :func:`carry_vec_env`, what ``training.train`` uses) or any PettingZoo
ParallelEnv (:class:`AgentSlots`: its agents, in ``possible_agents`` order;
:class:`ParallelEnvVecEnv`). Copy c's slots follow copy c − 1's. What SB3 needs and SuperSuit
does not give:

* **truncation stays distinct from termination**: when a copy's episode ends, each of its slots
  gets ``done = terminated or truncated``, ``info["TimeLimit.truncated"] = truncated and not
  terminated`` and ``info["terminal_observation"]`` (the last observation before the automatic
  reset), so PPO bootstraps on time-outs and not on falls;
* **seeding through SB3's** :meth:`seed`: ``seed(s)`` makes the next :meth:`reset` reset team
  ``k`` (counting the teams of all copies in slot order; a ParallelEnv is one team) with seed
  ``s + k``, as Gymnasium's vector environments do; later automatic resets continue each team's
  own generator, so a run is reproducible from ``s``.

The agents of a team must end their episode together (as ``carry_v1``'s do): an agent that
leaves alone raises :class:`AgentSetError`, since SB3 slots cannot be left empty.

:class:`ActionMapVecEnv` maps the policy's output to the environment's action: a subset of
the 22 components, plus a fixed prior residual per agent (:mod:`training.action_map`).
"""

from __future__ import annotations

import contextlib
import functools
import multiprocessing as mp
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from coop_envs.envs.batch import CarryBatch, unit_actions
from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.observations import observation_bounds
from training.action_map import expand_actions

__all__ = [
    "ActionMapVecEnv",
    "AgentSetError",
    "AgentSlots",
    "ParallelEnvVecEnv",
    "SlotsVecEnv",
    "TeamSlots",
    "carry_vec_env",
]


class AgentSetError(RuntimeError):
    """The live agents of a copy are not all its possible agents (an agent ended alone)."""


class AgentSlots:
    """One ParallelEnv seen as ``n_agents`` slots with automatic reset (used in a worker process
    or in place); one team."""

    n_teams = 1

    def __init__(self, env_fn: Callable[[], Any]) -> None:
        self.env = env_fn()
        self.agents = list(self.env.possible_agents)
        self.n_agents = self.n_slots = len(self.agents)
        self.observation_space = self.env.observation_space(self.agents[0])
        self.action_space = self.env.action_space(self.agents[0])

    def reset(self, seeds: Sequence[int | None] = (None,)) -> tuple[np.ndarray, list[dict]]:
        observations, infos = self.env.reset(seed=seeds[0])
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


class TeamSlots:
    """A :class:`~coop_envs.envs.batch.CarryBatch` of ``teams`` carrying teams seen as
    ``teams · n`` slots (team j's agent i at slot ``j · n + i``) with automatic reset.

    Args:
        env_kwargs: the carrying environment's keyword arguments (``EnvConfig`` fields;
            ``render_mode`` must be None).
        teams: B ≥ 1.
        threads: threads that advance the teams' physics (``CarryBatch``).

    Each slot's info holds what ``carry_v1`` gives its agent
    (:meth:`~coop_envs.envs.batch.BatchStep.agent_info`).
    """

    def __init__(self, env_kwargs: dict, teams: int, threads: int = 1) -> None:
        config = EnvConfig.from_kwargs(**env_kwargs)
        if config.render_mode is not None:
            raise ValueError("TeamSlots does not render: leave render_mode out of env_kwargs")
        self.env = self.batch = CarryBatch(config, teams, threads=threads)
        self.n_teams = teams
        self.n_agents = n = config.n_robots
        self.n_slots = teams * n
        low, high = observation_bounds(n, config.version, config.robot)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE,), dtype=np.float32)
        self._layout = f"{teams} teams × {n} agents as slots, {ACTION_SIZE} components each"

    def reset(self, seeds: Sequence[int | None] | None = None) -> tuple[np.ndarray, list[dict]]:
        seeds = [None] * self.n_teams if seeds is None else list(seeds)
        obs = self.batch.reset(range(self.n_teams), seeds)
        return obs.reshape(self.n_slots, -1), [{} for _ in range(self.n_slots)]

    def step(self, actions: np.ndarray):
        """Step with (teams · n, 22) actions; returns the slots' obs, rewards, dones and infos,
        each ended team reset (``terminal_observation``, ``TimeLimit.truncated``)."""
        B, n = self.n_teams, self.n_agents
        clipped = unit_actions(
            actions, self.batch.config, (self.n_slots, ACTION_SIZE), self._layout
        )
        out = self.batch.step(clipped.reshape(B, n, ACTION_SIZE))
        obs = out.observations.reshape(self.n_slots, -1)
        reward = out.rewards.reshape(-1).astype(np.float32)
        ended = out.terminated | out.truncated
        done = np.repeat(ended, n)
        infos = [out.agent_info(b, i) for b in range(B) for i in range(n)]
        restarted = np.flatnonzero(ended).tolist()
        if restarted:
            fresh = self.batch.reset(restarted)
            for q, b in enumerate(restarted):
                truncated = bool(out.truncated[b] and not out.terminated[b])
                for i in range(n):
                    info = infos[b * n + i]
                    info["terminal_observation"] = obs[b * n + i].copy()
                    info["TimeLimit.truncated"] = truncated
                    info["reset_info"] = {}
                obs[b * n : (b + 1) * n] = fresh[q]
        return obs, reward, done, infos

    def close(self) -> None:
        self.batch.close()


_BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _one_blas_thread_in_children() -> Iterator[None]:
    """Processes started inside run their BLAS on one thread unless the user set the variables:
    the controller's matrices are small (6–70 rows), where OpenBLAS's threads cost CPU time and
    ``n_envs`` workers on as many cores would oversubscribe them (docs/design.md, "Speed")."""
    saved = {k: os.environ.get(k) for k in _BLAS_THREADS}
    for key in _BLAS_THREADS:
        os.environ.setdefault(key, "1")
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _worker(remote, parent_remote, slots_fn) -> None:
    parent_remote.close()
    slots = None
    try:
        slots = slots_fn()
        remote.send(
            ("ok", (slots.n_slots, slots.n_teams, slots.observation_space, slots.action_space))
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

    def __init__(self, slots_fn) -> None:
        self.slots = slots_fn()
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


class SlotsVecEnv(VecEnv):
    """Copies of slots (:class:`TeamSlots` or :class:`AgentSlots`) as one SB3 VecEnv of
    ``n_copies · slots per copy`` slots (module docstring).

    Args:
        slot_fns: one callable per copy returning its slots (picklable when ``subprocess``;
            the copies must have the same number of slots and teams, and the same spaces).
        subprocess: run each copy in its own process (``start_method``, default ``"spawn"``,
            which MuJoCo and torch tolerate) instead of in this one.
    """

    def __init__(
        self,
        slot_fns: Sequence[Callable[[], Any]],
        subprocess: bool = True,
        start_method: str = "spawn",
    ) -> None:
        if len(slot_fns) == 0:
            raise ValueError("env_fns must hold at least one environment constructor")
        self.subprocess = subprocess
        self.closed = False
        self._waiting = False
        if subprocess:
            context = mp.get_context(start_method)
            self._remotes, self._processes = [], []
            for slots_fn in slot_fns:
                remote, work_remote = context.Pipe()
                process = context.Process(
                    target=_worker, args=(work_remote, remote, slots_fn), daemon=True
                )
                with _one_blas_thread_in_children():
                    process.start()
                work_remote.close()
                self._remotes.append(remote)
                self._processes.append(process)
            specs = [self._receive(r) for r in self._remotes]
        else:
            self._remotes = [_InProcess(fn) for fn in slot_fns]
            self._processes = []
            specs = [
                (r.slots.n_slots, r.slots.n_teams, r.slots.observation_space, r.slots.action_space)
                for r in self._remotes
            ]
        for spec in specs[1:]:
            if spec != specs[0]:
                raise ValueError(
                    "all environment copies must have the same number of slots and teams and "
                    f"the same spaces; got {specs[0]} and {spec}"
                )
        n_slots, n_teams, observation_space, action_space = specs[0]
        self.n_copies = len(slot_fns)
        self.slots_per_copy = n_slots
        self.teams_per_copy = n_teams
        self.n_agents = n_slots // n_teams  # slots per team
        self._copy_seeds: list[list[int | None]] = [[None] * n_teams] * self.n_copies
        super().__init__(self.n_copies * n_slots, observation_space, action_space)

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
            copies.append(slot // self.slots_per_copy)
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
        """Team ``k`` (all copies' teams in slot order) resets with ``seed + k`` at the next
        :meth:`reset` (None: a fresh random ``seed``); returns the seed of each slot."""
        if seed is None:
            seed = int(np.random.default_rng().integers(2**31 - 1))
        B = self.teams_per_copy
        self._copy_seeds = [[seed + c * B + j for j in range(B)] for c in range(self.n_copies)]
        return [s for seeds in self._copy_seeds for s in seeds for _ in range(self.n_agents)]

    def reset(self) -> np.ndarray:
        results = self._broadcast("reset", self._copy_seeds)
        self._copy_seeds = [[None] * self.teams_per_copy] * self.n_copies
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [info for _, infos in results for info in infos]
        return np.concatenate([obs for obs, _ in results])  # (num_envs, obs)

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions).reshape(self.n_copies, self.slots_per_copy, -1)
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


class ParallelEnvVecEnv(SlotsVecEnv):
    """PettingZoo ParallelEnv copies as one SB3 VecEnv of ``n_copies · n_agents`` slots.

    Args:
        env_fns: one callable per copy returning a fresh ParallelEnv (picklable when
            ``subprocess``; the copies must share the agents' observation and action spaces).
        subprocess, start_method: as :class:`SlotsVecEnv`.
    """

    def __init__(
        self,
        env_fns: Sequence[Callable[[], Any]],
        subprocess: bool = True,
        start_method: str = "spawn",
    ) -> None:
        slot_fns = [functools.partial(AgentSlots, fn) for fn in env_fns]
        super().__init__(slot_fns, subprocess=subprocess, start_method=start_method)


def carry_vec_env(
    env_kwargs: dict,
    n_processes: int = 1,
    teams: int = 1,
    threads: int = 1,
    subprocess: bool = True,
) -> SlotsVecEnv:
    """The carrying task for SB3: ``n_processes`` copies (subprocesses unless ``subprocess`` is
    false) of a :class:`TeamSlots` batch of ``teams`` teams each; ``n_processes · teams · n``
    slots. Team k (in slot order) resets with ``s + k`` after ``seed(s)``."""
    for name, value in (("n_processes", n_processes), ("teams", teams), ("threads", threads)):
        if not isinstance(value, int) or isinstance(value, bool) or value < 1:
            raise ValueError(f"{name} must be an integer ≥ 1, got {value!r}")
    slots_fn = functools.partial(TeamSlots, dict(env_kwargs), teams, threads)
    return SlotsVecEnv([slots_fn] * n_processes, subprocess=subprocess)


class ActionMapVecEnv(VecEnvWrapper):
    """An SB3 vectorised carrying environment whose policy outputs ``components`` only (None:
    all 22) and whose agents get ``prior`` ((n_agents, 22) unit actions, or None) added:
    :func:`training.action_map.expand_actions`, slot ``j·n + i`` being team j's agent i."""

    def __init__(
        self, venv, components: tuple[int, ...] | None, prior: np.ndarray | None = None
    ) -> None:
        if venv.action_space.shape != (ACTION_SIZE,):
            raise ValueError(
                f"ActionMapVecEnv wraps an environment with {ACTION_SIZE} action components, "
                f"got action space {venv.action_space}"
            )
        prior = None if prior is None else np.array(prior, dtype=np.float64)
        if prior is not None and (
            prior.ndim != 2 or prior.shape[1] != ACTION_SIZE or venv.num_envs % prior.shape[0]
        ):
            raise ValueError(
                f"the prior must be (n_agents, {ACTION_SIZE}) with n_agents dividing the "
                f"{venv.num_envs} slots, got {prior.shape}"
            )
        self.components = None if components is None else tuple(components)
        self.prior = prior
        width = ACTION_SIZE if self.components is None else len(self.components)
        space = spaces.Box(-1.0, 1.0, (width,), dtype=venv.action_space.dtype)
        super().__init__(venv, action_space=space)

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(expand_actions(actions, self.components, self.prior))

    def step_wait(self):
        return self.venv.step_wait()
