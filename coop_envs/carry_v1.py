"""``carry_v1``: humanoids carrying one box, each an agent adding a residual to the analytic
symmetry-type team controller (:class:`~coop_envs.envs.parallel_env.CarryParallelEnv` documents
spaces, rewards and arguments).

``parallel_env(**kwargs)`` is the PettingZoo ParallelEnv, ``env(**kwargs)`` its AEC view
(order-enforced), ``raw_env(**kwargs)`` the AEC view without the order enforcement.
"""

from __future__ import annotations

from pettingzoo.utils.conversions import parallel_to_aec, parallel_to_aec_wrapper

from coop_envs.envs.parallel_env import CarryParallelEnv

__all__ = ["env", "parallel_env", "raw_env"]


def parallel_env(**kwargs) -> CarryParallelEnv:
    """The PettingZoo ParallelEnv (keyword arguments: :class:`~coop_envs.envs.config.EnvConfig`)."""
    return CarryParallelEnv(**kwargs)


def raw_env(**kwargs):
    """The AEC view of :func:`parallel_env`, without the order-enforcing wrapper."""
    return parallel_to_aec_wrapper(parallel_env(**kwargs))


def env(**kwargs):
    """The AEC view of :func:`parallel_env` (order-enforced, as PettingZoo's ``env()``)."""
    return parallel_to_aec(parallel_env(**kwargs))
