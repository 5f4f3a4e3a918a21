"""The PettingZoo adapter: agent names ↔ robot indices over :class:`~coop_envs.envs.core.
CarryCore` (multiwalker style: the core knows nothing of PettingZoo)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from coop_envs.envs.batch import (
    ACTION_STRUCTURE,
    CarryBatch,
    InvalidActionError,
    TeamSnapshot,
    unit_actions,
)
from coop_envs.envs.config import ACTION_SIZE, EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.observations import observation_bounds, observation_structure
from coop_envs.envs.rendering import Renderer

__all__ = ["ACTION_STRUCTURE", "CarryParallelEnv", "InvalidActionError"]


class CarryParallelEnv(ParallelEnv):
    """Humanoids carrying one box together; each humanoid is an agent that adds a bounded
    residual to the analytic symmetry-type team controller (``carry_v1``; with
    ``version=2``, ``carry_v2``, :mod:`coop_envs.carry_v2`).

    ## Description
    Two (or four) HRP-2-class humanoids hold a box with firm grasps (welded hands) and carry it
    along +x at ``speed``. Under the agents sits the analytic team controller of
    :mod:`coop_envs.controllers.carry` (symmetry-type hybrid position/force law on virtual
    sticks, on-line footstep planner, ZMP preview control, whole-body IK) running every
    ``control_period``; the agents act every ``decision_period`` and their residual is held
    (or interpolated) in between. **A zero action reproduces the analytic controller exactly**
    (the trajectory of ``baselines.evaluate.run_carry`` with the same seed and
    ``duration = settle_time + max_cycles · decision_period``).

    ## Action space
    ``Box(-1, 1, (22,), float32)`` per agent, each component scaled by its bound:

    =====  =================================  ===========================  ========================
    index  residual                           bound (argument)             unit, frame
    =====  =================================  ===========================  ========================
    0–2    right hand reference position δr   ``hand_position_bound``      m, ego (x, y, z)
    3–5    right hand reference rotation δφ   ``hand_rotation_bound``      rad, ego, exp(δφ) left
    6–8    left hand reference position δr    ``hand_position_bound``      m, ego
    9–11   left hand reference rotation δφ    ``hand_rotation_bound``      rad, ego
    12     next footstep Δx                   ``footstep_position_bound``  m, planner reference
    13     next footstep Δy                   ``footstep_position_bound``  m, planner reference
    14     next footstep Δψ                   ``footstep_yaw_bound``       rad
    15–17  internal force f^I, robot label    ``internal_force_bound``     N, ego, added to F^I,des
    18–20  internal moment m^I, robot label   ``internal_moment_bound``    N·m, ego
    21     force-law gain                     ``force_gain_bound``         K_F × (1 + a·bound)
    =====  =================================  ===========================  ========================

    *Ego* is the frame of the agent's observation: its planned stance sole at the decision
    (x forward, z up), so a residual means the same to every robot of a shared policy. The
    hand residuals act on the virtual-stick references of the robot's hands (held for the
    decision, not fed back into the law). The footstep residual offsets the footstep planner's
    reference pose when the robot plans its next footstep (at each touch-down): the average of
    the residuals of the decisions since its previous footstep, so each decision counts and one
    decision's share is its fraction of the step. The internal-wrench residual is added to the
    setpoint of the agent's *robot label*, the internal wrench between its robot and its
    partner (F_AB for humanoids 0 and 1, F_CD for 2 and 3), where the touch-down spikes are;
    two agents on one label give their mean. The gain residual scales the force law's gains
    (6.86) on every label that involves the agent's hands (mean over the agents on a label):
    the law reacts faster or slower, for instance around a touch-down that the observation's
    ``touch_down`` announces. See :class:`~coop_envs.controllers.carry.TeamResidual`.
    Out-of-range actions: with
    ``out_of_range="clip"`` (default) finite components outside [−1, 1] are clipped, with
    ``"error"`` they raise :class:`InvalidActionError`. NaN or inf, a wrong shape, or a missing
    or extra agent key always raise :class:`InvalidActionError`.

    ## Observation space
    A float32 ``Box`` per agent, laid out by :attr:`observation_structure` (the table of
    :mod:`coop_envs.envs.observations`). It is the analytic controller's own view, sensors
    and plan, no simulator ground truth, in the frame of the robot's planned stance sole: IMU,
    joints, hand wrenches, the measured ZMP and its margin to the planned support, the
    estimated CoM, the gait's phase and timing (phase fraction, time to each foot's next
    lift-off and touch-down, the next footstep), the pattern's planned CoM and ZMP up to
    0.4 s ahead, the agent's role (its place at the object), the object's pose error as the
    hands see it, the team's internal-wrench error with the agent's own labels first, and the
    analytic hand references. ``carry_v2`` observes gravity in the IMU frame instead of the
    IMU's world quaternion, the internal-wrench error against the task's setpoint, the role
    from the grasp plan and the agent's previous action, and its first observation too comes
    from the sensors and the controller's estimates only.

    ## State
    :meth:`state` (``state_space``) is the team's state for centralised critics
    (:mod:`coop_envs.envs.state`): the physics, the hidden draws, the ground truth the
    observations leave out, and the analytic controller's internal state; float32 in
    ``carry_v1``, float64 and with the push's schedule, the batch's footstep accumulators,
    the rate term's memory and the plan past the next footstep in ``carry_v2``. It is not a
    Markov state (:mod:`coop_envs.envs.state` says what it lacks):
    :meth:`snapshot` and :meth:`restore` copy the episode exactly: a restored environment,
    this one or a fresh one with the same arguments, takes the same next step bit for bit.

    ## Rewards
    Per agent, over the decision step (:mod:`coop_envs.envs.rewards` for the formulas)::

        reward = tracking + internal_spike + internal_rate + zmp_margin + fall + effort

    (``carry_v2`` adds ``internal_moment``, the spike term on ‖m^I − m^I,des‖)

    each weighted (``*_weight``) and, where it has an individual version, mixed with the team
    value by ``team_ratio``; every term is in ``infos[agent]["reward_<term>"]``.

    ## Starting state
    The ``grasp`` keyframe (half-sitting, carry arms, box held), with from the seed: the real
    object mass (nominal × U(``mass_factor_range``), the controller assumes the nominal one),
    a push of ``push_force`` N for ``push_duration`` s in a random direction at a random time
    in the middle third of the episode, and optionally grasp-point offsets and joint noise.
    :meth:`reset` then runs the analytic controller alone for ``settle_time`` (0.3 s): the
    grasp's landing transient is over before the agents' first decision, so no reward counts
    it.

    ## Episode end
    Termination (all agents together, :mod:`coop_envs.envs.termination`, the reason in
    ``infos[agent]["termination_reason"]``): a robot falls, the grasp is overloaded (internal
    force beyond ``max_internal_force``; in ``carry_v2`` also an internal moment beyond
    ``max_internal_moment``) or the physics goes unstable (NaN/inf, MuJoCo
    warnings). Truncation after ``max_cycles`` decision steps.

    ## Arguments
    Keyword arguments are the fields of :class:`~coop_envs.envs.config.EnvConfig` (its
    docstring documents each): ``n_robots``, ``controller``, ``robot``, ``object_size``,
    ``object_mass``, ``speed``, ``start_time``, ``start_ramp``, ``timestep``, ``control_period``,
    ``decision_period``, ``residual_mode``, ``carry_config``, the six ``*_bound``,
    ``out_of_range``, the six ``*_weight``, ``team_ratio``, the reward shapes, termination
    limits, ``max_cycles``, randomisation ranges, ``render_mode``, ``render_width``,
    ``render_height``. Invalid values raise :class:`~coop_envs.envs.config.EnvConfigError`.

    ## Pickling
    A pickle holds the keyword arguments and the random generator's state; unpickling rebuilds
    the scene and controllers (MuJoCo and Pinocchio objects are not copied), so call
    :meth:`reset` on the copy before stepping it.

    ## Version history
    * v2: a robot's honest view (gravity direction and gyro instead of the world
      quaternion, the internal-wrench error against the task's setpoint, the previous
      action, roles from the grasp plan, no simulator value in the first observation), the
      internal-moment reward term and termination, a float64 ``state()`` completed where
      cheap.
    * v1: the controller's view as the observation (sensor-only, ego frame, gait timing, plan
      preview, role, own labels first), ``state()`` with the controller's state,
      ``snapshot``/``restore``, the episode starting after ``settle_time``.
    * v0: initial version (removed).
    """

    metadata: ClassVar[dict] = {
        "name": "carry_v1",
        "render_modes": ["human", "rgb_array"],
        "is_parallelizable": True,
        "render_fps": 50,
    }

    def __init__(self, **kwargs) -> None:
        self._kwargs = dict(kwargs)
        self.config = cfg = EnvConfig.from_kwargs(**kwargs)
        self.render_mode = cfg.render_mode
        self.metadata = {**self.metadata, "render_fps": round(1.0 / cfg.decision_period)}
        self.batch = CarryBatch(cfg, 1)  # the single environment is a batch of one team
        n = cfg.n_robots
        self.possible_agents = [f"humanoid_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        if cfg.version != 1:
            self.metadata["name"] = f"carry_v{cfg.version}"
        self.observation_structure = observation_structure(n, cfg.version, cfg.robot)
        low, high = observation_bounds(n, cfg.version, cfg.robot)
        self._observation_space = spaces.Box(low, high, dtype=np.float32)
        self._action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE,), dtype=np.float32)
        self.observation_spaces = {a: self._observation_space for a in self.possible_agents}
        self.action_spaces = {a: self._action_space for a in self.possible_agents}
        state_dtype = np.float32 if cfg.version == 1 else np.float64
        self.state_space = spaces.Box(-np.inf, np.inf, (self.batch.state_size,), dtype=state_dtype)
        self.action_scale = self.batch.action_scale  # (22,) physical units per unit action
        self._renderer = Renderer(cfg) if cfg.render_mode is not None else None

    @property
    def core(self) -> CarryCore:
        """The team's :class:`~coop_envs.envs.core.CarryCore` (scene, data, controller)."""
        return self.batch.cores[0]

    # ------------------------------------------------------------------ PettingZoo API
    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        observations = self.batch.reset([0], [seed])[0]
        self.agents = list(self.possible_agents)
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
            out[self._index[agent]] = unit_actions(
                actions[agent], self.config, (ACTION_SIZE,), f"the action of {agent}"
            )
        return out

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("step() called after the episode ended; call reset() first")
        out = self.batch.step(self._check_actions(actions)[None])
        terminated = bool(out.terminated[0])
        truncated = bool(out.truncated[0])
        obs, rewards, terminations, truncations, infos = {}, {}, {}, {}, {}
        for agent in self.agents:
            i = self._index[agent]
            obs[agent] = out.observations[0, i]
            rewards[agent] = float(out.rewards[0, i])
            terminations[agent] = terminated
            truncations[agent] = truncated
            infos[agent] = out.agent_info(0, i)
        if terminated or truncated:
            self.agents = []
        if self.render_mode == "human":
            self._renderer.render(self.core)
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        return self.batch.state(0)

    def snapshot(self) -> TeamSnapshot:
        """The episode between two steps, copied (:meth:`CarryBatch.snapshot`)."""
        if self.core.scene is None:
            raise RuntimeError("call reset() before snapshot()")
        return self.batch.snapshot(0)

    def restore(self, snapshot: TeamSnapshot) -> dict:
        """Continue the episode of ``snapshot`` (taken from this environment or one made with
        the same arguments); returns the agents' observations at that point."""
        observations = self.batch.restore(0, snapshot)
        self.agents = list(self.possible_agents)
        if self._renderer is not None:
            self._renderer.reset(self.core)
        return {a: observations[i] for i, a in enumerate(self.agents)}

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
        self.batch.close()

    # ------------------------------------------------------------------ pickling
    def __getstate__(self):
        return {"kwargs": self._kwargs, "rng": self.batch.rngs[0].bit_generator.state}

    def __setstate__(self, state) -> None:
        self.__init__(**state["kwargs"])
        self.batch.rngs[0].bit_generator.state = state["rng"]
