"""Training: a tiny PPO run through the command line, its outputs, the configuration, reloading."""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import PPO
from tiny_training import TINY

from coop_envs import carry_v2
from coop_envs.carry_v1 import parallel_env
from training.evaluate import load_run, policy_function, run_episode
from training.paths import normalizer_path
from training.train import (
    DEFAULT_CONFIG,
    TrainArgs,
    TrainConfigError,
    load_config,
    main,
    train,
)
from training.vec_env import ParallelEnvVecEnv


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    argv = ["--timesteps", "128", "--seed", "3", "--out", str(out), "--no-progress-bar"]
    argv += ["--n-envs", "1", "--num-envs", "2"]  # one process stepping a batch of two teams
    for override in TINY:
        argv += ["--set", override]
    assert main(argv) == 0
    return out


def test_training_writes_model_config_logs_and_checkpoints(run):
    names = ("model.zip", "best_model.zip", "config.yaml", "summary.json", "evaluations.json")
    for name in (*names, "model.vecnormalize.pkl", "best_model.vecnormalize.pkl"):
        assert (run / name).is_file(), name
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "ppo_128_steps.zip",
        "ppo_64_steps.zip",
        "ppo_state_128_steps.pkl",
        "ppo_state_64_steps.pkl",
        "ppo_vecnormalize_128_steps.pkl",
        "ppo_vecnormalize_64_steps.pkl",
    ]
    assert any((run / "tb").rglob("events.out.tfevents.*"))
    summary = json.loads((run / "summary.json").read_text())
    assert summary["agent_steps"] == 128 and summary["env_steps"] == 64
    assert summary["slots"] == 4 and summary["n_envs"] == 1 and summary["num_envs"] == 2
    assert summary["env_steps_per_s"] > 0 and summary["device"] in ("cpu", "cuda")
    evaluations = json.loads((run / "evaluations.json").read_text())
    assert [e["timesteps"] for e in evaluations] == [0, 64, 128]
    assert all(e["falls"] == 0 for e in evaluations)
    # the object error counts from the 0.3 s settle on, and these episodes end at 0.2 s
    assert all(e["object_position_error_max_m"] is None for e in evaluations)


def test_resolved_config_holds_the_overrides(run):
    config = yaml.safe_load((run / "config.yaml").read_text())
    assert config["env_kwargs"] == {
        "max_cycles": 10,
        "settle_time": 0.0,
        "internal_deadband": 5.0,
        "hand_rotation_bound": 0.0,
        "start_ramp": 1.0,
        "version": 1,
        "n_robots": 2,
    }
    assert config["ppo"]["n_steps"] == 16 and config["ppo"]["policy_kwargs"]["net_arch"] == [16, 16]
    assert config["args"]["seed"] == 3 and config["n_envs"] == 1 and config["num_envs"] == 2
    assert config["ppo"]["learning_rate"] == 1e-4  # from the file, not overridden
    assert config["normalize"] == {
        "obs": True,
        "reward": True,
        "clip_obs": 10.0,
        "clip_reward": 10.0,
    }
    assert config["zero_init_action"] is True


def test_a_checkpoint_loads_with_its_run_configuration_and_normaliser(run):
    model, config, normalizer = load_run(run / "checkpoints" / "ppo_64_steps.zip")
    assert model.num_timesteps == 64 and config["args"]["seed"] == 3
    assert normalizer is not None and normalizer.obs_rms.count > 1


def test_normalizer_lies_beside_each_model():
    assert normalizer_path("r/model.zip").as_posix() == "r/model.vecnormalize.pkl"
    assert normalizer_path("r/best_model.zip").as_posix() == "r/best_model.vecnormalize.pkl"
    assert (
        normalizer_path("r/checkpoints/ppo_64_steps.zip").as_posix()
        == "r/checkpoints/ppo_vecnormalize_64_steps.pkl"
    )


