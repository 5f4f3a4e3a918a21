"""Tests of coop_envs.soak: a tiny soak run at the default and at 40× hand bounds."""

from __future__ import annotations

import json

import pytest

from coop_envs import soak


def test_tiny_soak_counts_every_episode_end():
    result = soak.soak(2, steps=60, hand_scale=40.0, max_cycles=8, seed=2, teams=3)
    assert result["passed"], result
    assert result["exceptions"] == result["nonfinite_observations"] == 0
    assert result["nonfinite_rewards"] == result["ends_without_reason"] == 0
    ends = sum(result["episode_ends"].values())
    # every episode that ended was counted with its reason, and each end was followed by a reset
    # (the three teams' first resets besides)
    assert ends >= 4 and result["resets"] == ends + 3
    assert set(result["episode_ends"]) > {"truncated"}  # terminations too, with their reason
    assert result["rss_checked"] is False  # fewer than 1 000 resets: growth reported, not judged
    assert result["steps"] == 60 and result["robots"] == 2 and result["teams"] == 3


def test_soak_command_line_writes_json(tmp_path, capsys):
    path = tmp_path / "soak.json"
    code = soak.main(
        [
            "--steps",
            "12",
            "--robots",
            "2",
            "--max-cycles",
            "6",
            "--hand-scales",
            "1",
            "--teams",
            "1",
            "--json",
            str(path),
        ]
    )
    assert code == 0
    (result,) = json.loads(path.read_text())
    assert result["episode_ends"] == {"truncated": 2}
    assert "| 2 | 1 | 12 | 1 |" in capsys.readouterr().out


def test_soak_rejects_bad_arguments():
    with pytest.raises(ValueError, match=r"hand_scale must be a positive number, got -1"):
        soak.soak(2, steps=1, hand_scale=-1)
    with pytest.raises(SystemExit):
        soak.main(["--steps", "0"])


def test_soak_reports_its_progress_as_it_goes():
    import io

    stream = io.StringIO()
    result = soak.soak(2, steps=12, max_cycles=6, teams=2, progress_every=4, stream=stream)
    lines = stream.getvalue().splitlines()
    # after 4 and 8 of the 12 env steps (two teams step two env steps a batch step)
    assert [line.split(": ")[1].split(" env steps")[0] for line in lines] == ["4/12", "8/12"]
    assert all("exceptions 0" in line and "s left" in line for line in lines)
    assert result["passed"]
    with pytest.raises(ValueError, match="progress_every must be an integer ≥ 0"):
        soak.soak(2, steps=1, progress_every=-1)
