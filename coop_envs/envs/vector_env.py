"""``gymnasium.make_vec`` of the carrying environment: B teams in one process as a Gymnasium
:class:`~gymnasium.vector.VectorEnv` over one :class:`~coop_envs.envs.batch.CarryBatch`.

::

    envs = gymnasium.make_vec("coop_envs/CoopCarry-v1", num_envs=16)  # or CoopCarry4-v1
    obs, infos = envs.reset(seed=0)  # team i resets with seed 0 + i

Each sub-environment is one team seen as :class:`~coop_envs.envs.gym_env.CoopCarryEnv` sees it
(one centralised agent: the robots' observations and actions concatenated, the reward the mean
of the robots'), and team i of a batch reset with seed s follows exactly ``CoopCarryEnv`` reset
with seed s + i.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

from coop_envs.envs.batch import CarryBatch, unit_actions
from coop_envs.envs.config import ACTION_SIZE, EnvConfig, EnvConfigError
from coop_envs.envs.observations import observation_bounds

__all__ = ["AUTORESET_MODES", "CoopCarryVectorEnv"]

AUTORESET_MODES = ("next_step", "same_step", "disabled")


def _gymnasium_autoreset_mode(name: str):
    """Gymnasium's ``AutoresetMode`` member (Gymnasium ≥ 1.1), else the plain name."""
    try:
        from gymnasium.vector import AutoresetMode
    except ImportError:  # Gymnasium 1.0 has no enum; the string documents the behaviour
        return name
    return AutoresetMode[name.upper()]