def test_a_zero_initialised_residual_starts_as_the_analytic_controller(tmp_path):
    out = tmp_path / "zero"
    overrides = (*TINY, "eval_episodes=0", "ppo.learning_rate=0.0")  # no update moves the head
    plain = {"progress_bar": False, "subprocess": False}
    train(TrainArgs(timesteps=1, out=str(out), overrides=overrides, **plain))
    model, _, normalizer = load_run(out / "model.zip")
    assert normalizer is not None and normalizer.obs_rms.count > 1
    assert model.policy.action_net.weight.shape == (22, 16)
    assert torch.count_nonzero(model.policy.action_net.weight) == 0
    assert torch.count_nonzero(model.policy.action_net.bias) == 0
    act = policy_function(model, normalizer)
    zero = run_episode({"max_cycles": 20}, 5, record=True)["series"]
    policy = run_episode({"max_cycles": 20}, 5, act, record=True)["series"]
    np.testing.assert_array_equal(policy["object"], zero["object"])
    np.testing.assert_array_equal(policy["internal"], zero["internal"])
    default = tmp_path / "default_head"
    overrides = (*overrides, "zero_init_action=false")
    train(TrainArgs(timesteps=1, out=str(default), overrides=overrides, **plain))
    model, _, _ = load_run(default / "model.zip")
    assert torch.count_nonzero(model.policy.action_net.weight) > 0


def test_saved_model_reloads_and_goes_on_training(run, tmp_path):
    model = PPO.load(run / "model.zip", device="cpu")
    assert model.num_timesteps == 128
    assert model.policy.log_std.detach().numpy() == pytest.approx(-3.0, abs=0.05)
    obs = np.random.default_rng(0).normal(size=(2, model.observation_space.shape[0]))
    actions, _ = model.predict(obs.astype(np.float32), deterministic=True)
    assert actions.shape == (2, 22)
    model.save(tmp_path / "again.zip")
    again = PPO.load(tmp_path / "again.zip", device="cpu")
    for a, b in zip(
        model.policy.state_dict().values(), again.policy.state_dict().values(), strict=True
    ):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    venv = ParallelEnvVecEnv([functools.partial(parallel_env, max_cycles=4)], subprocess=False)
    again = PPO.load(tmp_path / "again.zip", env=venv, device="cpu", n_steps=8, batch_size=16)
    again.learn(16, reset_num_timesteps=False)
    assert again.num_timesteps == 128 + 16
    changed = [
        not torch.equal(a, b)
        for a, b in zip(
            model.policy.state_dict().values(), again.policy.state_dict().values(), strict=True
        )
    ]
    assert any(changed)


def test_config_errors_say_what_is_valid(tmp_path):
    with pytest.raises(TrainConfigError) as error:
        load_config(tmp_path / "none.yaml", "carry_v1")
    assert str(error.value) == f"hyperparameter file {tmp_path / 'none.yaml'} does not exist"
    path = tmp_path / "h.yaml"
    path.write_text("carry_v1:\n  ppo: {}\n  n_env: 2\n")
    with pytest.raises(TrainConfigError) as error:
        load_config(path, "carry_v1")
    assert str(error.value) == (
        f"{path}: entry 'carry_v1' has unknown keys ['n_env']; valid ones are "
        "['action_components', 'action_prior', 'checkpoint_every', 'env_kwargs', "
        "'eval_episodes', 'eval_every', 'eval_seed', 'n_envs', 'normalize', 'num_envs', 'ppo', "
        "'rllib', 'zero_init_action']"
    )
    with pytest.raises(TrainConfigError) as error:
        load_config(path, "carry_v2")
    assert (
        str(error.value) == f"{path} has no entry for env 'carry_v2'; its entries are ['carry_v1']"
    )
    path.write_text("carry_v1:\n  ppo: {}\n")
    with pytest.raises(TrainConfigError) as error:
        load_config(path, "carry_v1", ["ppo.n_steps"])
    assert str(error.value) == (
        "override 'ppo.n_steps' must read SECTION.KEY=VALUE, e.g. ppo.n_steps=64"
    )
    with pytest.raises(TrainConfigError, match="unknown section 'pp'"):
        load_config(path, "carry_v1", ["pp.n_steps=3"])
    with pytest.raises(TrainConfigError, match=r"normalize must be a mapping with keys among"):
        load_config(path, "carry_v1", ["normalize.obsv=true"])
    entry = load_config(path, "carry_v1", ["ppo.n_steps=3", "env_kwargs.speed=0.2"])
    assert entry["ppo"] == {"n_steps": 3} and entry["env_kwargs"] == {"speed": 0.2, "version": 1}
    with pytest.raises(TrainConfigError) as error:
        load_config(path, "carry_v1", ["env_kwargs.version=2"])
    assert str(error.value) == (
        f"{path}: entry 'carry_v1' sets env_kwargs.version=2, but carry_v1 is version 1; "
        "leave env_kwargs.version out (the env id sets it)"
    )
    with pytest.raises(TrainConfigError, match=r"env must be one of \['carry_v1', 'carry_v2'\]"):
        load_config(path, "carry_v3")
    path.write_text("carry_v1:\n  ppo: {}\n  env_kwargs:\n")
    assert load_config(path, "carry_v1")["env_kwargs"] == {"version": 1}  # an empty mapping
    path.write_text("carry_v1:\n  ppo: {}\n  env_kwargs: [1]\n")
    with pytest.raises(TrainConfigError, match="env_kwargs \\[1\\]; it must be a mapping"):
        load_config(path, "carry_v1")


