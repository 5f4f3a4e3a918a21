"""The RLlib backend of training.train: a few PPO iterations on a local Ray instance (2 CPUs),
the run directory, evaluation of the result, resuming, damaged checkpoints, bad input; MAPPO
(``--critic central``): the state in the observations, a critic that reads only the state, a
run, its evaluation and its resumption."""

from __future__ import annotations

import json
import os
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")

import torch  # noqa: E402
from gymnasium.spaces import Box  # noqa: E402
from ray.rllib.core.columns import Columns  # noqa: E402
from tiny_training import TINY_RLLIB  # noqa: E402

from coop_envs import cli  # noqa: E402
from coop_envs.carry_v1 import parallel_env  # noqa: E402
from coop_envs.envs.parallel_env import CarryParallelEnv  # noqa: E402
from training import evaluate  # noqa: E402
from training.checkpoints import CheckpointError  # noqa: E402
from training.evaluate import load_policy  # noqa: E402
from training.rllib_backend import (  # noqa: E402
    CRITICS,
    WORKER_NICENESS,
    _filters,
    _start_ray,
    latest_rllib_checkpoint,
    ppo_config,
    rllib_section,
    verify_checkpoint,
)
from training.rllib_env import StateObservationEnv, sizes  # noqa: E402
from training.rllib_module import ResidualPPOModule  # noqa: E402
from training.train import (  # noqa: E402
    DEFAULT_CONFIG,
    ENV_VERSIONS,
    TrainArgs,
    TrainConfigError,
    evaluation_row,
    load_config,
    main,
    train,
)


def _argv(out, timesteps: int, runners: int, *extra: str) -> list[str]:
    argv = ["--backend", "rllib", "--timesteps", str(timesteps), "--seed", "3", "--out", str(out)]
    argv += ["--num-env-runners", str(runners), *extra]
    for override in TINY_RLLIB:
        argv += ["--set", override]
    return argv


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def run(local_ray, tmp_path_factory):
    out = tmp_path_factory.mktemp("rllib_run")
    assert main(_argv(out, 80, 1)) == 0
    return out


def _optimiser_steps(checkpoint) -> float:
    with (checkpoint / "learner_group" / "learner" / "state.pkl").open("rb") as f:
        state = pickle.load(f)
    (optimiser,) = state["optimizer"].values()
    return max(p["step"] for p in optimiser["state"]["state"].values())


def test_run_writes_config_model_checkpoints_and_logs(run):
    for name in ("config.yaml", "summary.json", "evaluations.json"):
        assert (run / name).is_file(), name
    for name in ("model", "best_model"):
        verify_checkpoint(run / name)
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "rllib_40_steps",
        "rllib_80_steps",
    ]
    assert any((run / "tb").rglob("events.out.tfevents.*"))
    summary = json.loads((run / "summary.json").read_text())
    assert summary["backend"] == "rllib" and summary["policies"] == "shared"
    assert summary["agent_steps"] == 80 and summary["env_steps"] == 40
    assert summary["env_steps_per_s"] > 0 and summary["num_env_runners"] == 1
    # the test's own Ray instance, found initialised: the run neither started nor stopped it
    # (joining a cluster: tests/test_training_rllib_cluster.py)
    assert summary["ray"]["gcs_address"] == ray.get_runtime_context().gcs_address
    assert summary["ray"]["started"] is False and summary["ray"]["address"] is None
    assert summary["ray"]["cpus"] == 2.0 and summary["ray"]["nodes"] == 1
    evaluations = json.loads((run / "evaluations.json").read_text())
    assert [e["timesteps"] for e in evaluations] == [0, 40, 80]
    config = yaml.safe_load((run / "config.yaml").read_text())
    assert config["backend"] == "rllib" and config["args"]["backend"] == "rllib"
    assert config["rllib"]["num_env_runners"] == 1 and config["env_kwargs"]["max_cycles"] == 10
    assert config["ppo"]["learning_rate"] == 1e-4  # from the file, read as for SB3


def test_the_starting_policy_is_the_analytic_controller(run):
    config = yaml.safe_load((run / "config.yaml").read_text())
    zero = evaluation_row(
        config["env_kwargs"], [config["eval_seed"]], lambda obs: np.zeros((2, 22)), 0
    )
    assert json.loads((run / "evaluations.json").read_text())[0] == zero


def test_evaluate_takes_the_run_directory_or_a_checkpoint(run, tmp_path, capsys):
    path = tmp_path / "eval.json"
    argv = ["--model", str(run), "--episodes", "1", "--json", str(path), "--max-cycles", "5"]
    assert evaluate.main(argv) == 0
    table = capsys.readouterr().out
    assert "residual" in table and "zero_residual" in table
    assert set(json.loads(path.read_text())["summary"]) == {"residual", "zero_residual"}
    act, config = load_policy(run / "checkpoints" / "rllib_40_steps")
    actions = act(np.zeros((2, 153), dtype=np.float32))
    assert actions.shape == (2, 22) and np.all(np.abs(actions) <= 1.0)
    assert config["backend"] == "rllib"


