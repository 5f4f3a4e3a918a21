"""The PettingZoo adapter: agent names ↔ robot indices over :class:`~coop_envs.envs.core.
CarryCore` (multiwalker style: the core knows nothing of PettingZoo)."""

from __future__ import annotations

import math
import time
from typing import ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.observations import (
    observation_bounds,
    observation_size,
    observation_structure,
    observe,
)
from coop_envs.envs.rendering import Renderer
from coop_envs.envs.rewards import TERMS, RewardInput, reward_terms
from coop_envs.envs.termination import termination_reason

__all__ = ["ACTION_STRUCTURE", "CarryParallelEnv", "InvalidActionError"]

ACTION_STRUCTURE = {
    "right_hand_position": slice(0, 3),
    "right_hand_rotation": slice(3, 6),
    "left_hand_position": slice(6, 9),
    "left_hand_rotation": slice(9, 12),
    "footstep_position": slice(12, 14),
    "footstep_yaw": slice(14, 15),
    "internal_force": slice(15, 18),
    "internal_moment": slice(18, 21),
}


class InvalidActionError(ValueError):
    """An action dict or vector is malformed; the message says what was wrong and what is valid."""


class CarryParallelEnv(ParallelEnv):
    """Humanoids carrying one box together; each humanoid is an agent that adds a bounded
    residual to the analytic symmetry-type team controller (``carry_v0``).

    ## Description
    Two (or four) HRP-2-class humanoids hold a box with firm grasps (welded hands) and carry it
    along +x at ``speed``. Under the agents sits the analytic team controller of
    :mod:`coop_envs.controllers.carry` (symmetry-type hybrid position/force law on virtual
    sticks, on-line footstep planner, ZMP preview control, whole-body IK) running every
    ``control_period``; the agents act every ``decision_period`` and their residual is held
    (or interpolated) in between. **A zero action reproduces the analytic controller exactly**
    (the trajectory of ``baselines.evaluate.run_carry`` with the same seed and
    ``duration = max_cycles · decision_period``).

    ## Action space
    ``Box(-1, 1, (21,), float32)`` per agent, each component scaled by its bound:

    =====  =================================  ===========================  ========================
    index  residual                           bound (argument)             unit, frame
    =====  =================================  ===========================  ========================
    0–2    right hand reference position δr   ``hand_position_bound``      m, {W} (x, y, z)
    3–5    right hand reference rotation δφ   ``hand_rotation_bound``      rad, exp(δφ) on the left
    6–8    left hand reference position δr    ``hand_position_bound``      m, {W} (x, y, z)
    9–11   left hand reference rotation δφ    ``hand_rotation_bound``      rad
    12     next footstep Δx                   ``footstep_position_bound``  m, planner reference
    13     next footstep Δy                   ``footstep_position_bound``  m, planner reference
    14     next footstep Δψ                   ``footstep_yaw_bound``       rad
    15–17  own arm pair internal force f^I    ``internal_force_bound``     N, added to F^I,des
    18–20  own arm pair internal moment m^I   ``internal_moment_bound``    N·m, added to F^I,des
    =====  =================================  ===========================  ========================

    The hand residuals act on the virtual-stick references of the robot's hands, the footstep
    residual on its footstep planner's reference pose, the internal-wrench residual on the
    setpoint of its own arm pair (F12 for humanoid_0, F34 for humanoid_1, …) — see
    :class:`~coop_envs.controllers.carry.TeamResidual`. Out-of-range actions: with
    ``out_of_range="clip"`` (default) finite components outside [−1, 1] are clipped, with
    ``"error"`` they raise :class:`InvalidActionError`. NaN or inf, a wrong shape, or a missing
    or extra agent key always raise :class:`InvalidActionError`.

    ## Observation space
    A float32 ``Box`` per agent, laid out by :attr:`observation_structure` (the table of
    :mod:`coop_envs.envs.observations`): IMU orientation and angular velocity, joint positions
    and velocities, hand wrenches, ZMP, its margin and the support feet relative to the stance
    sole, CoM position and velocity, gait phase, object pose and twist error against the
    reference, the team's internal-wrench error and the analytic controller's nominal
    commands. :meth:`state` is the global state for centralised critics: all qpos and qvel,
    the object reference, the time, the real object mass and the push force acting.

    ## Rewards
    Per agent, over the decision step (:mod:`coop_envs.envs.rewards` for the formulas)::

        reward = tracking + internal_spike + internal_rate + zmp_margin + fall + effort

    each weighted (``*_weight``) and, where it has an individual version, mixed with the team
    value by ``team_ratio``; every term is in ``infos[agent]["reward_<term>"]``.

    ## Starting state
    The ``grasp`` keyframe (half-sitting, carry arms, box held), with from the seed: the real
    object mass (nominal × U(``mass_factor_range``), the controller assumes the nominal one),
    a push of ``push_force`` N for ``push_duration`` s in a random direction at a random time
    in the middle third of the episode, and optionally grasp-point offsets and joint noise.

    ## Episode end
    Termination (all agents together, :mod:`coop_envs.envs.termination`, the reason in
    ``infos[agent]["termination_reason"]``): a robot falls, the grasp is overloaded (internal
    force beyond ``max_internal_force``) or the physics goes unstable (NaN/inf, MuJoCo
    warnings). Truncation after ``max_cycles`` decision steps.

    ## Arguments
    Keyword arguments are the fields of :class:`~coop_envs.envs.config.EnvConfig` (its
    docstring documents each): ``n_robots``, ``controller``, ``robot``, ``object_size``,
    ``object_mass``, ``speed``, ``start_time``, ``timestep``, ``control_period``,
    ``decision_period``, ``residual_mode``, ``carry_config``, the six ``*_bound``,
    ``out_of_range``, the six ``*_weight``, ``team_ratio``, the reward shapes, termination
    limits, ``max_cycles``, randomisation ranges, ``render_mode``, ``render_width``,
    ``render_height``. Invalid values raise :class:`~coop_envs.envs.config.EnvConfigError`.

    ## Pickling
    A pickle holds the keyword arguments and the random generator's state; unpickling rebuilds
    the scene and controllers (MuJoCo and Pinocchio objects are not copied), so call
    :meth:`reset` on the copy before stepping it.

    ## Version history
    * v0: initial version.
    """

    metadata: ClassVar[dict] = {
        "name": "carry_v0",
        "render_modes": ["human", "rgb_array"],
        "is_parallelizable": True,
        "render_fps": 50,
    }

    def __init__(self, **kwargs) -> None:
        self._kwargs = dict(kwargs)
        self.config = cfg = EnvConfig.from_kwargs(**kwargs)
        self.render_mode = cfg.render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / cfg.decision_period)}
        self.core = CarryCore(cfg)
        n = cfg.n_robots
        self.possible_agents = [f"humanoid_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.observation_structure = observation_structure(n)
        low, high = observation_bounds(n)
        self._observation_space = spaces.Box(low, high, dtype=np.float32)
        self._action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE,), dtype=np.float32)
        self.observation_spaces = {a: self._observation_space for a in self.possible_agents}
        self.action_spaces = {a: self._action_space for a in self.possible_agents}
        size = observation_size(n)
        self.state_space = spaces.Box(-np.inf, np.inf, (self._state_size(),), dtype=np.float32)
        self._size = size
        scale = np.empty(ACTION_SIZE)
        s = ACTION_STRUCTURE
        for side in ("right", "left"):
            scale[s[f"{side}_hand_position"]] = cfg.hand_position_bound
            scale[s[f"{side}_hand_rotation"]] = cfg.hand_rotation_bound
        scale[s["footstep_position"]] = cfg.footstep_position_bound
        scale[s["footstep_yaw"]] = cfg.footstep_yaw_bound
        scale[s["internal_force"]] = cfg.internal_force_bound
        scale[s["internal_moment"]] = cfg.internal_moment_bound
        self.action_scale = scale  # (21,) physical units per unit action
        self._rng, _ = seeding.np_random(None)
        self._renderer = Renderer(cfg) if cfg.render_mode is not None else None
        self._cycles = 0

    # ------------------------------------------------------------------ PettingZoo API
    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self.action_spaces[agent]

    def _state_size(self) -> int:
        return self.core.nq + self.core.nv + 3 + 1 + 1 + 3

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._rng, _ = seeding.np_random(seed)
        self.core.reset(self._rng)
        self.agents = list(self.possible_agents)
        self._cycles = 0
        self._previous = np.zeros((self.config.n_robots, ACTION_SIZE))
        self._force_error_last = None
        observations = observe(self.core)
        if self._renderer is not None:
            self._renderer.reset(self.core)
            if self.render_mode == "human":
                self._renderer.render(self.core)
        obs = {a: observations[i] for i, a in enumerate(self.agents)}
        infos = {a: {} for a in self.agents}
        return obs, infos

    def _check_actions(self, actions) -> np.ndarray:
        if not isinstance(actions, dict):
            raise InvalidActionError(
                f"actions must be a dict {{agent: array of shape ({ACTION_SIZE},)}}, got "
                f"{type(actions).__name__}"
            )
        missing = [a for a in self.agents if a not in actions]
        extra = [a for a in actions if a not in self.agents]
        if missing or extra:
            raise InvalidActionError(
                f"actions must have exactly the live agents {self.agents} as keys; "
                f"missing {missing}, unexpected {extra}"
            )
        out = np.zeros((self.config.n_robots, ACTION_SIZE))
        for agent in self.agents:
            try:
                value = np.asarray(actions[agent], dtype=float)
            except (TypeError, ValueError) as error:
                raise InvalidActionError(
                    f"action of {agent} must be a numeric array of shape ({ACTION_SIZE},): {error}"
                ) from error
            if value.shape != (ACTION_SIZE,):
                raise InvalidActionError(
                    f"action of {agent} must have shape ({ACTION_SIZE},), got {value.shape}"
                )
            if not np.all(np.isfinite(value)):
                bad = np.flatnonzero(~np.isfinite(value)).tolist()
                raise InvalidActionError(
                    f"action of {agent} has NaN or inf at indices {bad}; actions must be finite "
                    "numbers in [-1, 1]"
                )
            if self.config.out_of_range == "error" and np.any(np.abs(value) > 1.0):
                bad = np.flatnonzero(np.abs(value) > 1.0).tolist()
                raise InvalidActionError(
                    f"action of {agent} is outside [-1, 1] at indices {bad} (max |a| = "
                    f"{np.abs(value).max():.3g}); scale it into [-1, 1] or use "
                    "out_of_range='clip'"
                )
            out[self._index[agent]] = np.clip(value, -1.0, 1.0)
        return out

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        cfg = self.config
        clipped = self._check_actions(actions)
        scaled = clipped * self.action_scale
        limit = cfg.max_internal_force
        records = self.core.step(
            scaled, self._previous, lambda r: termination_reason(r, limit) is not None
        )
        self._previous = scaled
        self._cycles += 1
        last = records[-1]
        reason = termination_reason(last, limit)
        profile = self.core.profile.totals
        w0 = time.perf_counter()
        observations = observe(self.core)
        w1 = time.perf_counter()
        profile["observation"] += w1 - w0
        force_error = np.stack(
            [np.linalg.norm(r.internal_error.reshape(-1, 6)[:, :3], axis=1) for r in records]
        )  # (K, L)
        finite = np.all(np.isfinite(force_error), axis=1)
        force_error = force_error[finite] if finite.any() else np.zeros((1, force_error.shape[1]))
        previous = force_error[:1] if self._force_error_last is None else self._force_error_last
        self._force_error_last = force_error[-1:]
        obj = self.core.object_body
        position_error = (
            float(np.linalg.norm(self.core.data.xpos[obj] - last.object_reference))
            if last.unstable is None
            else math.inf
        )
        terms = reward_terms(
            RewardInput(
                position_error=position_error if math.isfinite(position_error) else 1e3,
                force_error=np.concatenate([previous, force_error]),
                margins=np.stack([r.margins for r in records]),
                fell=last.fell,
                actions=clipped,
            ),
            cfg,
            self.core.own_pair,
        )
        rewards_array = sum(terms.values())
        if reason is None and not np.all(np.isfinite(rewards_array)):
            reason = "unstable: non-finite reward"
        if not np.all(np.isfinite(rewards_array)):
            terms = {k: np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0) for k, v in terms.items()}
            rewards_array = sum(terms.values())
        profile["reward"] += time.perf_counter() - w1
        terminated = reason is not None
        truncated = not terminated and self._cycles >= cfg.max_cycles
        obs, rewards, terminations, truncations, infos = {}, {}, {}, {}, {}
        for agent in self.agents:
            i = self._index[agent]
            obs[agent] = observations[i]
            rewards[agent] = float(rewards_array[i])
            terminations[agent] = terminated
            truncations[agent] = truncated
            info = {f"reward_{k}": float(terms[k][i]) for k in TERMS}
            info["termination_reason"] = reason
            info["time"] = self.core.time
            margin = float(last.margins[i])
            info["zmp_margin"] = margin if math.isfinite(margin) else None
            info["internal_force_error"] = float(force_error[-1, self.core.own_pair[i]])
            infos[agent] = info
        if terminated or truncated:
            self.agents = []
        if self.render_mode == "human":
            self._renderer.render(self.core)
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        core = self.core
        data = core.data
        last_start = core.time - core.config.control_period
        push = core.push if core.time > 0 and core.push_on(last_start) else np.zeros(3)
        reference = core.team.object_reference(core.time)
        mass = core.nominal_mass * core.perturbation.mass_factor
        state = np.concatenate([data.qpos, data.qvel, reference, [core.time, mass], push])
        return np.nan_to_num(state, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)

    def render(self):
        if self.render_mode is None:
            import gymnasium

            gymnasium.logger.warn("render() called without a render_mode; set render_mode")
            return None
        if self.core.scene is None:
            raise RuntimeError("call reset() before render()")
        return self._renderer.render(self.core)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()

    # ------------------------------------------------------------------ pickling
    def __getstate__(self):
        return {"kwargs": self._kwargs, "rng": self._rng.bit_generator.state}

    def __setstate__(self, state) -> None:
        self.__init__(**state["kwargs"])
        self._rng.bit_generator.state = state["rng"]