def test_the_env_id_sets_the_version_of_every_file_entry():
    for name in ("ppo.yaml", "ppo_force_x.yaml"):
        path = DEFAULT_CONFIG.parent / name
        one, two = load_config(path, "carry_v1"), load_config(path, "carry_v2")
        assert one["env_kwargs"].pop("version") == 1 and two["env_kwargs"].pop("version") == 2
        assert one == two  # the same hyperparameters otherwise


def test_a_carry_v2_run_trains_and_evaluates_carry_v2(tmp_path):
    out = tmp_path / "v2"
    overrides = (*TINY, "eval_episodes=1")
    plain = {"progress_bar": False, "subprocess": False}
    train(TrainArgs(env="carry_v2", timesteps=32, out=str(out), overrides=overrides, **plain))
    model, config, normalizer = load_run(out / "model.zip")
    assert config["env_id"] == "carry_v2" and config["env_kwargs"]["version"] == 2
    v2 = carry_v2.parallel_env(**config["env_kwargs"])
    assert model.observation_space.shape == v2.observation_space(v2.possible_agents[0]).shape
    v1_size = parallel_env(n_robots=2).observation_space("humanoid_0").shape
    assert model.observation_space.shape != v1_size  # carry_v2's observation, not carry_v1's
    result = run_episode(config["env_kwargs"], 5, policy_function(model, normalizer))
    assert result["decision_steps"] == config["env_kwargs"]["max_cycles"]


def test_train_args_are_validated():
    with pytest.raises(TrainConfigError) as error:
        TrainArgs(robots=3)
    assert str(error.value) == "robots must be 2 or 4, got 3"
    with pytest.raises(TrainConfigError, match="timesteps must be an integer ≥ 1, got 0"):
        TrainArgs(timesteps=0)
    with pytest.raises(TrainConfigError, match="env must be one of \\['carry_v1', 'carry_v2'\\]"):
        TrainArgs(env="walk")
    with pytest.raises(TrainConfigError, match="device must be 'auto', 'cpu' or 'cuda'"):
        TrainArgs(device="tpu")


def test_bad_env_keyword_fails_before_training(tmp_path):
    with pytest.raises(TrainConfigError) as error:
        train(TrainArgs(timesteps=8, out=str(tmp_path / "r"), overrides=("env_kwargs.speed=2.0",)))
    assert str(error.value) == "env_kwargs: speed must be a finite |v| ≤ 0.5 m/s, got 2.0"
    assert not (tmp_path / "r").exists()
    # a check that only the scene makes (EnvConfig alone accepts this size) fails early too
    short = ("env_kwargs.object_size=[0.6, 0.2, 0.3]",)
    with pytest.raises(TrainConfigError, match=r"env_kwargs: object_size y = 0.200 m is too short"):
        train(TrainArgs(timesteps=8, out=str(tmp_path / "s"), overrides=short))
    assert not (tmp_path / "s").exists()
    with pytest.raises(SystemExit):
        main(["--timesteps", "8", "--out", str(tmp_path), "--set", "env_kwargs.speed=2.0"])


def test_same_seed_same_policy_in_and_out_of_subprocesses(tmp_path):
    def weights(seed: int, subprocess: bool, name: str):
        train(
            TrainArgs(
                timesteps=64,
                seed=seed,
                out=str(tmp_path / name),
                overrides=(*TINY, "eval_episodes=0"),
                subprocess=subprocess,
                progress_bar=False,
            )
        )
        model = PPO.load(tmp_path / name / "model.zip", device="cpu")
        return [p.detach().clone() for p in model.policy.parameters()]

    first = weights(1, False, "a")
    for a, b in zip(first, weights(1, True, "b"), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    assert any(not torch.equal(a, b) for a, b in zip(first, weights(2, False, "c"), strict=True))
