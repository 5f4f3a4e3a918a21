"""A constant residual: the action parser, the policy, and the CLI against the zero residual."""

from __future__ import annotations

import json

import numpy as np
import pytest

from training.action_map import parse_assignment
from training.constant import constant_policy, main

# no settle, 25 decisions (0.5 s): the metrics start 0.3 s in (episode.SETTLE_S)
SHORT = ["--set", "env_kwargs.max_cycles=25", "--set", "env_kwargs.settle_time=0.0"]


def test_an_action_names_its_agent_and_component_by_index_or_name():
    assert parse_assignment("0:15=-0.5", 2) == ([0], 15, -0.5)
    assert parse_assignment("1:internal_force.x=0.25", 2) == ([1], 15, 0.25)
    assert parse_assignment("*:force_gain=1", 4) == ([0, 1, 2, 3], 21, 1.0)
    assert parse_assignment("3:right_hand_position.x=-1", 4) == ([3], 0, -1.0)


@pytest.mark.parametrize(
    "text, message",
    [
        ("0=0.5", "AGENT:COMPONENT=VALUE"),
        ("0:15", "AGENT:COMPONENT=VALUE"),
        ("2:15=0.5", "agent 2 does not exist; there are 2"),
        ("a:15=0.5", "the agent must be an index or"),
        ("0:22=0.5", "component 22 is not in 0–21"),
        ("0:internal_force.w=0.5", "unknown component 'internal_force.w'"),
        ("0:15=x", "the value must be a number"),
        ("0:15=1.5", "must lie in [-1, 1], got 1.5"),
    ],
)
def test_a_bad_action_says_what_was_wrong(text, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        parse_assignment(text, 2)


def test_the_constant_policy_returns_its_actions_whatever_it_observes():
    actions = np.zeros((2, 22))
    actions[1, 21] = 0.5
    act = constant_policy(actions)
    out = act(np.ones((2, 153)))
    np.testing.assert_array_equal(out, actions)
    out[0, 0] = 1.0  # the caller's copy
    np.testing.assert_array_equal(act(np.zeros((2, 153))), actions)
    with pytest.raises(ValueError, match="the constant has 2 agents, the environment 4"):
        act(np.zeros((4, 177)))
    with pytest.raises(ValueError, match=r"must be \(n_agents, 22\)"):
        constant_policy(np.zeros((2, 21)))
    with pytest.raises(ValueError, match=r"must lie in \[-1, 1\]"):
        constant_policy(np.full((2, 22), 2.0))


def _run(tmp_path, *actions):
    path = tmp_path / "constant.json"
    argv = ["--episodes", "1", "--json", str(path), *SHORT]
    for text in actions:
        argv += ["--action", text]
    assert main(argv) == 0
    return json.loads(path.read_text())


def test_a_zero_constant_is_the_zero_residual_bit_for_bit(tmp_path):
    result = _run(tmp_path, "*:internal_force.x=0")
    constant, zero = result["runs"]["residual"][0], result["runs"]["zero_residual"][0]
    assert zero["internal"]["AB"]["rms_N"] > 0.0
    for key in ("internal", "object_position_error_max_m", "robots_metrics", "return_mean"):
        assert constant[key] == zero[key], key
    assert result["env_kwargs"]["max_cycles"] == 25
    assert result["env_kwargs"]["hand_rotation_bound"] == 0.0  # the YAML's env_kwargs


def test_a_constant_internal_force_offset_moves_the_internal_force(tmp_path):
    result = _run(tmp_path, "0:internal_force.x=-1", "1:internal_force.x=1")
    constant, zero = result["runs"]["residual"][0], result["runs"]["zero_residual"][0]
    assert constant["internal"]["AB"]["rms_N"] != zero["internal"]["AB"]["rms_N"]
    np.testing.assert_array_equal(
        result["actions"], [[0.0] * 15 + [-1.0] + [0.0] * 6, [0.0] * 15 + [1.0] + [0.0] * 6]
    )


def test_the_cli_rejects_a_bad_action_or_override(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["--action", "5:15=0.1", "--json", str(tmp_path / "x.json")])
    assert "agent 5 does not exist" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--action", "0:15=0.1", "--json", str(tmp_path / "x.json"), "--set", "nope.k=1"])
    assert "unknown section 'nope'" in capsys.readouterr().err
