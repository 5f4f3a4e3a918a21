"""The time-series plots of the baselines: the start window shaded, the y-axes scaled to the data
after it (synthetic runs with a settle spike, no simulation)."""

import numpy as np
import pytest

from baselines.carry_plots import (
    internal_wrench_figure,
    object_path_figure,
    plot_run,
    zmp_x_figure,
)
from baselines.plots import com_figure, settled_limits, zmp_figure
from coop_envs.metrics import SETTLE_S

PERIOD = 0.005


def carry_result(spike=-300.0, carry=10.0, duration=4.0):
    """Two humanoids: F^I_AB f_x is ``spike`` [N] during the grasp settle, ±``carry`` after; the
    ZMP x jumps by 0.3 m in the settle."""
    t = np.arange(1, round(duration / PERIOD) + 1) * PERIOD
    settling = t <= SETTLE_S
    internal = np.zeros((t.size, 18))
    internal[:, 6] = np.where(settling, spike, carry * np.sin(2.0 * np.pi * t))  # AB, f_x
    zmp = np.zeros((t.size, 2, 2))
    zmp[:, :, 0] = np.where(settling, 0.3, 0.01 * np.sin(t))[:, None]
    bounds = np.full((t.size, 2, 2), np.nan)
    bounds[~settling, :, 0], bounds[~settling, :, 1] = -0.1, 0.1
    obj = np.zeros((t.size, 3))
    obj[:, 0] = np.where(settling, -0.05, 0.1 * t)
    return {
        "controller": "symmetry",
        "robots": 2,
        "internal_labels": ["12", "AB", "34"],
        "robots_metrics": [{"time_of_fall_s": None}] * 2,
        "series": {
            "t": t,
            "internal": internal,
            "zmp": zmp,
            "zmp_bounds_x": bounds,
            "object": obj,
            "object_ref": np.c_[0.1 * t, np.zeros((t.size, 2))],
            "soles": np.zeros((t.size, 2, 2, 3)),
            "touchdown": np.zeros((t.size, 2), dtype=bool),
        },
    }


def shaded_span(ax):
    """The x extent [s] of the settle shading, the axis' one patch (an axvspan rectangle; the
    support bands are collections)."""
    (patch,) = ax.patches
    return patch.get_x(), patch.get_x() + patch.get_width()


def test_settled_limits_cover_the_data_after_the_window_only():
    t = np.arange(1, 101) * 0.01
    values = np.where(t <= 0.3, -300.0, np.linspace(-10.0, 10.0, t.size))
    low, high = settled_limits([(t, values)], 0.3, pad=0.1)
    after = values[t > 0.3]
    assert low == pytest.approx(after.min() - 0.1 * np.ptp(after))
    assert high == pytest.approx(10.0 + 0.1 * np.ptp(after))
    nan_after = np.where(t > 0.3, np.nan, 1.0)
    assert settled_limits([(t, nan_after)], 0.3) is None  # nothing to scale to: unchanged
    assert settled_limits([(t, np.full(t.size, 2.0))], 0.3) == (2.0 - 0.16, 2.0 + 0.16)


def test_internal_wrench_axes_exclude_the_settle_spike_and_shade_it():
    fig = internal_wrench_figure({"symmetry": carry_result()})
    ax = fig.axes[0]  # F^I_AB f_x
    assert ax.get_title() == "F^I_AB: f_x [N]"
    low, high = ax.get_ylim()
    assert -12.0 < low < -10.0 and 10.0 < high < 12.0  # ±10 N fills the axis, −300 N is off it
    assert shaded_span(ax) == pytest.approx((0.0, SETTLE_S))
    labels = ax.get_legend_handles_labels()[1]
    assert labels == ["symmetry", f"grasp settle (0–{SETTLE_S:g} s)"]
    for other in fig.axes:
        assert shaded_span(other) == pytest.approx((0.0, SETTLE_S))


def test_two_runs_share_one_scale():
    fig = internal_wrench_figure({"a": carry_result(), "b": carry_result(carry=20.0, duration=2.0)})
    low, high = fig.axes[0].get_ylim()
    assert -24.0 < low < -20.0 and 20.0 < high < 24.0


def test_zmp_and_object_path_axes_are_scaled_after_the_settle():
    result = carry_result()
    fig = zmp_x_figure({"symmetry": result})
    ax = fig.axes[0]
    low, high = ax.get_ylim()
    assert -0.12 < low < -0.1 and 0.1 < high < 0.12  # the support band, not the 0.3 m jump
    fig = object_path_figure({"symmetry": result})
    low, _ = fig.axes[0].get_ylim()
    assert low > -0.05  # the object at −5 cm in the settle is off the axis
    for ax in fig.axes:
        assert shaded_span(ax) == pytest.approx((0.0, SETTLE_S))


def test_walking_plots_shade_the_landing_settle():
    t = np.arange(1, 401) * 0.01
    landing = t <= 0.3
    zmp = np.c_[np.where(landing, 0.5, 0.0), np.zeros(t.size)]
    com = np.c_[np.where(landing, 0.2, 0.01 * t), np.zeros(t.size)]
    result = {
        "settle_time_s": 0.3,
        "series": {
            "t": t,
            "support": np.tile([-0.1, -0.1, 0.1, 0.1], (t.size, 1)),
            "zmp_planned": np.zeros((t.size, 2)),
            "zmp_desired": np.zeros((t.size, 2)),
            "zmp_measured": zmp,
            "com_planned": com,
            "com": com,
        },
    }
    for fig in (zmp_figure(result), com_figure(result)):
        ax = fig.axes[0]
        assert shaded_span(ax) == pytest.approx((0.0, 0.3))
        assert ax.get_ylim()[1] < 0.15  # the landing's 0.5 m / 0.2 m are off the axis
    assert "landing settle (0–0.3 s)" in zmp_figure(result).axes[0].get_legend_handles_labels()[1]


def test_plot_run_writes_the_pngs(tmp_path):
    names = [p.name for p in plot_run(carry_result(), tmp_path)]
    assert names == [
        "internal_wrench_symmetry.png",
        "object_path_symmetry.png",
        "top_view_symmetry.png",
        "zmp_x_symmetry_robot0.png",
        "zmp_x_symmetry_robot1.png",
    ]
    assert all((tmp_path / n).stat().st_size > 1000 for n in names)
