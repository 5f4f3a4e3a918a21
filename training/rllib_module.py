"""The PPO network of the RLlib backend (:mod:`training.rllib_backend`): an RLlib
``TorchRLModule`` shaped like SB3's ``MlpPolicy`` of :mod:`training.train`.

Two MLPs that share nothing: the policy's (``pi_hiddens``) ends in a linear mean head, the
value function's (``vf_hiddens``) in one linear output. The log standard deviation is a free
parameter per action component, started at ``log_std_init``. With ``zero_init_action`` the
mean head starts at zero weights and biases, so the deterministic policy is the analytic
controller (zero residual) at step 0, as SB3's ``zero_init_action`` does. RLlib's default PPO
module can do neither (its actor and critic share one layer shape, its log std is an output
of the network unless ``free_log_std``, and its head starts nonzero).

``critic`` (``model_config``, default ``local``) says what the value function reads:

- ``local``: the agent's own observation, as the policy (independent PPO; the observation
  space is the agent's ``Box``);
- ``central``: the team's global state (MAPPO's centralised critic). Each observation is
  then :mod:`training.rllib_env`'s ``[own observation | state()]``: the policy reads the
  first ``obs_size`` entries only, the value function the rest only, so the deterministic
  policy needs nothing beyond the agent's observation at evaluation.

This module imports ray and torch; only the RLlib backend imports it (its workers import it
by name, so on a cluster ``coop-envs`` must be installed on every node).
"""

from __future__ import annotations

import itertools

import torch
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.apis.value_function_api import ValueFunctionAPI
from ray.rllib.core.rl_module.torch import TorchRLModule

from training.common import CRITICS

__all__ = ["MODEL_CONFIG_KEYS", "ResidualPPOModule"]

MODEL_CONFIG_KEYS = ("pi_hiddens", "vf_hiddens", "activation", "log_std_init", "zero_init_action")
"""The ``model_config`` entries :class:`ResidualPPOModule` needs; ``critic`` and ``obs_size``
(the policy's input size) are optional (a module saved before them: ``local``, all of the
observation)."""


def _mlp(sizes: list[int], activation: type[torch.nn.Module]) -> torch.nn.Sequential:
    layers: list[torch.nn.Module] = []
    for n_in, n_out in itertools.pairwise(sizes):
        layers += [torch.nn.Linear(n_in, n_out), activation()]
    return torch.nn.Sequential(*layers)


class ResidualPPOModule(TorchRLModule, ValueFunctionAPI):
    """Actor-critic MLP with a free log std and, optionally, a zero-initialised mean head
    (module docstring). ``model_config``: :data:`MODEL_CONFIG_KEYS`."""

    def setup(self) -> None:
        config = self.model_config
        missing = [k for k in MODEL_CONFIG_KEYS if k not in config]
        if missing:
            raise ValueError(f"ResidualPPOModule's model_config lacks {missing}")
        if not hasattr(torch.nn, str(config["activation"])):
            raise ValueError(
                f"activation {config['activation']!r} is not a torch.nn module name (e.g. Tanh)"
            )
        activation = getattr(torch.nn, config["activation"])
        self.critic = config.get("critic", "local")
        if self.critic not in CRITICS:
            raise ValueError(f"critic must be one of {list(CRITICS)}, got {self.critic!r}")
        n_all = int(self.observation_space.shape[0])
        n_obs = int(config.get("obs_size", n_all))
        if self.critic == "central":
            if not 0 < n_obs < n_all:
                raise ValueError(
                    f"critic 'central' needs observations [own ({n_obs}) | state] "
                    f"(training.rllib_env), got {n_all} entries"
                )
            n_vf = n_all - n_obs
        else:
            if n_obs != n_all:
                raise ValueError(f"obs_size {n_obs} differs from the observation's {n_all}")
            n_vf = n_all
        self.obs_size = n_obs
        n_act = int(self.action_space.shape[0])
        pi = [n_obs, *config["pi_hiddens"]]
        vf = [n_vf, *config["vf_hiddens"]]
        self.pi_body = _mlp(pi, activation)
        self.pi_mean = torch.nn.Linear(pi[-1], n_act)
        self.log_std = torch.nn.Parameter(torch.full((n_act,), float(config["log_std_init"])))
        self.vf_body = _mlp(vf, activation)
        self.vf_out = torch.nn.Linear(vf[-1], 1)
        if config["zero_init_action"]:
            torch.nn.init.zeros_(self.pi_mean.weight)
            torch.nn.init.zeros_(self.pi_mean.bias)

    def _policy_input(self, batch: dict) -> torch.Tensor:
        return batch[Columns.OBS][..., : self.obs_size]

    def value_input(self, batch: dict) -> torch.Tensor:
        """What the value function reads of ``batch``: the state (``central``: the entries
        after ``obs_size``) or the agent's observation (``local``)."""
        obs = batch[Columns.OBS]
        return obs[..., self.obs_size :] if self.critic == "central" else obs

    def _forward(self, batch: dict, **kwargs) -> dict:
        mean = self.pi_mean(self.pi_body(self._policy_input(batch)))  # (batch, act)
        # TorchDiagGaussian reads its inputs as [mean, log std]
        log_std = self.log_std.expand_as(mean)
        return {Columns.ACTION_DIST_INPUTS: torch.cat([mean, log_std], dim=-1)}

    def compute_values(self, batch: dict, embeddings=None) -> torch.Tensor:
        return self.vf_out(self.vf_body(self.value_input(batch))).squeeze(-1)  # (batch,)

    def deterministic_action(self, obs: torch.Tensor) -> torch.Tensor:
        """The mean action of ``obs`` (batch, obs_size) → (batch, act), unclipped: the agent's
        own observation only, under either critic."""
        return self.pi_mean(self.pi_body(obs[..., : self.obs_size]))
