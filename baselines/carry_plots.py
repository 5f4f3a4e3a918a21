"""Plots of the carrying runs, in the layouts of the chapter's Figs. 6.25 and 6.28.

The time-series plots shade the grasp settle (:data:`~coop_envs.metrics.SETTLE_S`, the
samples the metrics skip: the welds pull the hands onto the object) and scale their y-axes to
the data after it (:func:`baselines.plots.settled_limits`).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from baselines.plots import scale_to_settled, shade_settle
from coop_envs.metrics import SETTLE_S
from coop_envs.sim.scene import robot_colour

__all__ = [
    "internal_wrench_figure",
    "object_path_figure",
    "plot_internal_wrench",
    "plot_object_path",
    "plot_run",
    "plot_top_view",
    "plot_zmp_x",
    "save_figure",
    "zmp_x_figure",
]

_SETTLE_LABEL = "grasp settle"

_COMPONENTS = ("f_x [N]", "f_y [N]", "f_z [N]", "m_x [N·m]", "m_y [N·m]", "m_z [N·m]")


def _between_robots_label(labels) -> str:
    """The internal wrench between the two robots (AB), or the coarsest one for bigger teams."""
    return "AB" if "AB" in labels else labels[0]


def save_figure(fig, path: str | Path, dpi: int = 80) -> Path:
    """Write ``fig`` to ``path`` (its folder made if missing), close it and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def internal_wrench_figure(runs: dict, label: str | None = None):
    """Fig. 6.25: the six components of one internal wrench over time, one line per run.

    Args:
        runs: ``{name: result}`` of :func:`baselines.evaluate.run_carry` with ``record=True``.
        label: the internal wrench; default AB (or the coarsest one of a bigger team).
    """
    fig, axes = plt.subplots(2, 3, figsize=(10, 5), sharex=True)
    shown = [[] for _ in range(6)]  # per component: (t, values) of every run
    for name, result in runs.items():
        labels = result["internal_labels"]
        chosen = label or _between_robots_label(labels)
        j = labels.index(chosen)
        t = result["series"]["t"][: len(result["series"]["internal"])]
        wrench = result["series"]["internal"][:, 6 * j : 6 * j + 6]
        for c, ax in enumerate(axes.flat):
            ax.plot(t, wrench[:, c], lw=0.8, label=name)
            shown[c].append((t, wrench[:, c]))
    for c, ax in enumerate(axes.flat):
        shade_settle(ax, SETTLE_S, _SETTLE_LABEL)
        scale_to_settled(ax, shown[c], SETTLE_S)
        ax.set_title(f"F^I_{chosen}: {_COMPONENTS[c]}", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_internal_wrench(runs: dict, path: str | Path, label: str | None = None) -> Path:
    """Write :func:`internal_wrench_figure` to ``path``; return it."""
    return save_figure(internal_wrench_figure(runs, label), path)


def zmp_x_figure(runs: dict, robot: int = 0):
    """Fig. 6.28: one robot's measured ZMP x with its support polygon's x bounds, per run."""
    fig, axes = plt.subplots(len(runs), 1, figsize=(8, 2.6 * len(runs)), squeeze=False)
    for ax, (name, result) in zip(axes[:, 0], runs.items(), strict=True):
        s = result["series"]
        t = s["t"]
        ax.fill_between(
            t,
            s["zmp_bounds_x"][:, robot, 0],
            s["zmp_bounds_x"][:, robot, 1],
            color="0.85",
            label="support polygon (x)",
            step="mid",
        )
        ax.plot(t, s["zmp"][:, robot, 0], lw=0.8, label="ZMP x (ankle F/T)")
        shade_settle(ax, SETTLE_S, _SETTLE_LABEL)
        shown = (s["zmp"][:, robot, 0], *s["zmp_bounds_x"][:, robot].T)
        scale_to_settled(ax, [(t, v) for v in shown], SETTLE_S)
        fell = result["robots_metrics"][robot]["time_of_fall_s"]
        title = f"{name}: robot {'ABCD'[robot]}"
        if fell is not None:
            ax.axvline(fell, color="r", lw=1)
            title += f" — falls at {fell:.2f} s"
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("x [m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def plot_zmp_x(runs: dict, path: str | Path, robot: int = 0) -> Path:
    """Write :func:`zmp_x_figure` to ``path``; return it."""
    return save_figure(zmp_x_figure(runs, robot), path)


def object_path_figure(runs: dict):
    """The object's x and y against the reference, per run."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3))
    shown = [[], []]
    for name, result in runs.items():
        s = result["series"]
        for axis in (0, 1):
            axes[axis].plot(s["t"], s["object"][:, axis], lw=0.9, label=name)
            shown[axis].append((s["t"], s["object"][:, axis]))
    first = next(iter(runs.values()))["series"]
    axes[0].plot(first["t"], first["object_ref"][:, 0], "k--", lw=0.8, label="reference")
    axes[1].plot(first["t"], first["object_ref"][:, 1], "k--", lw=0.8)
    axes[0].set_ylabel("object x [m]")
    axes[1].set_ylabel("object y [m]")
    for axis, ax in enumerate(axes):
        shade_settle(ax, SETTLE_S, _SETTLE_LABEL)
        scale_to_settled(ax, [*shown[axis], (first["t"], first["object_ref"][:, axis])], SETTLE_S)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_object_path(runs: dict, path: str | Path) -> Path:
    """Write :func:`object_path_figure` to ``path``; return it."""
    return save_figure(object_path_figure(runs), path)


def plot_top_view(result: dict, path: str | Path, sole=(0.23, 0.13)) -> Path:
    """The ground plane seen from above: the object's path against its reference, and each
    robot's footprints (true sole poses at its planned touch-downs), one colour per robot.

    Args:
        result: :func:`baselines.evaluate.run_carry` with ``record=True``.
        sole: the footprint's length and width drawn [m].
    """
    s = result["series"]
    fig, ax = plt.subplots(figsize=(7, 5))
    length, width = sole
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [1, 1]]) * [length / 2, width / 2]
    for i in range(s["soles"].shape[1]):
        colour = robot_colour(i)[:3]  # as the robot is drawn in the scene
        rows = np.flatnonzero(s["touchdown"][:, i])
        rows = np.concatenate([[0], rows, [len(s["t"]) - 1]])
        for k in rows:
            for foot in range(2):
                x, y, yaw = s["soles"][k, i, foot]
                c, sn = np.cos(yaw), np.sin(yaw)
                outline = corners @ np.array([[c, sn], [-sn, c]]) + [x, y]
                ax.plot(outline[:, 0], outline[:, 1], color=colour, lw=0.6)
        ax.plot([], [], color=colour, lw=1.5, label=f"robot {'ABCD'[i]} footprints")
    ax.plot(s["object_ref"][:, 0], s["object_ref"][:, 1], "k--", lw=1.0, label="object reference")
    ax.plot(s["object"][:, 0], s["object"][:, 1], color="k", lw=1.2, label="object")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"{result['controller']}, {result['robots']} humanoids", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)


def plot_run(result: dict, directory: str | Path) -> list[Path]:
    """The plots of one run: internal wrench, object path, top view, each robot's ZMP x."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    name = result["controller"]
    runs = {name: result}
    written = [
        plot_internal_wrench(runs, out / f"internal_wrench_{name}.png"),
        plot_object_path(runs, out / f"object_path_{name}.png"),
        plot_top_view(result, out / f"top_view_{name}.png"),
    ]
    for robot in range(result["robots"]):
        written.append(plot_zmp_x(runs, out / f"zmp_x_{name}_robot{robot}.png", robot))
    return written
