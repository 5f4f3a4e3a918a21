"""The recipe files beside ppo.yaml: each is the file its runs started from with the overrides
they used, so the commands in docs/experiments/ and the files train the same thing."""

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


# the four-humanoid runs on carry_v2 (docs/experiments/carry-v2-four-humanoids.md): the
# overrides of their command on ppo_force_x.yaml
FOUR_FORCE_GAIN_OVERRIDES = [
    "num_envs=16",
    "ppo.n_steps=64",
    "eval_every=50000",
    "checkpoint_every=50000",
    "env_kwargs.force_gain_bound=0.95",
    "env_kwargs.internal_deadband=8.0",
    "env_kwargs.internal_spike_weight=50.0",
    "action_components=[internal_force.x,force_gain]",
    "action_prior=['0:internal_force.x=-0.7','1:internal_force.x=0.7',"
    "'2:internal_force.x=-0.7','3:internal_force.x=0.7','0:force_gain=1.0','1:force_gain=1.0',"
    "'2:force_gain=1.0','3:force_gain=1.0']",
]


def _v2_recipe_on_force_x(name: str, overrides: list[str]) -> dict:
    """The carry_v2 entry of ``name``, checked to be ppo_force_x.yaml's with ``overrides``."""
    recipe = load_config(DEFAULT_CONFIG.parent / name, "carry_v2")
    assert recipe == load_config(DEFAULT_CONFIG.parent / "ppo_force_x.yaml", "carry_v2", overrides)
    assert recipe["env_kwargs"]["version"] == 2
    return recipe


def test_the_four_humanoid_recipe_is_force_x_with_its_runs_overrides():
    recipe = _v2_recipe_on_force_x("ppo_four_force_gain.yaml", FOUR_FORCE_GAIN_OVERRIDES)
    EnvConfig(**recipe["env_kwargs"], n_robots=4)  # a valid environment


# the two-humanoid runs V2M0-V2M2 on carry_v2 (docs/experiments/carry-v2-two-humanoids.md): the
# overrides of their command on ppo_force_x.yaml
EPISODE_MAX_OVERRIDES = [
    "env_kwargs.internal_spike_mode=episode_max",
    "env_kwargs.internal_deadband=8",
    "env_kwargs.internal_scale=1",
    "env_kwargs.internal_spike_weight=2",
]


def test_the_episode_max_recipe_is_force_x_with_its_runs_overrides():
    recipe = _v2_recipe_on_force_x("ppo_force_x_episode_max.yaml", EPISODE_MAX_OVERRIDES)
    assert recipe["env_kwargs"]["internal_spike_mode"] == "episode_max"
    EnvConfig(**recipe["env_kwargs"])  # a valid environment
