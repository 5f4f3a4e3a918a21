"""Plot helpers of the baselines (matplotlib, Agg backend: files only, no display).

:func:`plot_walk` draws a :func:`baselines.walk.run_walk` result recorded with ``record=True``:

* ``zmp.png``: planned, desired and measured ZMP, x and y against time, over the band between
  the support polygon's edges (its extent along x and along y; ground truth);
* ``com.png``: planned and measured (simulator) CoM, x and y against time;
* ``footprints.png``: top view of the footprints at every touch-down (and at the start), with the
  CoM and measured ZMP paths.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from coop_envs.walking.support import SoleGeometry, sole_corners

__all__ = ["plot_walk"]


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
        ax.plot(t, series["zmp_planned"][:, axis], "k--", lw=1, label="planned")
        ax.plot(t, series["zmp_desired"][:, axis], "b", lw=0.8, label="desired (DCM)")
        ax.plot(t, series["zmp_measured"][:, axis], "r", lw=0.8, label="measured (ankle F/T)")
        ax.set_ylabel(f"ZMP {name} [m]")
    axes[0].legend(loc="upper left", fontsize=8, ncol=4)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    paths.append(out / "zmp.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for axis, (ax, name) in enumerate(zip(axes, ("x", "y"), strict=True)):
        ax.plot(t, series["com_planned"][:, axis], "k--", lw=1, label="planned")
        ax.plot(t, series["com"][:, axis], "g", lw=1, label="measured")
        ax.set_ylabel(f"CoM {name} [m]")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    paths.append(out / "com.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)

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