def test_a_killed_run_resumes_from_its_last_checkpoint(run, tmp_path):
    killed = tmp_path / "killed"
    shutil.copytree(run, killed)
    # as if killed while writing the checkpoint at 80: the one at 40 is the newest complete one
    shutil.rmtree(killed / "model")
    (killed / "summary.json").unlink()
    (killed / "checkpoints" / "rllib_80_steps").rename(
        killed / "checkpoints" / ".rllib_80_steps.partial"
    )
    evaluations = json.loads((killed / "evaluations.json").read_text())
    (killed / "evaluations.json").write_text(json.dumps(evaluations[:2]))
    assert latest_rllib_checkpoint(killed / "checkpoints").name == "rllib_40_steps"
    assert main(["--resume", str(killed)]) == 0
    summary = json.loads((killed / "summary.json").read_text())
    assert summary["resumed_from"] == 40 and summary["agent_steps"] == 80
    assert [e["timesteps"] for e in summary["evaluations"]] == [0, 40, 80]
    # the optimiser's state carried over: Adam's step count goes on from the checkpoint's
    resumed = killed / "checkpoints" / "rllib_80_steps"
    assert _optimiser_steps(resumed) == _optimiser_steps(run / "checkpoints" / "rllib_80_steps")
    assert _optimiser_steps(resumed) == 2 * _optimiser_steps(run / "checkpoints" / "rllib_40_steps")


def test_damaged_checkpoints_are_refused_with_the_file_named(run, tmp_path):
    damaged = tmp_path / "damaged"
    shutil.copytree(run, damaged)
    checkpoint = damaged / "checkpoints" / "rllib_80_steps"
    module = checkpoint / "learner_group" / "learner" / "rl_module" / "shared" / "module_state.pkl"
    module.write_bytes(module.read_bytes()[:100])
    with pytest.raises(CheckpointError) as error:
        verify_checkpoint(checkpoint)
    assert str(error.value).startswith(f"checkpoint file {module} is truncated or damaged")
    with pytest.raises(CheckpointError, match=str(module)):
        train(TrainArgs(backend="rllib", out=str(damaged), resume=True, timesteps=120))
    state = checkpoint / "env_runner" / "state.pkl"
    module.unlink()
    with pytest.raises(CheckpointError, match=f"checkpoint file {module} is missing"):
        verify_checkpoint(checkpoint)
    shutil.copy(run / "checkpoints" / "rllib_80_steps" / module.relative_to(checkpoint), module)
    data = bytearray(state.read_bytes())
    data[-1] ^= 0xFF
    state.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match=f"checkpoint file {state} is damaged"):
        verify_checkpoint(checkpoint)
    with pytest.raises(SystemExit):  # the command line prints the message and exits 2
        main(["--resume", str(damaged)])


