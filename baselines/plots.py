"""Plot helpers of the baselines (matplotlib, Agg backend: files only, no display).

:func:`plot_walk` draws a :func:`baselines.walk.run_walk` result recorded with ``record=True``:

* ``zmp.png``: planned, desired and measured ZMP, x and y against time, over the band between
  the support polygon's edges (its extent along x and along y; ground truth);
* ``com.png``: planned and measured (simulator) CoM, x and y against time;
* ``footprints.png``: top view of the footprints at every touch-down (and at the start), with the
  CoM and measured ZMP paths.

Every time-series plot of the baselines (these and :mod:`baselines.carry_plots`) shades its
start window, the samples its metrics skip (:func:`shade_settle`: the walk's ``settle_time``,
the carry's grasp settle :data:`~coop_envs.metrics.SETTLE_S`), and scales its y-axis to the
data after it (:func:`scale_to_settled`, :func:`settled_limits`), so that the impact of the
first contact does not flatten the run's own scale; lines of the window that leave that scale
are cut at the frame.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from coop_envs.walking.support import SoleGeometry, sole_corners

__all__ = [
    "com_figure",
    "plot_walk",
    "scale_to_settled",
    "settled_limits",
    "shade_settle",
    "zmp_figure",
]

_SETTLE_SHADE = {"color": "tab:orange", "alpha": 0.15, "lw": 0}


def shade_settle(ax, settle: float, label: str) -> None:
    """Shade the start window [0, ``settle``] [s] of a time axis, labelled for the legend."""
    ax.axvspan(0.0, settle, label=f"{label} (0–{settle:g} s)", **_SETTLE_SHADE)


def settled_limits(samples, settle: float, pad: float = 0.08) -> tuple[float, float] | None:
    """The y-limits of the finite values after ``settle`` [s], widened by ``pad`` of their span
    on each side; None where nothing finite lies after it (a run that ended in the window).

    Args:
        samples: ``(t, values)`` pairs, ``values`` with time on the first axis, sampled at ``t``.
    """
    kept = []
    for t, values in samples:
        t, values = np.asarray(t, dtype=float), np.asarray(values, dtype=float)
        k = min(len(t), len(values))
        kept.append(values[:k][t[:k] > settle].ravel())
    data = np.concatenate(kept) if kept else np.empty(0)
    data = data[np.isfinite(data)]
    if data.size == 0:
        return None
    low, high = float(data.min()), float(data.max())
    margin = pad * (high - low) if high > low else max(abs(high), 1e-3) * pad
    return low - margin, high + margin


def scale_to_settled(ax, samples, settle: float) -> None:
    """Set the y-limits of ``ax`` to :func:`settled_limits` (where there is data after it)."""
    limits = settled_limits(samples, settle)
    if limits is not None:
        ax.set_ylim(*limits)


def plot_walk(result: dict, directory) -> list[Path]:
    """Write ``zmp.png``, ``com.png`` and ``footprints.png`` into ``directory``; return the paths.

    Raises:
        KeyError: ``result`` has no ``"series"`` (run :func:`~baselines.walk.run_walk` with
            ``record=True``).
    """
    if "series" not in result:
        raise KeyError("result has no 'series'; run run_walk(..., record=True) to plot it")
    series = result["series"]
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    t = np.asarray(series["t"])
    if t.size == 0:
        raise ValueError("the recorded series is empty; nothing to plot")
    paths = []
    for name, figure in (("zmp.png", zmp_figure(result)), ("com.png", com_figure(result))):
        paths.append(out / name)
        figure.savefig(paths[-1], dpi=120)
        plt.close(figure)

    fig, ax = plt.subplots(figsize=(8, 8))
    sole = SoleGeometry(*result["sole"])
    prints = [series["feet"][0], *series["touchdowns"]]
    for feet in prints:
        for k, corners in enumerate(sole_corners(feet, sole)):
            ax.add_patch(
                Polygon(corners, closed=True, fill=False, color=("tab:red", "tab:blue")[k], lw=0.8)
            )
    ax.plot(series["com"][:, 0], series["com"][:, 1], "g", lw=1, label="CoM")
    zmp = series["zmp_measured"]
    ax.plot(zmp[:, 0], zmp[:, 1], "r", lw=0.5, alpha=0.6, label="measured ZMP")
    ax.plot([], [], color="tab:red", label="right sole")
    ax.plot([], [], color="tab:blue", label="left sole")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    paths.append(out / "footprints.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


def _settle_time(result: dict) -> float:
    return float(result.get("settle_time_s", 0.0))


def zmp_figure(result: dict):
    """``zmp.png``: planned, desired and measured ZMP, x and y, over the support band; the
    landing settle shaded, the y-axes scaled to the rest."""
    series, settle = result["series"], _settle_time(result)
    t = np.asarray(series["t"])
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    support = np.asarray(series["support"])  # (n, 4): min x, min y, max x, max y
    for axis, (ax, name) in enumerate(zip(axes, ("x", "y"), strict=True)):
        ax.fill_between(
            t,
            support[:, axis],
            support[:, axis + 2],
            color="0.85",
            step="post",
            label="support polygon",
        )
        lines = [series[k][:, axis] for k in ("zmp_planned", "zmp_desired", "zmp_measured")]
        ax.plot(t, lines[0], "k--", lw=1, label="planned")
        ax.plot(t, lines[1], "b", lw=0.8, label="desired (DCM)")
        ax.plot(t, lines[2], "r", lw=0.8, label="measured (ankle F/T)")
        if settle > 0.0:
            shade_settle(ax, settle, "landing settle")
            shown = (support[:, axis], support[:, axis + 2], *lines)
            scale_to_settled(ax, [(t, v) for v in shown], settle)
        ax.set_ylabel(f"ZMP {name} [m]")
    axes[0].legend(loc="upper left", fontsize=8, ncol=5)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def com_figure(result: dict):
    """``com.png``: planned and measured CoM, x and y; the landing settle shaded, the y-axes
    scaled to the rest."""
    series, settle = result["series"], _settle_time(result)
    t = np.asarray(series["t"])
    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for axis, (ax, name) in enumerate(zip(axes, ("x", "y"), strict=True)):
        ax.plot(t, series["com_planned"][:, axis], "k--", lw=1, label="planned")
        ax.plot(t, series["com"][:, axis], "g", lw=1, label="measured")
        if settle > 0.0:
            shade_settle(ax, settle, "landing settle")
            shown = (series["com_planned"][:, axis], series["com"][:, axis])
            scale_to_settled(ax, [(t, v) for v in shown], settle)
        ax.set_ylabel(f"CoM {name} [m]")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig
