"""``coop_envs/DualArmShake-v0``: one humanoid shakes a box held by friction (§6.5), with a
learned residual on its analytic controller.

Description:
    The §6.5 task of :mod:`coop_envs.dualarm.episode`: the palms squeeze the box on a support,
    lift it, and the object reference shakes it along x, y, z and rotates it about x, y, z
    (Fig. 6.33). Under the action runs :class:`~coop_envs.dualarm.controller.ShakeController`;
    a zero action is that controller exactly.

Action Space: ``Box(−1, 1, (7,))``, held over one decision step (``periods_per_step`` control
    periods of 2 ms):

    ===== ====================================================== =========================
    index residual                                                 scale (× action)
    ===== ====================================================== =========================
    0     squeeze setpoint s of (6.94) [N]                        ``squeeze_bound`` (5 N)
    1–3   object reference linear acceleration v̇_O^ref [m/s²]     ``linear_bound`` (1)
    4–6   object reference angular acceleration ω̇_O^ref [rad/s²]  ``angular_bound`` (5)
    ===== ====================================================== =========================

    Out-of-range, non-finite or wrongly shaped actions raise :class:`ActionError`.

Observation (31,), from the controller's own estimates and sensors (never the simulator's
    state), see :attr:`DualArmShakeEnv.observation_structure`: the object's estimated position
    error [m] (3) and orientation error [rad] (3) to the reference, its twist error (6), the
    wrist F/T palm wrenches in {H_j} / 10 N (12), the reference acceleration / 10 (6), and the
    phase progress t / T (1).

Rewards (every term in ``info`` as ``reward_<term>``; they sum to the reward), per decision
    step from the simulator's ground truth at its end:

    * ``slip``: −1000 · (increase of the larger palm slip over the step) [m];
    * ``cone``: 0.1 · min(cone margin, 5 N) (clipped below at −5 N);
    * ``tracking``: −(10 · position error [m] + orientation error [rad]);
    * ``zmp``: 10 · min(ZMP margin, 0.02 m) (0 while not valid);
    * ``alive``: 0.1; a drop, a box not lifted, a fall or an instability ends with
      ``termination`` = −10.

Starting State: the ``grasp`` keyframe (palms on the box, box on its support); ``reset(seed)``
    draws the real mass and friction (:func:`~coop_envs.dualarm.episode.randomisation`).

Episode End: termination on a drop, a box not lifted off its support by the lift time, a
    fall, an unstable simulation or a QP failure (``info["end_reason"]``); truncation at the
    end of the reference.

Arguments: ``squeeze`` (10 N), ``reduced`` (False), ``periods_per_step`` (10),
    ``squeeze_bound``, ``linear_bound``, ``angular_bound``, ``shake_duration`` (1.2 s).

Version History: v0, the first.
"""

from __future__ import annotations

import math
from typing import ClassVar

import gymnasium as gym
import numpy as np
import pinocchio as pin

from coop_envs.dualarm.episode import EpisodeConfig, ShakeEpisode
from coop_envs.dualarm.scene import ShakeSceneConfig
from coop_envs.dualarm.trajectory import ShakeTrajectory

__all__ = ["ActionError", "DualArmShakeEnv"]


class ActionError(ValueError):
    """An action is not a finite (7,) array inside [−1, 1]."""


