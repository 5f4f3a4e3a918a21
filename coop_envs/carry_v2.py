"""``carry_v2``: ``carry_v1``'s task with a robot's honest view (issue 30 §1).

The environment is :class:`~coop_envs.envs.parallel_env.CarryParallelEnv` with
``EnvConfig.version = 2`` (one implementation; the version switches what differs). What
changed against ``carry_v1``, and why:

* **Observation** (:mod:`coop_envs.envs.observations`): ``gravity`` (the unit direction of
  gravity in the IMU frame) replaces ``imu_quat``, MuJoCo's noise-free world quaternion with
  its yaw: no IMU gives world yaw without drift, and the ego frame needs none (the gyro
  stays). The internal-wrench error is F^I − F^I,des against the *task's* setpoint, the one
  the reward pays for, rather than the setpoint the residual shifted (which hid the error
  whenever the residual was non-zero), and ``previous_action`` (the agent's last clipped
  action) is appended, so the shift is observable. The ``role`` comes from the grasp plan,
  not from the simulator's poses at the reset, and the first observation (``settle_time=0``)
  from the sensors and the controller's own state (planned soles, planned grasp, CoM from the
  encoders and the IMU), not from the simulator's soles, hands and subtree CoM. With
  ``sensor_faults`` the IMU entries pass through the faulted reading as every sensor does.
* **Reward** (:mod:`coop_envs.envs.rewards`): the ``internal_moment`` term, the spike term
  on ‖m^I − m^I,des‖ (``internal_moment_weight``, ``_deadband``, ``_scale``): three actions
  set internal moments, which ``carry_v1`` does not pay for.
* **Termination** (:mod:`coop_envs.envs.termination`): ``grasp_overload`` also when an
  internal moment ‖m^I‖ exceeds ``max_internal_moment``.
* **State** (:mod:`coop_envs.envs.state`): float64, with the push's schedule, the batch's
  footstep accumulators, the rate term's memory, the previous action and the plan past the
  next footstep; its docstring says what it still lacks. ``snapshot()`` is the exact copy.

The action space, the physics and the analytic controller are ``carry_v1``'s: a zero action
is the analytic controller bit for bit in both.

``parallel_env(**kwargs)`` is the PettingZoo ParallelEnv, ``env(**kwargs)`` its AEC view
(order-enforced), ``raw_env(**kwargs)`` the AEC view without the order enforcement; the
Gymnasium ids are ``coop_envs/CoopCarry-v2`` and ``coop_envs/CoopCarry4-v2``.
"""

from __future__ import annotations

from pettingzoo.utils.conversions import parallel_to_aec, parallel_to_aec_wrapper

from coop_envs.envs.config import EnvConfigError
from coop_envs.envs.parallel_env import CarryParallelEnv

__all__ = ["VERSION", "env", "parallel_env", "raw_env"]

VERSION = 2


def parallel_env(**kwargs) -> CarryParallelEnv:
    """The PettingZoo ParallelEnv (keyword arguments: :class:`~coop_envs.envs.config.EnvConfig`,
    whose ``version`` is 2 here)."""
    version = kwargs.pop("version", VERSION)
    if version != VERSION:
        raise EnvConfigError(
            f"carry_v2 is version {VERSION}, got version={version!r}; use coop_envs.carry_v1 "
            "for version 1"
        )
    return CarryParallelEnv(version=VERSION, **kwargs)


def raw_env(**kwargs):
    """The AEC view of :func:`parallel_env`, without the order-enforcing wrapper."""
    return parallel_to_aec_wrapper(parallel_env(**kwargs))


def env(**kwargs):
    """The AEC view of :func:`parallel_env` (order-enforced, as PettingZoo's ``env()``)."""
    return parallel_to_aec(parallel_env(**kwargs))