class CoopCarryVectorEnv(VectorEnv):
    """B carrying teams stepped together (``gymnasium.make_vec`` of ``coop_envs/CoopCarry-v1``
    and ``coop_envs/CoopCarry4-v1``, and of their ``-v2`` versions).

    ## Spaces
    ``single_observation_space`` and ``single_action_space`` are those of
    :class:`~coop_envs.envs.gym_env.CoopCarryEnv` (``Box((size·n,))`` and
    ``Box(-1, 1, (21·n,))``: the agents' vectors concatenated, ``humanoid_0`` first);
    ``observation_space`` and ``action_space`` add the leading axis B.

    ## Step
    ``step(actions)`` takes a (B, 21·n) array (checked as ``CoopCarryEnv`` checks one row:
    finite, in [−1, 1] or clipped by ``out_of_range``) and returns (B, size·n) float32
    observations, (B,) rewards (the mean of the team's agents), (B,) ``terminations`` and
    ``truncations`` (at ``max_cycles`` decision steps), and ``infos`` in Gymnasium's vector
    form: each key an array over the teams with a boolean ``_key`` mask. The keys are
    ``reward_<term>`` (the mean of the agents' weighted terms), ``termination_reason`` (object
    array, None while running), ``time`` [s] and ``zmp_margin_min`` [m] (the team's smallest
    ZMP margin at the step's last period, NaN without a valid ZMP).

    ## Autoreset (``autoreset_mode``)
    * ``"next_step"`` (default, Gymnasium's default): a team whose episode ended in step t is
      reset in step t + 1, whose action for it is ignored; that step returns its first
      observation with reward 0, not terminated, not truncated, and empty infos for it.
    * ``"same_step"``: the team is reset within step t; the observation returned is the new
      episode's first, the last one is ``infos["final_obs"]`` and its infos are
      ``infos["final_info"]`` (masks ``_final_obs``, ``_final_info``).
    * ``"disabled"``: nothing resets by itself; ``reset(options={"reset_mask": mask})`` resets
      the teams where the (B,) bool ``mask`` is true, and stepping a team whose episode ended
      raises ``RuntimeError``.
    ``metadata["autoreset_mode"]`` holds the mode (Gymnasium's ``AutoresetMode`` where it exists).

    ## Seeding
    ``reset(seed=s)`` resets team i with seed s + i; ``seed`` may also be a list of B seeds
    (None entries: that team's generator goes on); without a seed every team's generator goes
    on. Automatic resets continue each team's generator.

    ## Arguments
    ``num_envs`` (B ≥ 1); ``autoreset_mode``; ``threads``: threads that advance the teams'
    physics (1: none; :class:`~coop_envs.envs.batch.CarryBatch`); ``max_episode_steps``:
    when given, it sets ``max_cycles`` (what ``gymnasium.make_vec`` forwards from a spec); the
    rest are ``CoopCarryEnv``'s keyword arguments (the fields of
    :class:`~coop_envs.envs.config.EnvConfig`), except ``render_mode``, which a batch does not
    support: render one environment (``gymnasium.make(id, render_mode=...)``) instead.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        *,
        autoreset_mode: str = "next_step",
        threads: int = 1,
        max_episode_steps: int | None = None,
        **kwargs,
    ) -> None:
        if autoreset_mode not in AUTORESET_MODES:
            raise EnvConfigError(
                f"autoreset_mode must be one of {AUTORESET_MODES}, got {autoreset_mode!r}"
            )
        if kwargs.get("render_mode") is not None:
            raise EnvConfigError(
                f"render_mode={kwargs['render_mode']!r}: the vector environment does not render; "
                "render one environment instead (gymnasium.make(id, render_mode=...))"
            )
        kwargs.pop("render_mode", None)
        if max_episode_steps is not None:
            kwargs["max_cycles"] = max_episode_steps
        if not isinstance(num_envs, int | np.integer) or isinstance(num_envs, bool) or num_envs < 1:
            raise EnvConfigError(f"num_envs must be an integer ≥ 1, got {num_envs!r}")
        self.config = cfg = EnvConfig.from_kwargs(**kwargs)
        self.batch = CarryBatch(cfg, int(num_envs), threads=threads)
        self.num_envs = B = int(num_envs)
        self.n_robots = n = cfg.n_robots
        self.autoreset_mode = autoreset_mode
        self.metadata = {
            **self.metadata,
            "autoreset_mode": _gymnasium_autoreset_mode(autoreset_mode),
            "render_fps": round(1.0 / cfg.decision_period),
        }
        self.render_mode = None
        low, high = observation_bounds(n, cfg.version, cfg.robot)
        self.single_observation_space = spaces.Box(
            np.tile(low, n), np.tile(high, n), dtype=np.float32
        )
        self.single_action_space = spaces.Box(-1.0, 1.0, (ACTION_SIZE * n,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, B)
        self.action_space = batch_space(self.single_action_space, B)
        self._action_shape = (B, ACTION_SIZE * n)
        self._obs_width = self.single_observation_space.shape[0]
        self._ended = np.ones(B, dtype=bool)  # no episode running before the first reset
        self._last_obs = np.zeros((B, self._obs_width), dtype=np.float32)

    # ------------------------------------------------------------------ reset
    def reset(self, *, seed=None, options: dict | None = None):
        """Reset every team, or the ``options["reset_mask"]`` ones (class docstring)."""
        B = self.num_envs
        if isinstance(seed, int | np.integer) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
            seeds = [int(seed) + i for i in range(B)]
        elif seed is None:
            seeds = [None] * B
        else:
            seeds = list(seed)
            if len(seeds) != B:
                raise ValueError(f"seed must be an int, None or a list of {B} seeds, got {seed!r}")
        teams = list(range(B))
        options = options or {}
        if "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (B,) or mask.dtype != bool:
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({B},), got "
                    f"{mask.dtype} {mask.shape}"
                )
            teams = np.flatnonzero(mask).tolist()
            seeds = [seeds[b] for b in teams]
        obs = np.zeros((B, self._obs_width), dtype=np.float32)
        if teams:
            obs[teams] = self.batch.reset(teams, seeds).reshape(len(teams), -1)
            self._ended[teams] = False
        if "reset_mask" in options:
            for b in np.flatnonzero(~np.asarray(options["reset_mask"])).tolist():
                obs[b] = self._last_obs[b]
        self._last_obs = obs.copy()
        return obs, {}

    # ------------------------------------------------------------------ step
    def step(self, actions):
        B, n = self.num_envs, self.n_robots
        clipped = unit_actions(
            actions,
            self.config,
            self._action_shape,
            f"{B} teams × the {n} agents' {ACTION_SIZE} components concatenated",
        )
        ended = self._ended
        if self.autoreset_mode == "disabled" and ended.any():
            raise RuntimeError(
                f"teams {np.flatnonzero(ended).tolist()} ended their episode; with "
                "autoreset_mode='disabled' reset them (reset(options={'reset_mask': mask})) "
                "before stepping"
            )
        stepped = np.flatnonzero(~ended).tolist()
        restarted = np.flatnonzero(ended).tolist()  # next_step mode: reset now, action ignored
        obs = np.empty((B, self._obs_width), dtype=np.float32)
        rewards = np.zeros(B)
        terminations = np.zeros(B, dtype=bool)
        truncations = np.zeros(B, dtype=bool)
        infos: dict[str, Any] = {}
        if restarted:
            obs[restarted] = self.batch.reset(restarted).reshape(len(restarted), -1)
            self._ended[restarted] = False
        if stepped:
            out = self.batch.step(clipped[stepped].reshape(len(stepped), n, ACTION_SIZE), stepped)
            obs[stepped] = out.observations.reshape(len(stepped), -1)
            rewards[stepped] = out.rewards.mean(axis=1)
            terminations[stepped] = out.terminated
            truncations[stepped] = out.truncated
            mask = np.zeros(B, dtype=bool)
            mask[stepped] = True
            for term in self.batch.terms:
                values = np.zeros(B)
                values[stepped] = out.terms[term].mean(axis=1)
                infos[f"reward_{term}"] = values
                infos[f"_reward_{term}"] = mask
            reasons = np.full(B, None, dtype=object)
            for q, b in enumerate(stepped):
                reasons[b] = out.reasons[q]
            times = np.zeros(B)
            times[stepped] = out.times
            margins = np.full(B, np.nan)
            margins[stepped] = np.fmin.reduce(out.zmp_margins, axis=1)  # NaN-skipping
            infos.update(
                termination_reason=reasons,
                _termination_reason=mask,
                time=times,
                _time=mask,
                zmp_margin_min=margins,
                _zmp_margin_min=mask,
            )
            done = np.flatnonzero(terminations | truncations).tolist()
            self._ended[done] = True
            if done and self.autoreset_mode == "same_step":
                final_obs = np.full(B, None, dtype=object)
                final_info = np.full(B, None, dtype=object)
                for b in done:
                    final_obs[b] = obs[b].copy()
                    final_info[b] = {key: infos[key][b] for key in infos if not key.startswith("_")}
                obs[done] = self.batch.reset(done).reshape(len(done), -1)
                self._ended[done] = False
                final_mask = np.zeros(B, dtype=bool)
                final_mask[done] = True
                infos.update(
                    final_obs=final_obs,
                    _final_obs=final_mask,
                    final_info=final_info,
                    _final_info=final_mask,
                )
        self._last_obs = obs.copy()
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """(B, state size): each team's global state (:meth:`CarryBatch.state`; float32 in
        ``carry_v1``, float64 in ``carry_v2``)."""
        return np.stack([self.batch.state(b) for b in range(self.num_envs)])

    def close_extras(self, **kwargs: Any) -> None:
        batch = getattr(self, "batch", None)  # None when __init__ refused its arguments
        if batch is not None:
            batch.close()
