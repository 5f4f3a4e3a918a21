"""The learning environments: the physics/task core indexed by robot (:mod:`.core`), its
observations, rewards and termination, the PettingZoo adapter (:mod:`.parallel_env`, versioned
as :mod:`coop_envs.carry_v1`) and the single-agent Gymnasium view (:mod:`.gym_env`, registered
as ``coop_envs/CoopCarry-v1`` and ``coop_envs/CoopCarry4-v1``)."""

from coop_envs.envs.config import EnvConfig, EnvConfigError
from coop_envs.envs.gym_env import CoopCarryEnv
from coop_envs.envs.parallel_env import CarryParallelEnv, InvalidActionError

__all__ = ["CarryParallelEnv", "CoopCarryEnv", "EnvConfig", "EnvConfigError", "InvalidActionError"]
