"""Names the training modules share, in a leaf module: it imports nothing of ``training``, so
the imports among :mod:`training.train`, :mod:`training.evaluate`,
:mod:`training.rllib_backend` and :mod:`training.rllib_module` run one way (train → evaluate
→ rllib_backend → rllib_module, each of them → here).

Import these names from where they are documented (``training.train.TrainConfigError``,
``training.rllib_backend.CRITICS``); both modules re-export them from here.
"""

from __future__ import annotations

__all__ = ["CRITICS", "TrainConfigError"]


class TrainConfigError(ValueError):
    """The hyperparameter file or an override is invalid; the message says how to fix it."""


CRITICS = ("local", "central")
"""What the RLlib value function reads (``rllib.critic``): ``local``, the agent's own
observation (independent PPO); ``central``, the team's global state (MAPPO)."""
