"""``python -m baselines.shake``: JSON, plot, and argument errors."""

import json

import pytest

from baselines import shake


def test_short_run_writes_json_and_plot(tmp_path):
    """To 0.1 s past the lift: the exit status, the JSON's metrics and the figure."""
    status = shake.main(
        [
            "--squeeze",
            "10",
            "--seed",
            "1",
            "--json",
            str(tmp_path / "m.json"),
            "--plot",
            str(tmp_path / "plots"),
            "--stop-after",
            "0.9",
        ]
    )
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert status == 0
    for key in (
        "dropped",
        "not_lifted",
        "fell",
        "slip_max_m",
        "slip_rotation_max_rad",
        "cone_margin_min_N",
        "object_position_error_max_m",
        "object_orientation_error_max_rad",
        "com_error_max_m",
        "zmp_margin_min_m",
    ):
        assert key in metrics
    assert set(metrics["slip_max_m"]) == {"right", "left"}
    # 0.9 s: past t_lift (0.8 s), where the box must be off its support and the support drops
    assert metrics["completed"] and not metrics["not_lifted"] and not metrics["dropped"]
    assert max(metrics["slip_max_m"].values()) < 1e-3
    assert (tmp_path / "plots" / "shake_fig6_33.png").stat().st_size > 10_000


def test_negative_squeeze_is_refused(capsys):
    with pytest.raises(SystemExit):
        shake.parse_args(["--squeeze", "-1"])
    assert "must be a finite number ≥ 0, got -1" in capsys.readouterr().err
