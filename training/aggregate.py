"""Several training runs of one recipe (training seeds) reported together:
``python -m training.aggregate``.

::

    python -m training.aggregate --runs runs/A runs/B runs/C --out DIR
        [--held-out A.json B.json C.json] [--constant C.json] [--metric internal_force_peak_N]

* **Learning curve** (``DIR/learning.png``, ``DIR/aggregate.json["curve"]``): each run's
  periodic evaluations (``evaluations.json``, seeds ``eval_seed`` on, kept apart from the
  training and the held-out seeds) of ``--metric``, at the agent steps that every run
  evaluated, with the interquartile mean over runs and its 95 % bootstrap interval over runs
  (:mod:`training.statistics`: rliable's method). The first row of every run is its starting
  policy (the prior, or the analytic controller for a zero prior).
* **Held-out table** (``DIR/held_out.md``, ``aggregate.json["held_out"]``), from each run's
  ``python -m training.evaluate --json`` file in ``--runs`` order: per training seed the
  residual's falls, minimum ZMP margin, F^I peak (mean and max over the episodes), maximum
  object error and the change of the peak against the zero residual (the analytic
  controller, which the same file holds on the same seeds) and, with ``--constant`` (a
  ``python -m training.constant --json`` file on the same seeds), against that constant; then
  the IQM of the peak over runs × episodes with its 95 % bootstrap interval over runs, and
  the same changes of the IQM.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from baselines.carry_plots import save_figure
from baselines.evaluate import summary_row
from training.statistics import bootstrap_interval, interquartile_mean

__all__ = ["held_out_table", "learning_curve", "main", "plot_curve"]


def learning_curve(evaluations: list[list[dict]], metric: str = "internal_force_peak_N") -> dict:
    """The IQM over runs of ``metric`` at each agent-step count every run evaluated.

    Args:
        evaluations: per run, its ``evaluations.json`` rows.

    Returns:
        ``timesteps``, ``runs`` ((runs, points) values), ``iqm``, ``low`` and ``high`` (the
        95 % bootstrap interval over runs).
    """
    if not evaluations or any(not rows for rows in evaluations):
        raise ValueError("every run needs at least one periodic evaluation")
    shared = set.intersection(*({row["timesteps"] for row in rows} for rows in evaluations))
    steps = sorted(shared)
    if not steps:
        raise ValueError("the runs share no evaluated agent-step count")
    table = np.full((len(evaluations), len(steps)), np.nan)
    for i, rows in enumerate(evaluations):
        by_step = {row["timesteps"]: row.get(metric) for row in rows}
        for j, step in enumerate(steps):
            value = by_step[step]
            if value is None:
                raise ValueError(f"run {i} has no {metric!r} at {step} agent steps")
            table[i, j] = value
    intervals = [bootstrap_interval(table[:, j]) for j in range(len(steps))]
    point, low, high = (list(column) for column in zip(*intervals, strict=True))
    return {
        "metric": metric,
        "timesteps": steps,
        "runs": table.tolist(),
        "iqm": point,
        "low": low,
        "high": high,
    }


def plot_curve(curve: dict, path: str | Path, labels=None) -> Path:
    """The runs (thin lines) and their IQM with its 95 % interval (band) against agent steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = np.asarray(curve["timesteps"]) / 1000
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for i, values in enumerate(curve["runs"]):
        label = labels[i] if labels else f"run {i}"
        ax.plot(steps, values, "-", linewidth=0.8, alpha=0.6, label=label)
    ax.fill_between(steps, curve["low"], curve["high"], color="k", alpha=0.15, label="95 % CI")
    ax.plot(steps, curve["iqm"], "k-o", markersize=3, label="IQM")
    ax.set_xlabel("agent steps [×1000]", fontsize=8)
    ax.set_ylabel(curve["metric"], fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)


def _peaks(results: list[dict]) -> list[float]:
    peaks = [r["internal"].get("team", {}).get("peak_N") for r in results]
    if any(p is None for p in peaks):
        raise ValueError("an episode has no measured internal-force peak")
    return peaks


def _summary_with_iqm(results: list[dict]) -> dict:
    """``baselines.evaluate.summary_row`` of some episodes, with the IQM of their peaks."""
    return {**summary_row(results), "iqm_N": interquartile_mean(_peaks(results))}


def _change(value: float, reference: float | None) -> float | None:
    return None if reference is None else 100.0 * (value / reference - 1.0)


