"""The recipe files beside ppo.yaml: each is ppo.yaml with the overrides its run used, so the
command in docs/experiments/carry-v1-round-6.md and the file train the same thing."""

from __future__ import annotations

from coop_envs.envs import EnvConfig
from training.train import DEFAULT_CONFIG, load_config

# the sixth round's run I (docs/experiments/carry-v1-round-6.md)
FORCE_X_OVERRIDES = [
    "n_envs=1",
    "eval_episodes=3",
    "eval_every=10000",
    "checkpoint_every=10000",
    "ppo.use_sde=true",
    "ppo.sde_sample_freq=50",
    "ppo.policy_kwargs.log_std_init=-2.5",
    "action_prior=['0:internal_force.x=-0.8','1:internal_force.x=0.8']",
    "env_kwargs.zmp_margin_cap=0.07",
    "action_components=[internal_force.x]",
    "env_kwargs.internal_deadband=10.0",
    "ppo.gamma=0.99",
    "ppo.gae_lambda=0.98",
    "env_kwargs.effort_weight=0.0",
    "env_kwargs.internal_spike_power=2.0",
    "env_kwargs.internal_scale=5.0",
    "env_kwargs.internal_spike_weight=10.0",
]


def test_the_force_x_recipe_is_ppo_yaml_with_run_i_overrides():
    recipe = load_config(DEFAULT_CONFIG.parent / "ppo_force_x.yaml", "carry_v1")
    command = load_config(DEFAULT_CONFIG, "carry_v1", FORCE_X_OVERRIDES)
    command.pop("rllib")  # the recipe is SB3 only
    assert recipe == command
    EnvConfig(**recipe["env_kwargs"])  # a valid environment
