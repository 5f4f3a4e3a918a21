"""Fig. 6.33-style plots of one shake run (:func:`coop_envs.dualarm.episode.run_shake`).

Top row: desired against actual object position, velocity, orientation (rotation vector) and
angular velocity, all in {W}. Bottom row: arm joint velocities, palm forces in the sensor frames
{H_j} (wrist F/T), object position/orientation errors, CoM and base errors, palm slip.

Every panel shades the grasp settle (:data:`~coop_envs.dualarm.episode.SETTLE_S`, the squeeze
rising on the box at rest: the arms' first transient and the palm forces' rise from zero) and
scales its y-axis to the data after it, as the other baselines' plots do
(:func:`baselines.plots.shade_settle`, :func:`baselines.plots.scale_to_settled`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baselines.plots import scale_to_settled, shade_settle
from coop_envs.dualarm.episode import SETTLE_S

__all__ = ["plot_shake"]


def plot_shake(records, directory, title: str = "") -> list[Path]:
    """Write ``shake_fig6_33.png`` (a 2 × 5 grid) under ``directory``; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    t = np.array([r.t for r in records])

    def stack(name):
        return np.array([getattr(r, name) for r in records])

    fig, axes = plt.subplots(2, 5, figsize=(17, 6.2), sharex=True)
    labels = ("x", "y", "z")
    colors = ("tab:red", "tab:green", "tab:blue")
    top = (
        ("position [m]", stack("ref_position"), stack("position")),
        ("velocity [m/s]", stack("ref_twist")[:, :3], stack("twist")[:, :3]),
        ("orientation (rot. vector) [rad]", stack("ref_rotvec"), stack("rotvec")),
        ("angular velocity [rad/s]", stack("ref_twist")[:, 3:], stack("twist")[:, 3:]),
    )
    for ax, (name, desired, actual) in zip(axes[0], top, strict=False):
        for k in range(3):
            ax.plot(t, desired[:, k], "--", color=colors[k], lw=0.8)
            ax.plot(t, actual[:, k], color=colors[k], lw=0.8, label=labels[k])
        ax.set_title(f"object {name}", fontsize=9)
    axes[0, 0].legend(fontsize=7, title="solid: actual, dashed: desired", title_fontsize=7)
    slip = stack("slip") * 1e3
    turn = stack("slip_rotation") * 1e3
    axes[0, 4].plot(t, slip[:, 0], color="tab:blue", label="right [mm]", lw=0.8)
    axes[0, 4].plot(t, slip[:, 1], color="tab:orange", label="left [mm]", lw=0.8)
    axes[0, 4].plot(t, turn[:, 0], ":", color="tab:blue", label="right, about n [mrad]", lw=0.8)
    axes[0, 4].plot(t, turn[:, 1], ":", color="tab:orange", label="left, about n [mrad]", lw=0.8)
    axes[0, 4].set_title("palm slip relative to the object", fontsize=9)
    axes[0, 4].legend(fontsize=7)
    arms = stack("arm_velocity")
    axes[1, 0].plot(t, arms, lw=0.5)
    axes[1, 0].set_title("arm joint velocities [rad/s]", fontsize=9)
    wrench = stack("palm_wrench_sensor")
    for j, style in ((0, "-"), (1, ":")):
        for k in range(3):
            axes[1, 1].plot(t, wrench[:, j, k], style, color=colors[k], lw=0.7)
    axes[1, 1].set_title("palm forces in {H} (solid right, dotted left) [N]", fontsize=9)
    axes[1, 2].plot(t, stack("position_error") * 1e3, label="position [mm]", lw=0.8)
    axes[1, 2].plot(t, stack("orientation_error") * 1e3, label="orientation [mrad]", lw=0.8)
    axes[1, 2].set_title("object errors", fontsize=9)
    axes[1, 2].legend(fontsize=7)
    axes[1, 3].plot(t, stack("com_error") * 1e3, label="CoM [mm]", lw=0.8)
    axes[1, 3].plot(t, stack("base_error") * 1e3, label="base rotation [mrad]", lw=0.8)
    axes[1, 3].set_title("CoM and base errors", fontsize=9)
    axes[1, 3].legend(fontsize=7)
    margin = stack("cone_margin")
    axes[1, 4].plot(t, margin[:, 0], label="right", lw=0.7)
    axes[1, 4].plot(t, margin[:, 1], label="left", lw=0.7)
    axes[1, 4].set_title("friction-cone margin μf_n − |f_t| [N]", fontsize=9)
    axes[1, 4].legend(fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    for ax in axes.ravel():
        shown = [(line.get_xdata(), line.get_ydata()) for line in ax.get_lines()]
        shade_settle(ax, SETTLE_S, "grasp settle")
        scale_to_settled(ax, shown, SETTLE_S)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = out / "shake_fig6_33.png"
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return [path]