def held_out_table(comparisons: list[dict], constant: dict | None = None, labels=None) -> dict:
    """Per run and pooled (IQM over runs × episodes), the residual against the zero residual
    and ``constant`` on the same held-out seeds (see the module docstring)."""
    if not comparisons:
        raise ValueError("no held-out evaluation given")
    seeds = comparisons[0]["seeds"]
    for k, comparison in enumerate(comparisons):
        if comparison["seeds"] != seeds:
            raise ValueError(
                f"held-out file {k} has seeds {comparison['seeds']}, the first {seeds}: compare "
                "runs on the same seeds"
            )
    if constant is not None and constant["seeds"] != seeds:
        raise ValueError(f"the constant ran seeds {constant['seeds']}, the runs {seeds}")
    zero = comparisons[0]["runs"]["zero_residual"]
    zero_row = _summary_with_iqm(zero)
    constant_row = None if constant is None else _summary_with_iqm(constant["runs"]["residual"])
    rows = []
    for k, comparison in enumerate(comparisons):
        summary = summary_row(comparison["runs"]["residual"])
        mean = summary["internal_force_peak_N_mean"]
        rows.append(
            {
                "run": labels[k] if labels else f"run {k}",
                **summary,
                "vs_zero_pct": _change(mean, zero_row["internal_force_peak_N_mean"]),
                "vs_constant_pct": (
                    None
                    if constant_row is None
                    else _change(mean, constant_row["internal_force_peak_N_mean"])
                ),
            }
        )
    pooled = np.array([_peaks(c["runs"]["residual"]) for c in comparisons])  # (runs, episodes)
    iqm, low, high = bootstrap_interval(pooled)
    return {
        "seeds": seeds,
        "zero_residual": zero_row,
        "constant": constant_row,
        "runs": rows,
        "iqm_N": iqm,
        "iqm_low_N": low,
        "iqm_high_N": high,
        "iqm_vs_zero_pct": _change(iqm, zero_row["iqm_N"]),
        "iqm_vs_constant_pct": None
        if constant_row is None
        else _change(iqm, constant_row["iqm_N"]),
    }


def _cell(value, scale: float = 1.0, digits: int = 1) -> str:
    return "–" if value is None else f"{value * scale:.{digits}f}"


def markdown(table: dict) -> str:
    """The held-out table as markdown."""
    head = (
        "| policy | falls | min ZMP margin [mm] | F^I peak [N] mean / max | max object error [mm] "
        "| peak vs zero | peak vs constant |\n|---|---|---|---|---|---|---|\n"
    )

    def line(name, row, vs_zero=None, vs_constant=None):
        return (
            f"| {name} | {row['falls']}/{row['runs']} | {_cell(row['zmp_margin_min_m'], 1e3)} | "
            f"{_cell(row['internal_force_peak_N_mean'])} / "
            f"{_cell(row['internal_force_peak_N_max'])} | "
            f"{_cell(row['object_position_error_max_m'], 1e3)} | "
            f"{'–' if vs_zero is None else f'{vs_zero:+.1f} %'} | "
            f"{'–' if vs_constant is None else f'{vs_constant:+.1f} %'} |\n"
        )

    text = head + line("zero residual (analytic)", table["zero_residual"])
    zero_mean = table["zero_residual"]["internal_force_peak_N_mean"]
    if table["constant"] is not None:
        constant = table["constant"]
        text += line(
            "constant", constant, _change(constant["internal_force_peak_N_mean"], zero_mean)
        )
    for row in table["runs"]:
        text += line(row["run"], row, row["vs_zero_pct"], row["vs_constant_pct"])
    text += (
        f"\nIQM of the F^I peak over runs × episodes: {table['iqm_N']:.2f} N, 95 % bootstrap "
        f"interval over runs [{table['iqm_low_N']:.2f}, {table['iqm_high_N']:.2f}] N; "
        f"zero residual {table['zero_residual']['iqm_N']:.2f} N"
    )
    if table["constant"] is not None:
        text += f", constant {table['constant']['iqm_N']:.2f} N"
    changes = [
        f"{name} {value:+.1f} %"
        for name, value in (
            ("vs zero", table["iqm_vs_zero_pct"]),
            ("vs constant", table["iqm_vs_constant_pct"]),
        )
        if value is not None
    ]
    return text + f" ({', '.join(changes)}).\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m training.aggregate", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--runs", nargs="+", required=True, metavar="RUN", help="run directories")
    parser.add_argument("--out", required=True, metavar="DIR")
    parser.add_argument(
        "--metric", default="internal_force_peak_N", help="a key of evaluations.json"
    )
    parser.add_argument(
        "--held-out", nargs="+", metavar="JSON", help="training.evaluate --json files, --runs order"
    )
    parser.add_argument("--constant", metavar="JSON", help="a training.constant --json file")
    args = parser.parse_args(argv)
    if args.held_out and len(args.held_out) != len(args.runs):
        parser.error(
            f"--held-out needs one file per run: {len(args.runs)} runs, {len(args.held_out)} files"
        )
    labels = [Path(run).name for run in args.runs]
    evaluations = []
    for run in args.runs:
        path = Path(run) / "evaluations.json"
        if not path.is_file():
            parser.error(f"{path} does not exist: is {run} a training.train run directory?")
        evaluations.append(json.loads(path.read_text()))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        result = {"runs": labels, "curve": learning_curve(evaluations, args.metric)}
        plot_curve(result["curve"], out / "learning.png", labels)
        if args.held_out:
            comparisons = [json.loads(Path(p).read_text()) for p in args.held_out]
            constant = json.loads(Path(args.constant).read_text()) if args.constant else None
            result["held_out"] = held_out_table(comparisons, constant, labels)
            (out / "held_out.md").write_text(markdown(result["held_out"]))
    except ValueError as error:
        parser.error(str(error))
    (out / "aggregate.json").write_text(json.dumps(result, indent=1))
    print(json.dumps({k: v for k, v in result.items() if k != "curve"}, indent=1)[:4000])
    return 0


if __name__ == "__main__":
    sys.exit(main())
