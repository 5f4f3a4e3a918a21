"""coop_envs.sensitivity: pulse responses against the zero-action rollout of the same state."""

import json

import numpy as np
import pytest

from coop_envs import sensitivity


@pytest.fixture(scope="module")
def effects():
    # one state 0.2 s after the settle, 0.1 s after each pulse: a hand pulse and a dead one
    return sensitivity.sensitivity(states=1, start=0.2, horizon=0.1, components=[0, 20])


def test_a_hand_pulse_acts_and_an_internal_moment_pulse_does_not(effects):
    assert [(e.component, e.sign) for e in effects] == [(0, 1.0), (0, -1.0), (20, 1.0), (20, -1.0)]
    hand = effects[0]
    assert hand.acts() and abs(hand.dF_AB[0]) > 1.0  # 0.25 mm on a ≈ 1e5 N/m grasp
    assert hand.dF_AB.shape == hand.dmargin.shape == (1,)
    assert not effects[3].acts()
    names = sensitivity.component_names()
    assert len(names) == 22 and names[0] == "right_hand_position.x" and names[21] == "force_gain"


def test_the_table_and_the_command_line(effects, tmp_path, capsys):
    table = sensitivity.markdown_table(effects)
    assert table.count("\n") == 1 + len(effects) and "| 20 | internal_moment.z |" in table
    path = tmp_path / "s.json"
    argv = ["--states", "1", "--start", "0.1", "--horizon", "0.02", "--json", str(path)]
    assert sensitivity.main([*argv, "--set", "hand_rotation_bound=0"]) == 0
    rows = json.loads(path.read_text())["effects"]
    assert len(rows) == 44 and all(np.isfinite(r["dF_AB"]).all() for r in rows)
    assert "components that act on neither sign" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        sensitivity.main(["--states", "0"])


def test_a_held_pulse_lasts_and_cannot_outlast_the_horizon(effects):
    held = sensitivity.sensitivity(states=1, start=0.2, horizon=0.1, hold=0.06, components=[0])
    # the hand offset held for three decisions loads the grasp longer than the one-decision pulse
    assert abs(held[0].dF_AB[0]) > abs(effects[0].dF_AB[0])
    with pytest.raises(ValueError, match=r"hold \(0.2 s, 10 decisions\) must not exceed"):
        sensitivity.sensitivity(states=1, start=0.2, horizon=0.1, hold=0.2, components=[0])
    with pytest.raises(SystemExit):
        sensitivity.main(["--horizon", "0.1", "--hold", "0.5"])
