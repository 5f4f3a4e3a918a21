"""The aggregate statistics of several training runs (rliable's IQM and bootstrap interval)
and the report of a recipe's runs (python -m training.aggregate)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from training.aggregate import held_out_table, learning_curve, main, markdown
from training.statistics import bootstrap_interval, interquartile_mean


def test_the_iqm_is_the_mean_of_the_middle_half():
    assert interquartile_mean([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0]) == 4.5  # 3..6
    assert interquartile_mean([[1.0, 2.0], [3.0, 4.0]]) == 2.5  # pooled; 4 // 4 = 1 cut: 2, 3
    assert interquartile_mean([1.0, 2.0, 9.0]) == 4.0  # fewer than four: the mean
    with pytest.raises(ValueError, match="scores is empty"):
        interquartile_mean([])
    with pytest.raises(ValueError, match="must be finite"):
        interquartile_mean([1.0, np.nan])


def test_the_bootstrap_resamples_whole_runs():
    # every run's episodes are equal within the run: any resample's IQM is a mean of run values
    runs = np.array([[10.0, 10.0], [12.0, 12.0], [20.0, 20.0]])
    point, low, high = bootstrap_interval(runs, resamples=500, seed=1)
    assert point == interquartile_mean(runs)
    assert 10.0 <= low <= point <= high <= 20.0 and low < high
    assert bootstrap_interval(runs, resamples=500, seed=1) == (point, low, high)  # reproducible
    same = bootstrap_interval(np.full((3, 4), 7.0))
    assert same == (7.0, 7.0, 7.0)
    # the interval narrows with more runs of the same spread
    wide = bootstrap_interval([9.0, 11.0, 10.0])
    narrow = bootstrap_interval(np.tile([9.0, 11.0, 10.0], 30))
    assert narrow[2] - narrow[1] < wide[2] - wide[1]
    with pytest.raises(ValueError, match="confidence must lie in"):
        bootstrap_interval(runs, confidence=1.0)
    with pytest.raises(ValueError, match=r"scores must be \(runs,\) or \(runs, episodes\)"):
        bootstrap_interval(np.zeros((0, 3)))


def _rows(values, steps=(0, 10, 20)):
    pairs = zip(steps, values, strict=True)
    return [{"timesteps": s, "internal_force_peak_N": v} for s, v in pairs]


def test_the_learning_curve_is_taken_where_every_run_evaluated():
    curve = learning_curve([_rows([20.0, 15.0, 12.0]), _rows([20.0, 14.0], steps=(0, 10))])
    assert curve["timesteps"] == [0, 10]
    assert curve["runs"] == [[20.0, 15.0], [20.0, 14.0]]
    assert curve["iqm"] == [20.0, 14.5] and curve["low"][0] == curve["high"][0] == 20.0
    with pytest.raises(ValueError, match="share no evaluated agent-step count"):
        learning_curve([_rows([1.0], steps=(0,)), _rows([1.0], steps=(5,))])
    with pytest.raises(ValueError, match="has no 'zmp_margin_min_m'"):
        learning_curve([_rows([1.0, 2.0, 3.0])], "zmp_margin_min_m")


def _episode(peak, margin=0.04, error=0.002, fell=False):
    return {
        "fell": fell,
        "robots_metrics": [{"zmp_margin_min_m": margin}],
        "internal": {"team": {"peak_N": peak, "rms_N": 1.0, "spikes": 0, "peak_Nm": 1.0}},
        "object_position_error_max_m": error,
        "distance_carried_m": 1.0,
        "path_length_carried_m": 1.0,
    }


def _comparison(residual, zero, seeds=(1000, 1001)):
    return {
        "seeds": list(seeds),
        "runs": {
            "residual": [_episode(p) for p in residual],
            "zero_residual": [_episode(p) for p in zero],
        },
    }


def test_the_held_out_table_compares_on_the_same_seeds(tmp_path):
    zero = [20.0, 22.0]
    comparisons = [_comparison([10.0, 12.0], zero), _comparison([14.0, 16.0], zero)]
    constant = {"seeds": [1000, 1001], "runs": {"residual": [_episode(12.0), _episode(14.0)]}}
    table = held_out_table(comparisons, constant, ["s0", "s1"])
    assert [row["run"] for row in table["runs"]] == ["s0", "s1"]
    assert table["runs"][0]["vs_zero_pct"] == pytest.approx(100 * (11.0 / 21.0 - 1))
    assert table["runs"][1]["vs_constant_pct"] == pytest.approx(100 * (15.0 / 13.0 - 1))
    assert table["iqm_N"] == pytest.approx(13.0)  # 10, 12, 14, 16: the middle two
    assert table["iqm_vs_constant_pct"] == pytest.approx(0.0)
    text = markdown(table)
    assert "| s0 | 0/2 | 40.0 | 11.0 / 12.0 | 2.0 | -47.6 % | -15.4 % |" in text
    with pytest.raises(ValueError, match="compare runs on the same seeds"):
        held_out_table([comparisons[0], _comparison([1.0, 2.0], zero, seeds=(5, 6))])
    # the command line: learning curve and table from run directories and JSON files
    runs, files = [], []
    for k, comparison in enumerate(comparisons):
        run = tmp_path / f"run{k}"
        run.mkdir()
        (run / "evaluations.json").write_text(json.dumps(_rows([20.0, 15.0 - k, 12.0])))
        runs.append(str(run))
        files.append(tmp_path / f"held{k}.json")
        files[-1].write_text(json.dumps(comparison))
    (tmp_path / "constant.json").write_text(json.dumps(constant))
    out = tmp_path / "report"
    argv = ["--runs", *runs, "--out", str(out), "--held-out", *map(str, files)]
    assert main([*argv, "--constant", str(tmp_path / "constant.json")]) == 0
    assert (out / "learning.png").is_file() and (out / "held_out.md").is_file()
    result = json.loads((out / "aggregate.json").read_text())
    assert result["curve"]["iqm"] == [20.0, 14.5, 12.0]
    with pytest.raises(SystemExit):
        main(["--runs", *runs, "--out", str(out), "--held-out", str(files[0])])
