"""The PPO network of the RLlib backend (:mod:`training.rllib_backend`): an RLlib
``TorchRLModule`` shaped like SB3's ``MlpPolicy`` of :mod:`training.train`.

Two MLPs that share nothing: the policy's (``pi_hiddens``) ends in a linear mean head, the
value function's (``vf_hiddens``) in one linear output. The log standard deviation is a free
parameter per action component, started at ``log_std_init``. With ``zero_init_action`` the
mean head starts at zero weights and biases, so the deterministic policy is the analytic
controller (zero residual) at step 0, as SB3's ``zero_init_action`` does. RLlib's default PPO
module can do neither (its actor and critic share one layer shape, its log std is an output
of the network unless ``free_log_std``, and its head starts nonzero).

This module imports ray and torch; only the RLlib backend imports it (its workers import it
by name, so on a cluster ``coop-envs`` must be installed on every node).
"""

from __future__ import annotations

import itertools

import torch
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.apis.value_function_api import ValueFunctionAPI
from ray.rllib.core.rl_module.torch import TorchRLModule

__all__ = ["MODEL_CONFIG_KEYS", "ResidualPPOModule"]

MODEL_CONFIG_KEYS = ("pi_hiddens", "vf_hiddens", "activation", "log_std_init", "zero_init_action")
"""The ``model_config`` entries :class:`ResidualPPOModule` reads."""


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
        n_obs = int(self.observation_space.shape[0])
        n_act = int(self.action_space.shape[0])
        pi = [n_obs, *config["pi_hiddens"]]
        vf = [n_obs, *config["vf_hiddens"]]
        self.pi_body = _mlp(pi, activation)
        self.pi_mean = torch.nn.Linear(pi[-1], n_act)
        self.log_std = torch.nn.Parameter(torch.full((n_act,), float(config["log_std_init"])))
        self.vf_body = _mlp(vf, activation)
        self.vf_out = torch.nn.Linear(vf[-1], 1)
        if config["zero_init_action"]:
            torch.nn.init.zeros_(self.pi_mean.weight)
            torch.nn.init.zeros_(self.pi_mean.bias)

    def _forward(self, batch: dict, **kwargs) -> dict:
        mean = self.pi_mean(self.pi_body(batch[Columns.OBS]))  # (batch, act)
        # TorchDiagGaussian reads its inputs as [mean, log std]
        log_std = self.log_std.expand_as(mean)
        return {Columns.ACTION_DIST_INPUTS: torch.cat([mean, log_std], dim=-1)}

    def compute_values(self, batch: dict, embeddings=None) -> torch.Tensor:
        return self.vf_out(self.vf_body(batch[Columns.OBS])).squeeze(-1)  # (batch,)

    def deterministic_action(self, obs: torch.Tensor) -> torch.Tensor:
        """The mean action of ``obs`` (batch, obs) → (batch, act), unclipped."""
        return self.pi_mean(self.pi_body(obs))
