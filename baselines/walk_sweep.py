"""The walking targets over seeds: ``python -m baselines.walk_sweep [--duration 30] [--seeds 10]``.

Runs :func:`baselines.walk.run_walk` for four commands — standing (0, 0), 0.1 m/s straight,
0.2 m/s straight and 0.1 m/s turning at 0.1 rad/s — for each seed, in a process pool, and prints
a markdown table per command (falls, distance against the commanded one, ZMP margin, controller
cost, real-time factor) with the targets of the issue checked. ``--json PATH`` keeps every run.
"""

from __future__ import annotations

import argparse
import json
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from baselines.walk import run_walk, to_jsonable

__all__ = ["CASES", "main", "summarise"]

# (name, speed [m/s], turn rate [rad/s])
CASES = (
    ("stand", 0.0, 0.0),
    ("0.1 m/s straight", 0.1, 0.0),
    ("0.2 m/s straight", 0.2, 0.0),
    ("0.1 m/s, 0.1 rad/s", 0.1, 0.1),
)


def _run(job):
    name, speed, turn, duration, seed, push = job
    try:
        result = run_walk(speed, turn, duration, seed, push_force=push)
    except Exception as error:  # one broken run is reported in the table, not lost with the rest
        return {"case": name, "seed": seed, "error": f"{type(error).__name__}: {error}"}
    result["case"] = name
    return to_jsonable(result)


def summarise(results: list[dict]) -> str:
    """Markdown table of the runs, one row per case, with the targets checked."""
    lines = [
        "| case | runs | falls | unstable | distance / commanded [m] (min–max ratio) | "
        "ZMP margin min [mm] (worst seed) | margin mean [mm] | ZMP rms err [mm] | steps | "
        "controller [µs/step] | RTF | target met |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, speed, _ in CASES:
        errors = [r for r in results if r["case"] == name and "error" in r]
        runs = [r for r in results if r["case"] == name and "error" not in r]
        if errors:
            lines.append(f"| {name} | {len(errors)} run(s) raised: {errors[0]['error']} |")
        if not runs:
            continue
        falls = sum(r["fell"] for r in runs)
        unstable = sum(r["unstable"] for r in runs)
        margin_min = [r["zmp_margin_min_m"] for r in runs if r["zmp_margin_min_m"] is not None]
        worst = min(margin_min) if margin_min else float("nan")
        worst_seed = runs[int(np.argmin(margin_min))]["seed"] if margin_min else None
        mean = np.mean([r["zmp_margin_mean_m"] for r in runs if r["zmp_margin_mean_m"] is not None])
        err = np.mean([r["zmp_error_rms_m"] for r in runs if r["zmp_error_rms_m"] is not None])
        cost = np.mean([r["controller_us_per_step"] for r in runs])
        rtf = np.mean([r["real_time_factor"] for r in runs])
        steps = np.mean([r["n_steps"] for r in runs])
        if speed > 0:
            ratios = [r["distance_ratio"] for r in runs if r["distance_ratio"] is not None]
            dist = np.mean([r["distance_m"] for r in runs])
            commanded = np.mean([r["commanded_distance_m"] for r in runs])
            distance = f"{dist:.2f} / {commanded:.2f} ({min(ratios):.3f}–{max(ratios):.3f})"
            met = (
                not errors
                and falls == 0
                and unstable == 0
                and all(abs(x - 1) <= 0.1 for x in ratios)
                and worst > 0.0
            )
        else:
            distance = f"{np.mean([r['distance_m'] for r in runs]):.3f} / 0"
            met = not errors and falls == 0 and unstable == 0 and worst >= 0.030
        lines.append(
            f"| {name} | {len(runs)} | {falls} | {unstable} | {distance} | "
            f"{1e3 * worst:.1f} (seed {worst_seed}) | {1e3 * mean:.1f} | {1e3 * err:.1f} | "
            f"{steps:.0f} | {cost:.0f} | {rtf:.2f} | {'yes' if met else 'NO'} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.walk_sweep", description=__doc__)
    parser.add_argument("--duration", type=float, default=30.0, help="simulated s per run")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 … n−1")
    parser.add_argument("--push-force", type=float, default=40.0, help="push on the waist [N]")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--json", type=str, default=None, help="write all runs here")
    args = parser.parse_args(argv)
    jobs = [
        (name, speed, turn, args.duration, seed, args.push_force)
        for name, speed, turn in CASES
        for seed in range(args.seeds)
    ]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        results = list(pool.map(_run, jobs))
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(results, handle, indent=1)
    print(summarise(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
