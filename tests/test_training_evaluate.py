"""Evaluation: the zero residual reproduces baselines.evaluate, a policy against it, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from baselines.evaluate import run_carry
from training.evaluate import (
    compare_policies,
    load_run,
    main,
    plot_learning_curve,
    run_episode,
    with_env_overrides,
)
from training.train import TrainArgs, train

# 0.5 s: the reset's 0.3 s settle (60 control periods), then 10 decisions of 4 periods each
ENV = {"max_cycles": 10}


@pytest.fixture(scope="module")
def model_path(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    overrides = (
        "ppo.n_steps=8",
        "ppo.batch_size=16",
        "ppo.n_epochs=1",
        "ppo.policy_kwargs.net_arch=[8]",
        "env_kwargs.max_cycles=25",
        "eval_episodes=1",  # the evaluation at step 0 only: evaluations.json for the curve
    )
    train(
        TrainArgs(
            timesteps=16,
            out=str(out),
            overrides=overrides,
            n_envs=1,
            subprocess=False,
            progress_bar=False,
        )
    )
    return out / "model.zip"


def test_zero_residual_reproduces_the_analytic_baseline():
    seed = 4
    ours = run_episode(ENV, seed)
    reference = run_carry(duration=0.5, seed=seed)
    for key in ("object_mass_kg", "fell", "object_position_error_max_m", "distance_carried_m"):
        assert ours[key] == pytest.approx(reference[key], rel=1e-12, abs=1e-15), key
    assert ours["push"] == pytest.approx(reference["push"])
    assert ours["internal_labels"] == reference["internal_labels"]
    for label in ("team", *reference["internal_labels"]):
        assert ours["internal"][label] == pytest.approx(reference["internal"][label], rel=1e-9)
    for a, b in zip(ours["robots_metrics"], reference["robots_metrics"], strict=True):
        assert a["fell"] is b["fell"] is False and a["time_of_fall_s"] is b["time_of_fall_s"]
        for key in ("zmp_margin_min_m", "zmp_margin_mean_m"):
            assert a[key] == pytest.approx(b[key], rel=1e-9), key
    assert ours["decision_steps"] == 10 and ours["sim_s"] == pytest.approx(0.5)


def test_a_residual_changes_the_metrics_and_is_recorded():
    push = run_episode(ENV, 4, lambda obs: np.full((obs.shape[0], 22), 0.8), record=True)
    zero = run_episode(ENV, 4)
    assert push["internal"]["team"]["peak_N"] != zero["internal"]["team"]["peak_N"]
    series = push["series"]
    assert series["t"].shape == (100,) and series["object"].shape == (100, 3)
    assert series["zmp_bounds_x"].shape == (100, 2, 2) and series["internal"].shape == (100, 18)
    assert np.isnan(series["zmp_bounds_x"][series["t"] <= 0.3]).all()


def test_compare_runs_both_on_the_same_seeds(model_path):
    model, config, normalizer = load_run(model_path)
    assert config["env_kwargs"]["max_cycles"] == 25
    comparison = compare_policies(model, {"max_cycles": 5}, [7, 8], normalizer=normalizer)
    assert comparison["seeds"] == [7, 8] and list(comparison["summary"]) == [
        "residual",
        "zero_residual",
    ]
    for name, runs in comparison["runs"].items():
        assert [r["seed"] for r in runs] == [7, 8], name
    masses = [[r["object_mass_kg"] for r in runs] for runs in comparison["runs"].values()]
    assert masses[0] == masses[1]
    assert comparison["summary"]["zero_residual"]["runs"] == 2


def test_command_line_writes_json_table_and_plots(model_path, tmp_path):
    path = tmp_path / "eval.json"
    argv = ["--model", str(model_path), "--episodes", "1", "--seed", "3", "--json", str(path)]
    argv += ["--table", str(tmp_path / "t.md"), "--plot", str(tmp_path / "plots")]
    assert main([*argv, "--max-cycles", "20"]) == 0
    result = json.loads(path.read_text())
    assert result["seeds"] == [3] and result["duration_s"] == pytest.approx(0.3 + 0.4)
    assert "series" not in result["runs"]["residual"][0]
    table = (tmp_path / "t.md").read_text()
    assert "| residual | 0/1 |" in table and "| zero_residual | 0/1 |" in table
    names = sorted(p.name for p in (tmp_path / "plots").iterdir())
    assert names == [
        "internal_wrench.png",
        "learning.png",
        "object_path.png",
        "summary.png",
        "zmp_x.png",
    ]


def test_missing_model_or_config_is_explained(model_path, tmp_path):
    with pytest.raises(FileNotFoundError) as error:
        load_run(tmp_path / "model.zip")
    assert str(error.value) == (
        f"no model at {tmp_path / 'model.zip'}; pass the model.zip that training wrote"
    )
    lonely = tmp_path / "model.zip"
    lonely.write_bytes(model_path.read_bytes())
    with pytest.raises(FileNotFoundError, match=r"no config\.yaml beside"):
        load_run(lonely)
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({"env_kwargs": {}}))
    assert load_run(lonely)[1] == {"env_kwargs": {}} and load_run(lonely)[2] is None
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({"normalize": {"obs": True}}))
    with pytest.raises(FileNotFoundError) as error:
        load_run(lonely)
    assert str(error.value) == (
        f"{lonely} was trained with observation normalisation but "
        f"{tmp_path / 'model.vecnormalize.pkl'} is missing; copy it along with the model"
    )


def test_learning_curve_needs_evaluations(tmp_path):
    with pytest.raises(ValueError, match="evaluations is empty"):
        plot_learning_curve([], tmp_path / "c.png")
    rows = [
        {"timesteps": 0, "return_mean": 1.0, "internal_force_peak_N": 30.0},
        {"timesteps": 10, "return_mean": 2.0, "internal_force_peak_N": None},
    ]
    assert plot_learning_curve(rows, tmp_path / "c.png").stat().st_size > 0


def test_set_evaluates_under_other_conditions_and_records_them(model_path, tmp_path):
    """``--set env_kwargs.sensor_faults=datasheet`` runs both policies with the faults (the
    episode differs from the clean one) and the JSON says so."""
    clean, faulty = tmp_path / "clean.json", tmp_path / "faulty.json"
    argv = ["--model", str(model_path), "--episodes", "1", "--seed", "3", "--max-cycles", "10"]
    assert main([*argv, "--json", str(clean)]) == 0
    assert main([*argv, "--json", str(faulty), "--set", "env_kwargs.sensor_faults=datasheet"]) == 0
    clean, faulty = json.loads(clean.read_text()), json.loads(faulty.read_text())
    assert "env_kwargs" not in clean
    assert faulty["env_kwargs"]["sensor_faults"] == "datasheet"
    assert faulty["env_kwargs"]["max_cycles"] == 10
    peak = [r["runs"]["zero_residual"][0]["internal"]["team"]["peak_N"] for r in (clean, faulty)]
    assert peak[0] != peak[1]


def test_set_refuses_what_the_policy_cannot_take():
    kwargs = {"n_robots": 2, "version": 1, "max_cycles": 10}
    assert with_env_overrides(kwargs, ["env_kwargs.push_force=0"])["push_force"] == 0
    assert with_env_overrides(kwargs, ["env_kwargs.n_robots=2"]) == kwargs
    assert kwargs == {"n_robots": 2, "version": 1, "max_cycles": 10}  # not changed in place
    with pytest.raises(ValueError, match=r"trained with version=1, which fixes its spaces"):
        with_env_overrides(kwargs, ["env_kwargs.version=2"])
    with pytest.raises(ValueError, match=r"trained with n_robots=2"):
        with_env_overrides(kwargs, ["env_kwargs.n_robots=4"])
    with pytest.raises(ValueError, match=r"must read env_kwargs\.KEY=VALUE"):
        with_env_overrides(kwargs, ["ppo.n_steps=8"])
    with pytest.raises(ValueError, match=r"must read env_kwargs\.KEY=VALUE"):
        with_env_overrides(kwargs, ["env_kwargs.max_cycles"])
    with pytest.raises(ValueError, match=r"the environment rejects"):
        with_env_overrides(kwargs, ["env_kwargs.sensor_faults=bogus"])
