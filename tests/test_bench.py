"""coop_envs.bench: the figures count the work done and put time where it was spent."""

import time

import numpy as np
import pytest

from coop_envs import bench
from coop_envs.envs import batch as batch_module

DELAY_S = 0.02


def test_the_profile_puts_a_known_delay_in_its_own_phase(monkeypatch):
    """An observation made 20 ms slower shows in the ``observation`` phase and not in the
    batch's own share: a timer around the wrong code, or a phase left out of the table, fails
    here (no upper bound on the phase: the machine's load makes the rest of it vary)."""
    observe = batch_module.observe
    calls = []

    def slow_observe(*args, **kwargs):
        calls.append(None)
        time.sleep(DELAY_S)
        return observe(*args, **kwargs)

    monkeypatch.setattr(batch_module, "observe", slow_observe)
    r = bench.benchmark(2, steps=3, decision_period=0.01)
    # the reset's, the untimed first step's, 3 timed ones, and the reset after the truncation
    # at max_cycles = steps + 1 (not timed either)
    assert len(calls) == 6
    timed = 3
    observation = r["profile_s"]["observation"]
    assert observation >= DELAY_S * timed
    per_period = 1e6 * observation / (r["control_periods"] * 2)
    assert r["profile_us_per_robot_period"]["observation"] == pytest.approx(per_period)
    # the delay is not also counted in the batch's own share, nor anywhere else
    assert r["profile_s"]["other"] < DELAY_S * timed
    assert r["profile_s"]["physics"] > 0 and r["profile_s"]["controller.ik"] > 0


def test_counts_follow_the_configuration_and_the_batch():
    r = bench.benchmark(2, steps=2, decision_period=0.01, teams=2, threads=2)
    # 2 decisions of 2 periods of 5 substeps, for each of 2 teams
    assert r["substeps"] == 2 * 2 * 2 * 5 and r["control_periods"] == 2 * 2 * 2
    assert r["sim_s"] == pytest.approx(0.04)
    assert r["steps_per_s"] == pytest.approx(4 / r["wall_s"])
    # with threads the phases add up to CPU time, not wall time
    assert sum(r["profile_s"].values()) == pytest.approx(r["cpu_s"])


def test_the_peer_is_measured_on_a_fresh_setup():
    """Gymnasium's Humanoid-v5 imports with the package's dependencies (imageio): the column a
    user compares us by is never empty out of the box."""
    cost = bench.humanoid_v5_cost(steps=20)
    assert cost is not None and np.isfinite(cost) and cost > 0


def test_cli_prints_the_tables(capsys, tmp_path):
    out = tmp_path / "bench.json"
    args = ["--robots", "2", "--steps", "1", "--decision-period", "0.005", "--json", str(out)]
    assert bench.main(args) == 0
    text = capsys.readouterr().out
    assert "| 2 |" in text and "controller.ik" in text
    assert "phase [µs per robot per control period]" in text and "step / bare substeps ≤ 2" in text
    assert "not measured" not in text
    assert out.read_text().startswith("[")
    with pytest.raises(SystemExit):
        bench.main(["--steps", "0"])


def test_against_pairs_each_team_size_and_batch_side_by_side(monkeypatch, tmp_path):
    """--against with --teams: every (n, B) row holds each side's figure of every repeat, in
    order, and the ratio is this tree's over the reference's (the subprocesses faked)."""
    runs = []

    def fake_run_side(tree, robots, steps, seed, out, teams):
        side = "ref" if tree == tmp_path else "new"
        runs.append((side, tuple(teams)))
        scale = 2.0 if side == "new" else 1.0
        return [
            {
                "robots": n,
                "teams": b,
                "steps_per_s": scale * (10 * n + b + len(runs)),
                "steps_per_cpu_s": scale * (10 * n + b + len(runs)) + 1.0,
            }
            for n in robots
            for b in teams
        ]

    monkeypatch.setattr(bench, "_export", lambda ref, folder: tmp_path)
    monkeypatch.setattr(bench, "_run_side", fake_run_side)
    result = bench.against("HEAD", [2, 4], steps=3, repeats=2, teams=[1, 32])
    assert runs == [("ref", (1, 32)), ("new", (1, 32))] * 2
    assert set(result["robots"]) == {"2", "2×32", "4", "4×32"}
    row = result["robots"]["4×32"]
    assert row["ref_steps_per_s"] == [40 + 32 + 1, 40 + 32 + 3]
    assert row["new_steps_per_s"] == [2 * (40 + 32 + 2), 2 * (40 + 32 + 4)]
    expected = np.median([2 * 74 / 73, 2 * 76 / 75])
    assert row["ratio_median"] == pytest.approx(expected)
    assert row["cpu_ratio_median"] == pytest.approx(np.median([149 / 74, 153 / 76]))
    table = bench._against_table(result)
    assert "| 4×32 |" in table and f"{2 * 74 / 73:.2f} / {2 * 76 / 75:.2f}" in table