class DualArmShakeEnv(gym.Env):
    """The environment of the module doc."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 50}
    observation_structure: ClassVar[dict[str, slice]] = {
        "position_error": slice(0, 3),
        "orientation_error": slice(3, 6),
        "twist_error": slice(6, 12),
        "palm_wrench": slice(12, 24),
        "reference_acceleration": slice(24, 30),
        "progress": slice(30, 31),
    }

    def __init__(
        self,
        squeeze: float = 10.0,
        reduced: bool = False,
        periods_per_step: int = 10,
        squeeze_bound: float = 5.0,
        linear_bound: float = 1.0,
        angular_bound: float = 5.0,
        shake_duration: float = 1.2,
        render_mode: str | None = None,
    ) -> None:
        for name, value in (
            ("squeeze", squeeze),
            ("squeeze_bound", squeeze_bound),
            ("linear_bound", linear_bound),
            ("angular_bound", angular_bound),
        ):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number ≥ 0, got {value}")
        if not (isinstance(periods_per_step, int) and periods_per_step >= 1):
            raise ValueError(f"periods_per_step must be an integer ≥ 1, got {periods_per_step}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self._config = EpisodeConfig(
            seed=0,
            squeeze=squeeze,
            reduced=reduced,
            trajectory=ShakeTrajectory((0.0, 0.0, 0.0), shake_duration=shake_duration),
            scene=ShakeSceneConfig(n_substeps=2),
        )
        self.periods_per_step = periods_per_step
        self._scale = np.array([squeeze_bound, *[linear_bound] * 3, *[angular_bound] * 3])
        self.action_space = gym.spaces.Box(-1.0, 1.0, (7,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (31,), dtype=np.float64)
        self._episode: ShakeEpisode | None = None
        self._renderer = None

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        episode_seed = int(self.np_random.integers(0, 2**31 - 1))
        self._config = EpisodeConfig(
            seed=episode_seed,
            squeeze=self._config.squeeze,
            reduced=self._config.reduced,
            trajectory=self._config.trajectory,
            scene=self._config.scene,
        )
        self._episode = ShakeEpisode(self._config)
        self._slip = 0.0
        self._last_obs = self._observation()
        return self._last_obs, {"episode_seed": episode_seed}

    def _check(self, action) -> np.ndarray:
        array = np.asarray(action, dtype=float)
        if array.shape != (7,):
            raise ActionError(f"action must have shape (7,), got {array.shape}")
        if not np.all(np.isfinite(array)):
            raise ActionError(f"action must be finite, got {array.tolist()}")
        if np.any(np.abs(array) > 1.0 + 1e-6):
            raise ActionError(f"action must lie in [-1, 1], got {array.tolist()}")
        return array * self._scale

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        residual = self._check(action)
        episode = self._episode
        record = None
        for _ in range(self.periods_per_step):
            record = episode.period(float(residual[0]), residual[1:])
            if episode.end_reason is not None:
                break
        reason = episode.end_reason
        terminated = reason is not None
        truncated = not terminated and episode.t >= episode.trajectory.duration - 1e-9
        terms = {
            "slip": 0.0,
            "cone": 0.0,
            "tracking": 0.0,
            "zmp": 0.0,
            "alive": 0.1,
            "termination": 0.0,
        }
        if reason is not None and reason.startswith(("unstable", "controller")):
            terms["alive"] = 0.0
            terms["termination"] = -10.0
            obs = self._last_obs
        else:
            slip = float(record.slip.max())
            terms["slip"] = -1000.0 * max(slip - self._slip, 0.0)
            self._slip = max(slip, self._slip)
            terms["cone"] = 0.1 * float(np.clip(record.cone_margin.min(), -5.0, 5.0))
            terms["tracking"] = -(10.0 * record.position_error + record.orientation_error)
            if math.isfinite(record.zmp_margin):
                terms["zmp"] = 10.0 * min(record.zmp_margin, 0.02)
            if terminated:
                terms["alive"] = 0.0
                terms["termination"] = -10.0
            obs = self._observation()
            self._last_obs = obs
        reward = float(sum(terms.values()))
        info = {f"reward_{k}": v for k, v in terms.items()}
        info.update(
            end_reason=reason,
            t=episode.t,
            slip_m=float(record.slip.max()),
            cone_margin_N=float(record.cone_margin.min()),
        )
        return obs, reward, terminated, truncated, info

    def _observation(self) -> np.ndarray:
        episode = self._episode
        ctl = episode.controller
        reference = episode.reference()
        state = ctl.last_estimate
        obs = np.zeros(31)
        if state is not None:
            position, rotation, twist = state
            obs[0:3] = reference.position - position
            obs[3:6] = pin.log3(reference.rotation @ rotation.T)
            obs[6:12] = reference.twist - twist
        obs[12:24] = episode.reading.hand_wrench[0].reshape(12) / 10.0
        obs[24:30] = reference.acceleration / 10.0
        obs[30] = episode.t / episode.trajectory.duration
        return obs

    def render(self):
        if self.render_mode != "rgb_array" or self._episode is None:
            return None
        import mujoco

        if self._renderer is None:
            self._renderer = mujoco.Renderer(self._episode.scene.model, height=480, width=640)
        camera = mujoco.MjvCamera()
        camera.lookat[:] = self._episode.data.xpos[self._episode.scene.object_body]
        camera.distance, camera.azimuth, camera.elevation = 1.0, 135.0, -15.0
        self._renderer.update_scene(self._episode.data, camera)
        return self._renderer.render().copy()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
