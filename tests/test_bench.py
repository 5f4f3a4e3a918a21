"""coop_envs.bench: figures consistent with each other, CLI output."""

import pytest

from coop_envs import bench


def test_benchmark_figures_are_consistent():
    r = bench.benchmark(2, steps=3, decision_period=0.01)
    assert r["substeps"] == 3 * 2 * 5 and r["control_periods"] == 6
    assert r["sim_s"] == pytest.approx(0.03)
    assert r["real_time_factor"] == pytest.approx(r["sim_s"] / r["wall_s"])
    assert r["step_to_bare_ratio"] == pytest.approx(r["wall_s"] / r["bare_substeps_wall_s"])
    assert r["step_to_bare_ratio"] > 1.0  # an env step contains its substeps and more
    assert sum(r["profile_s"].values()) == pytest.approx(r["wall_s"])
    assert min(v for k, v in r["profile_s"].items() if k != "other") >= 0.0
    assert r["profile_s"]["physics"] > 0 and r["profile_s"]["controller.ik"] > 0


def test_a_batch_counts_every_team_and_threads_count_cpu_time():
    r = bench.benchmark(2, steps=2, decision_period=0.01, teams=2, threads=2)
    assert r["substeps"] == 2 * 2 * 2 * 5 and r["sim_s"] == pytest.approx(0.04)
    assert r["steps_per_s"] == pytest.approx(4 / r["wall_s"])
    assert r["steps_per_cpu_s"] == pytest.approx(4 / r["cpu_s"])
    assert sum(r["profile_s"].values()) == pytest.approx(r["cpu_s"])


def test_cli_prints_the_table(capsys, tmp_path):
    out = tmp_path / "bench.json"
    assert (
        bench.main(
            ["--robots", "2", "--steps", "1", "--decision-period", "0.005", "--json", str(out)]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "| 2 |" in text and "controller.ik" in text and "real-time factor ≥ 10" in text
    assert out.read_text().startswith("[")
    with pytest.raises(SystemExit):
        bench.main(["--steps", "0"])
