"""The metrics of one carrying episode from the control periods of a :class:`CarryCore`.

One definition serves the analytic baselines (:func:`baselines.evaluate.run_carry`) and the
evaluation of trained policies (:func:`training.evaluate.run_episode`), so that their tables
compare like with like. The metrics are docs/design.md's, computed from every control period (not
only every decision step):

- per robot: ``fell``, ``time_of_fall_s``, ``zmp_margin_min_m`` / ``zmp_margin_mean_m``
  (:func:`coop_envs.metrics.zmp_margin_stats`, from :data:`SETTLE_S` on);
- internal wrenches (from :data:`SETTLE_S` on): per basis label and for the team (at each sample
  the label with the largest force error), :func:`coop_envs.metrics.internal_wrench_stats` of
  F^I − F^I,des;
- the object (its errors from :data:`SETTLE_S` on, as the other metrics: the grasp's landing
  transient is no tracking error): position error to its reference (max, RMS), orientation
  error to its reference orientation (the initial one turned by the path's heading; max),
  distance carried along x,
  the length of the path it travelled in the ground plane, and the reference path itself.

Periods that ended unstable (NaN internal wrench) are left out of the internal-wrench and
tracking statistics.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from coop_envs.metrics import SETTLE_S, internal_wrench_stats, orientation_error, zmp_margin_stats
from coop_envs.walking.support import support_polygon

__all__ = ["SETTLE_S", "EpisodeLog", "episode_metrics"]


class EpisodeLog:
    """Collects every control period of a :class:`~coop_envs.envs.core.CarryCore`: its
    :class:`~coop_envs.envs.core.PeriodRecord` and the object's true pose at the period's end.

    It records through the core's period hook (:meth:`CarryCore.add_period_hook`); a reset does
    not replace the core, so the log survives resets (call :meth:`clear` to start over).
    """

    def __init__(self, core) -> None:
        self.core = core
        self.records, self.positions, self.rotations = [], [], []
        core.add_period_hook(self._record)

    def _record(self, core, record) -> None:
        obj = core.object_body
        self.records.append(record)
        self.positions.append(core.data.xpos[obj].copy())
        self.rotations.append(core.data.xmat[obj].reshape(3, 3).copy())

    def clear(self) -> None:
        self.records.clear()
        self.positions.clear()
        self.rotations.clear()


def _sole_bounds_x(soles, in_contact, core) -> tuple[float, float]:
    """x extent of the support polygon (for the ZMP plot of :mod:`baselines.carry_plots`)."""
    polygon = support_polygon(soles, in_contact, core.sole)
    return float(polygon[:, 0].min()), float(polygon[:, 0].max())


def episode_metrics(core, log: EpisodeLog, spike_threshold: float = 50.0, record=False) -> dict:
    """The metrics (module docstring) of the episode in ``log``, run on ``core`` since its last
    reset.

    Returns a dict with ``sim_s``, ``unstable``, ``unstable_reason``, ``robots_metrics``,
    ``internal`` (label → stats, and ``"team"``), ``internal_labels``, ``spike_threshold_N``,
    ``object_position_error_max_m`` / ``_rms_m``, ``object_orientation_error_max_rad``,
    ``distance_carried_m``, ``fell`` and, with ``record``, ``series``: ``t`` (K,), ``object``
    and ``object_ref`` (K, 3), ``soles`` (K, n, 2, 3) true sole poses ``[x, y, ψ]``,
    ``touchdown`` (K, n) the planned touch-downs, ``zmp`` and ``zmp_bounds_x`` (K, n, 2; NaN
    where invalid or before :data:`SETTLE_S`), ``internal`` (the finite rows of F^I,
    (K', 6(p−1))).

    Raises:
        ValueError: ``spike_threshold`` is not a positive force, or the log is empty.
    """
    if not spike_threshold > 0:
        raise ValueError(f"spike_threshold must be a positive force [N], got {spike_threshold}")
    records = log.records
    if not records:
        raise ValueError("the log holds no control period: step the core after its reset")
    n = core.n
    period = core.config.control_period
    t = np.array([r.time for r in records])
    margins = np.stack([r.margins for r in records])  # (K, n)
    margins[t <= SETTLE_S] = np.nan
    fell = records[-1].fell
    result = {
        "sim_s": float(t[-1]),
        "unstable": records[-1].unstable is not None,
        "unstable_reason": records[-1].unstable,
        "robots_metrics": [],
        "internal": {},
        "internal_labels": list(core.basis.labels),
        "spike_threshold_N": spike_threshold,
    }
    for i in range(n):
        column = margins[:, i]
        stats = zmp_margin_stats(column) if np.isfinite(column).any() else None
        fall_times = t[[r.fell[i] for r in records]]
        result["robots_metrics"].append(
            {
                "fell": bool(fell[i]),
                "time_of_fall_s": float(fall_times[0]) if fall_times.size else None,
                "zmp_margin_min_m": None if stats is None else stats.min_m,
                "zmp_margin_mean_m": None if stats is None else stats.mean_m,
            }
        )
    internal = np.stack([r.internal for r in records])  # (K, 6(p−1))
    finite = np.all(np.isfinite(internal), axis=1)
    measured = internal[finite]
    settled = measured[round(SETTLE_S / period) :]
    labels = core.basis.labels
    desired = core.internal_desired.reshape(len(labels), 6)
    if settled.shape[0]:
        per_label = settled.reshape(-1, len(labels), 6)
        for j, label in enumerate(labels):
            stats = internal_wrench_stats(per_label[:, j], desired[j], spike_threshold)
            result["internal"][label] = asdict(stats)
        error = per_label - desired
        worst = np.argmax(np.linalg.norm(error[:, :, :3], axis=2), axis=1)
        team = error[np.arange(error.shape[0]), worst]
        result["internal"]["team"] = asdict(
            internal_wrench_stats(team, np.zeros(6), spike_threshold)
        )
    positions = np.stack(log.positions)
    references = np.stack([r.object_reference for r in records])
    tracked = finite & (t > SETTLE_S)  # the margins' rule: periods ending after the settle
    position_error = np.linalg.norm(positions - references, axis=1)[tracked]
    reference_rotation = core.team.object_rotation_reference
    orientation = np.array(
        [
            orientation_error(rotation, reference_rotation(r.time))
            for rotation, r, ok in zip(log.rotations, records, tracked, strict=True)
            if ok
        ]
    )
    result["object_position_error_max_m"] = (
        float(position_error.max()) if position_error.size else None
    )
    result["object_position_error_rms_m"] = (
        float(np.sqrt(np.mean(position_error**2))) if position_error.size else None
    )
    result["object_orientation_error_max_rad"] = (
        float(orientation.max()) if orientation.size else None
    )
    result["distance_carried_m"] = float(positions[-1, 0] - core.object_position0[0])
    steps = np.linalg.norm(np.diff(positions[:, :2], axis=0), axis=1)
    result["path_length_carried_m"] = float(steps.sum())
    result["path"] = core.team.path.describe()
    result["fell"] = bool(fell.any())
    if record:
        bounds = np.full((len(records), n, 2), np.nan)
        zmp = np.full((len(records), n, 2), np.nan)
        for k, r in enumerate(records):
            if r.zmp is None:
                continue
            zmp[k] = np.where(r.zmp.valid[:, None], r.zmp.zmp[:, :2], np.nan)
            for i in range(n):
                if bool(r.zmp.valid[i]) and r.time > SETTLE_S:
                    bounds[k, i] = _sole_bounds_x(r.soles[i], r.zmp.in_contact[i], core)
        result["series"] = {
            "t": t,
            "object": positions,
            "object_ref": references,
            "zmp": zmp,
            "zmp_bounds_x": bounds,
            "internal": measured,
            "soles": np.stack([r.soles for r in records]),
            "touchdown": np.array(
                [[w.touchdown for w in r.diagnostics.walking] for r in records], dtype=bool
            ),
        }
    return result
