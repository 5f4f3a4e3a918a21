"""From the policy's output to the environment's action (a subset of the components, a prior
residual): parsing, the SB3 adapter, a run that trains, evaluates and resumes on them."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from tests.tiny_training import TINY
from training.action_map import expand_actions, resolve_components, resolve_prior
from training.constant import constant_policy
from training.evaluate import load_policy
from training.train import (
    TrainArgs,
    TrainConfigError,
    evaluation_row,
    load_config,
    resume_args,
    train,
)
from training.vec_env import ActionMapVecEnv, carry_vec_env

SUBSET = "action_components=[internal_force.x, 21, internal_force.y]"
PRIOR = "action_prior=['0:internal_force.z=0.25', '1:internal_force.z=-0.25']"  # outside SUBSET


def test_components_are_named_or_indexed_and_sorted():
    assert resolve_components(None) is None
    assert resolve_components(["force_gain", "internal_force.x", 16]) == (15, 16, 21)
    assert resolve_components((0,)) == (0,)


@pytest.mark.parametrize(
    "spec, message",
    [
        ("force_gain", "must be a list"),
        ([], "is empty"),
        (["internal_force.w"], "unknown component 'internal_force.w'"),
        ([22], "component 22 is not in 0–21"),
        ([True], "neither a name nor an index"),
        ([15, "internal_force.x"], "names a component twice"),
    ],
)
def test_a_bad_subset_says_what_was_wrong(spec, message):
    with pytest.raises(ValueError, match=message):
        resolve_components(spec)


def test_the_yaml_entry_checks_and_names_the_subset():
    entry = load_config("training/hyperparams/ppo.yaml", "carry_v1", [SUBSET])
    assert entry["action_components"] == ["internal_force.x", "internal_force.y", "force_gain"]
    assert load_config("training/hyperparams/ppo.yaml", "carry_v1")["action_components"] is None
    with pytest.raises(TrainConfigError, match="unknown component 'nope'"):
        load_config("training/hyperparams/ppo.yaml", "carry_v1", ["action_components=[nope]"])


def test_expanded_actions_are_zero_outside_the_subset():
    full = expand_actions(np.array([[0.5, -1.0], [0.25, 1.0]]), (15, 21))
    assert full.shape == (2, 22)
    np.testing.assert_array_equal(full[:, [15, 21]], [[0.5, -1.0], [0.25, 1.0]])
    assert np.count_nonzero(full) == 4
    with pytest.raises(ValueError, match=r"expected \(n, 2\) actions"):
        expand_actions(np.zeros((2, 3)), (15, 21))


def test_a_prior_is_per_agent_checked_and_later_entries_win():
    prior = resolve_prior(["*:force_gain=0.5", "0:internal_force.x=-0.5", "1:15=0.5", "1:21=0"], 2)
    expected = np.zeros((2, 22))
    expected[:, 15] = [-0.5, 0.5]
    expected[0, 21] = 0.5
    np.testing.assert_array_equal(prior, expected)
    assert resolve_prior(None, 2) is None and resolve_prior([], 2) is None
    assert resolve_prior(["*:15=0.5", "3:15=0.5"], None) is None  # only checked
    with pytest.raises(ValueError, match=r"must be a list of AGENT:COMPONENT=VALUE"):
        resolve_prior("0:15=0.5", 2)
    with pytest.raises(ValueError, match=r"action_prior '2:15=0\.5': agent 2 does not exist"):
        resolve_prior(["2:15=0.5"], 2)
    with pytest.raises(ValueError, match=r"must lie in \[-1, 1\], got 2.0"):
        resolve_prior(["0:15=2"], None)
    with pytest.raises(ValueError, match=r"takes AGENT:COMPONENT=VALUE strings, got 0\.5"):
        resolve_prior([0.5], 2)


def test_the_prior_is_added_per_agent_of_each_team_and_the_sum_clipped():
    prior = np.zeros((2, 22))
    prior[:, 15] = [-0.5, 0.5]
    actions = np.array([[0.25], [0.75], [-1.0], [0.0]])  # two teams of two agents
    full = expand_actions(actions, (15,), prior)
    np.testing.assert_array_equal(full[:, 15], [-0.25, 1.0, -1.0, 0.5])
    assert np.count_nonzero(np.delete(full, 15, axis=1)) == 0
    every = np.full((2, 22), 0.25)
    np.testing.assert_array_equal(expand_actions(every, None, prior)[:, 15], [-0.25, 0.75])
    assert expand_actions(every, None) is every  # no prior, all components: as sent
    rounded = expand_actions(np.zeros((2, 1), np.float32), (15,), np.full((2, 22), 0.3))
    assert rounded.dtype == np.float64 and rounded[0, 15] == 0.3  # the prior is not rounded
    with pytest.raises(ValueError, match="3 action rows are not whole teams of the prior's 2"):
        expand_actions(np.zeros((3, 1)), (15,), prior)
    with pytest.raises(ValueError, match=r"expected \(n, 22\) actions for all components"):
        expand_actions(np.zeros((2, 3)), None, prior)


def test_the_adapter_sends_the_full_action_to_the_environment():
    base = carry_vec_env({"max_cycles": 3, "settle_time": 0.0}, 1, subprocess=False)
    venv = ActionMapVecEnv(base, (15, 21))
    try:
        assert venv.action_space.shape == (2,)
        assert venv.num_envs == base.num_envs == 2
        sent = []
        step_async = base.step_async
        base.step_async = lambda actions: (sent.append(actions), step_async(actions))[1]
        venv.reset()
        obs, rewards, _, _ = venv.step(np.array([[0.5, 1.0], [-0.5, -1.0]]))
        assert obs.shape == (2, base.observation_space.shape[0]) and np.all(np.isfinite(rewards))
        assert sent[0].shape == (2, 22)
        np.testing.assert_array_equal(sent[0][:, [15, 21]], [[0.5, 1.0], [-0.5, -1.0]])
        with pytest.raises(ValueError, match="wraps an environment with 22 action components"):
            ActionMapVecEnv(venv, (0,))
        prior = np.zeros((2, 22))
        prior[:, 17] = [0.25, -0.25]
        with_prior = ActionMapVecEnv(base, (15, 21), prior)
        with_prior.step(np.array([[0.5, 1.0], [-0.5, -1.0]]))
        np.testing.assert_array_equal(sent[1][:, 17], [0.25, -0.25])  # outside the subset
        np.testing.assert_array_equal(sent[1][:, [15, 21]], [[0.5, 1.0], [-0.5, -1.0]])
        with pytest.raises(ValueError, match=r"the prior must be \(n_agents, 22\)"):
            ActionMapVecEnv(base, None, np.zeros((3, 22)))
    finally:
        venv.close()


def test_a_run_on_a_subset_with_a_prior_trains_evaluates_and_resumes(tmp_path):
    out = tmp_path / "run"
    args = TrainArgs(
        timesteps=64,
        out=str(out),
        overrides=(*TINY, SUBSET, PRIOR),
        n_envs=1,
        subprocess=False,
        progress_bar=False,
    )
    train(args)
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["action_components"] == ["internal_force.x", "internal_force.y", "force_gain"]
    act, _ = load_policy(out)
    actions = act(np.zeros((2, 153)))
    assert actions.shape == (2, 22)
    assert config["action_prior"] == ["0:internal_force.z=0.25", "1:internal_force.z=-0.25"]
    np.testing.assert_array_equal(actions[:, 17], [0.25, -0.25])  # the prior, as trained
    # the step-0 evaluation of the zero-initialised policy is the prior alone
    first = json.loads((out / "evaluations.json").read_text())[0]
    prior = resolve_prior(config["action_prior"], 2)
    seeds = [config["eval_seed"] + k for k in range(config["eval_episodes"])]
    alone = evaluation_row(config["env_kwargs"], seeds, constant_policy(prior), 0)
    assert first == alone
    assert np.count_nonzero(np.delete(actions, [15, 16, 17, 21], axis=1)) == 0
    summary = train(resume_args(out, timesteps=128, subprocess=False, progress_bar=False))
    assert summary["resumed_from"] is not None and summary["agent_steps"] >= 128