def test_one_module_per_agent_trains_in_process_and_evaluates(local_ray, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = Path("per_agent")  # relative, as the docs' commands write it (pyarrow refused it once)
    threads = torch.get_num_threads()
    assert main(_argv(out, 40, 0, "--policies", "per_agent", "--set", "eval_episodes=0")) == 0
    assert torch.get_num_threads() == threads  # the learner's threads (1) are this run's only
    modules = out / "model" / "learner_group" / "learner" / "rl_module"
    assert sorted(p.name for p in modules.iterdir() if p.is_dir()) == ["humanoid_0", "humanoid_1"]
    act, _ = load_policy(out)
    assert act.mapping == {"humanoid_0": "humanoid_0", "humanoid_1": "humanoid_1"}
    assert act(np.zeros((2, 153), dtype=np.float32)).shape == (2, 22)


@pytest.mark.parametrize("env", ["carry_v1", "carry_v2"])
def test_the_configuration_builds_no_environment(monkeypatch, env):
    # the RLlib start-up builds the env once, in training.train's check of env_kwargs: the
    # module's input size comes from the robot count, the version and the robot alone. Under
    # carry_v2 (174 entries, not 153) a size from the robot count alone had the policy read
    # v1's share of the observation and the central critic the rest of it before the state
    entry = load_config(DEFAULT_CONFIG, env)
    env_kwargs = {**entry["env_kwargs"], "n_robots": 2, "version": ENV_VERSIONS[env]}
    n_obs, _ = sizes(env_kwargs)
    assert n_obs == (153 if env == "carry_v1" else 174)

    def refuse(self, **kwargs):
        raise AssertionError("ppo_config built an environment")

    monkeypatch.setattr(CarryParallelEnv, "__init__", refuse)
    for critic in CRITICS:
        section = rllib_section(entry, None, None, critic)
        config = ppo_config(entry, env_kwargs, section, 0, 1, "cpu")
        (spec,) = config.rl_module_spec.rl_module_specs.values()
        assert spec.model_config["obs_size"] == n_obs and spec.model_config["critic"] == critic
        assert config.sample_timeout_s is None  # a slow rollout is waited for, not dropped


def test_a_local_instance_runs_the_env_runners_at_normal_priority(monkeypatch):
    # Ray's default worker niceness is 15: the env runners would yield to any other work while
    # the learner does not. What ray.init sees of the variable is what its raylet reads.
    import ray

    seen = []
    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", lambda **kwargs: seen.append(os.environ.get(WORKER_NICENESS)))
    section = rllib_section(load_config(DEFAULT_CONFIG, "carry_v1"), None, 1, None)
    monkeypatch.delenv(WORKER_NICENESS, raising=False)
    assert _start_ray(None, section) and seen == ["0"]
    monkeypatch.setenv(WORKER_NICENESS, "10")  # the user's choice wins
    assert _start_ray(None, section) and seen == ["0", "10"]


def test_bad_input_is_explained(tmp_path, capsys):
    with pytest.raises(TrainConfigError, match=r"apply to the rllib backend only"):
        TrainArgs(policies="shared")
    with pytest.raises(TrainConfigError, match=r"\['critic'\] apply to the rllib backend only"):
        TrainArgs(critic="central")
    with pytest.raises(TrainConfigError, match=r"use num_env_runners"):
        TrainArgs(backend="rllib", n_envs=2)
    base = {"backend": "rllib", "out": str(tmp_path / "bad"), "timesteps": 40}
    cases = {
        "rllib.workers=2": r"rllib section has unknown keys \['workers'\]",
        "rllib.policies=each": r"rllib.policies must be one of \['shared', 'per_agent'\]",
        "rllib.critic=both": r"rllib.critic must be one of \['local', 'central'\]",
        "rllib.learner_threads=0": r"rllib.learner_threads must be an integer ≥ 1 or null",
        "ppo.use_sde=true": r"ppo keys \['use_sde'\] have no RLlib counterpart",
        "ppo.batch_size=100000": r"ppo.batch_size 100000 exceeds the rollout",
        "action_components=[force_gain]": r"action_components is supported by the sb3 backend",
        "action_prior=['*:force_gain=1']": r"action_prior is supported by the sb3 backend",
    }
    for override, message in cases.items():
        with pytest.raises(TrainConfigError, match=message):
            train(TrainArgs(**base, overrides=(override,)))
    with pytest.raises(TrainConfigError, match=r"no config.yaml there"):
        train(TrainArgs(backend="rllib", out=str(tmp_path), resume=True))
    # through the coop-envs entry point: the module's own error
    with pytest.raises(SystemExit):
        cli.main(["train", "--timesteps", "8", "--out", str(tmp_path), "--policies", "shared"])
    assert "apply to the rllib backend only" in capsys.readouterr().err


# ------------------------------------------------------------------ MAPPO (critic: central)
def test_the_state_env_appends_the_state_to_each_agents_observation():
    kwargs = {"max_cycles": 3}
    n_obs, n_state = sizes(kwargs)
    plain = parallel_env(**kwargs)
    env = StateObservationEnv(parallel_env(**kwargs))
    assert env.get_observation_space("humanoid_0").shape == (n_obs + n_state,)
    observations, _ = env.reset(seed=5)
    expected, _ = plain.reset(seed=5)
    zero = {agent: np.zeros(22, dtype=np.float32) for agent in expected}
    for _ in range(2):  # after the reset, then after a step
        state = env.par_env.state()
        assert state.shape == (n_state,) and np.ptp(state) > 0
        for agent in expected:
            assert observations[agent].dtype == np.float32
            np.testing.assert_array_equal(observations[agent][:n_obs], expected[agent])
            np.testing.assert_array_equal(observations[agent][n_obs:], state)
        observations, *_ = env.step(zero)
        expected, *_ = plain.step(zero)


def _module(critic: str, n_obs: int = 6, n_state: int = 4) -> ResidualPPOModule:
    n_all = n_obs + n_state if critic == "central" else n_obs
    return ResidualPPOModule(
        observation_space=Box(-np.inf, np.inf, (n_all,), np.float32),
        action_space=Box(-1.0, 1.0, (3,), np.float32),
        model_config={
            "pi_hiddens": [8],
            "vf_hiddens": [8],
            "activation": "Tanh",
            "log_std_init": 0.0,
            "zero_init_action": False,
            "critic": critic,
            "obs_size": n_obs,
        },
    )


def test_the_central_critic_reads_the_state_and_the_policy_the_observation():
    torch.manual_seed(0)
    module = _module("central")
    x = torch.randn(5, 10)
    new_state, new_obs = x.clone(), x.clone()
    new_state[:, 6:] += 1.0  # only the state changes
    new_obs[:, :6] += 1.0  # only the agent's observation changes

    def value(batch):
        return module.compute_values({Columns.OBS: batch})

    def action(batch):
        return module.forward_inference({Columns.OBS: batch})[Columns.ACTION_DIST_INPUTS]

    assert not torch.allclose(value(new_state), value(x))
    torch.testing.assert_close(value(new_obs), value(x))
    torch.testing.assert_close(action(new_state), action(x))
    assert not torch.allclose(action(new_obs), action(x))
    # the evaluation's mean action takes the agent's observation alone
    torch.testing.assert_close(module.deterministic_action(x[:, :6]), action(x)[:, :3])
    # independent PPO: the value function reads the agent's observation
    local = _module("local")
    y = torch.randn(5, 6)
    assert not torch.allclose(
        local.compute_values({Columns.OBS: y + 1.0}), local.compute_values({Columns.OBS: y})
    )
    with pytest.raises(ValueError, match=r"critic 'central' needs observations"):
        _module("central", n_obs=6, n_state=0)


@pytest.fixture(scope="module")
def mappo_run(local_ray, tmp_path_factory):
    out = tmp_path_factory.mktemp("mappo_run")
    assert main(_argv(out, 80, 1, "--critic", "central")) == 0
    return out


def test_mappo_trains_and_evaluates_on_the_policy_alone(mappo_run, tmp_path, capsys):
    config = yaml.safe_load((mappo_run / "config.yaml").read_text())
    assert config["rllib"]["critic"] == "central" and config["args"]["critic"] == "central"
    assert json.loads((mappo_run / "summary.json").read_text())["critic"] == "central"
    evaluations = json.loads((mappo_run / "evaluations.json").read_text())
    assert [e["timesteps"] for e in evaluations] == [0, 40, 80]
    act, _ = load_policy(mappo_run)
    module = act.modules["shared"]
    n_obs, n_state = sizes(config["env_kwargs"])
    assert module.critic == "central" and module.observation_space.shape == (n_obs + n_state,)
    # the policy sees the agent's observation through the first n_obs entries of the filter
    env = parallel_env(**config["env_kwargs"])
    observations, _ = env.reset(seed=11)
    obs = np.stack(list(observations.values()))
    full = np.concatenate([obs, np.stack([env.state()] * 2)], axis=1)
    with (mappo_run / "model/env_runner/env_to_module_connector/MeanStdFilter/state.pkl").open(
        "rb"
    ) as f:
        connector = {"MeanStdFilter": pickle.load(f)}
    whole = _filters(connector, {a: n_obs + n_state for a in act.mapping})
    for i, agent in enumerate(act.mapping):
        assert act.filters[agent].shape == (n_obs,)
        own = act.filters[agent].running_stats
        np.testing.assert_array_equal(own.mean, whole[agent].running_stats.mean[:n_obs])
        np.testing.assert_array_equal(own.std, whole[agent].running_stats.std[:n_obs])
        np.testing.assert_array_equal(
            act.filters[agent](obs[i], update=False),
            whole[agent](full[i], update=False)[:n_obs],
        )
        x = torch.as_tensor(whole[agent](full[i], update=False), dtype=torch.float32)[None]
        mean = module.forward_inference({Columns.OBS: x})[Columns.ACTION_DIST_INPUTS][0, :22]
        np.testing.assert_allclose(act(obs)[i], np.clip(mean.numpy(), -1, 1), atol=1e-6)
    path = tmp_path / "eval.json"
    argv = ["--model", str(mappo_run), "--episodes", "1", "--json", str(path), "--max-cycles", "5"]
    assert evaluate.main(argv) == 0
    assert "zero_residual" in capsys.readouterr().out


def test_mappo_resumes_with_its_critic(mappo_run, tmp_path, capsys):
    killed = tmp_path / "killed"
    shutil.copytree(mappo_run, killed)
    shutil.rmtree(killed / "model")
    shutil.rmtree(killed / "checkpoints" / "rllib_80_steps")
    evaluations = json.loads((killed / "evaluations.json").read_text())
    (killed / "evaluations.json").write_text(json.dumps(evaluations[:2]))
    with pytest.raises(SystemExit):
        main(["--resume", str(killed), "--critic", "local"])
    assert "--resume takes ['critic'] from the run's config.yaml" in capsys.readouterr().err
    assert main(["--resume", str(killed)]) == 0
    summary = json.loads((killed / "summary.json").read_text())
    assert summary["resumed_from"] == 40 and summary["agent_steps"] == 80
    assert summary["critic"] == "central"
    act, _ = load_policy(killed)
    assert act.modules["shared"].critic == "central"
