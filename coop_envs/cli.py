"""The ``coop-envs`` command line.

* ``coop-envs demo``: two humanoids carry the box under the analytic symmetry-type controller
  for a few seconds; writes the metrics (JSON) and the plots (PNG) to ``--out``.
* ``coop-envs report``: the chapter's case studies of §6.2–§6.3 computed by the library.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _demo(out: str, duration: float, seed: int) -> int:
    from baselines.carry_plots import plot_run
    from baselines.evaluate import run_carry, to_json, without_series

    directory = Path(out)
    directory.mkdir(parents=True, exist_ok=True)
    result = run_carry(2, "symmetry", 0.1, duration, seed, record=True)
    metrics = directory / "metrics.json"
    metrics.write_text(json.dumps(without_series(result), indent=2, default=to_json))
    plots = plot_run(result, directory)
    team = result["internal"]["team"]
    margins = [round(1e3 * r["zmp_margin_min_m"], 1) for r in result["robots_metrics"]]
    print(
        f"symmetry-type carry by 2 humanoids, {duration:g} s at 0.1 m/s (seed {seed}): "
        f"fell={result['fell']}, carried {result['distance_carried_m']:.3f} m, "
        f"object error max {1e3 * result['object_position_error_max_m']:.1f} mm, "
        f"internal force peak {team['peak_N']:.1f} N / rms {team['rms_N']:.1f} N, "
        f"ZMP margin min {margins} mm, "
        f"real-time factor {result['real_time_factor']:.2f}"
    )
    print(f"wrote {metrics} and {len(plots)} plots in {directory}/")
    return 1 if result["fell"] or result["unstable"] else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="coop-envs", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="a short symmetry-type carry by two humanoids")
    demo.add_argument("--out", default="out/demo", help="directory for metrics.json and PNGs")
    demo.add_argument("--duration", type=float, default=8.0, help="simulated time [s]")
    demo.add_argument("--seed", type=int, default=0)
    report = commands.add_parser(
        "report", help="compute the case studies of §6.2–§6.3 with the library and print them"
    )
    report.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = parser.parse_args(argv)
    if args.command == "demo":
        return _demo(args.out, args.duration, args.seed)
    from coop_envs.case_studies import run_report

    return run_report(json_path=args.json)


if __name__ == "__main__":
    sys.exit(main())
