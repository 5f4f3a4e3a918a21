"""The ``coop-envs`` command line: every command of the project under one entry point.

* ``coop-envs demo``: two humanoids carry the box under the analytic symmetry-type controller
  for a few seconds; writes the metrics (JSON) and the plots (PNG) to ``--out``.
* ``coop-envs report``: the chapter's case studies of §6.2–§6.3 computed by the library.
* ``coop-envs train | evaluate | constant | walk | walk-sweep | carry | bench | soak |
  sensitivity | shake``: the same as ``python -m`` of the module in :data:`DELEGATED`, with
  the same arguments (``coop-envs train --help`` prints that module's help).

The delegated modules are imported by name when their command runs, so the package's lower
layers import nothing of ``baselines`` or ``training``, and ``train``, ``evaluate`` and
``constant`` need the ``train`` extra only when they are used.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

DELEGATED = {
    "train": ("training.train", "train a residual policy (PPO)"),
    "evaluate": ("training.evaluate", "evaluate a trained policy against the analytic controller"),
    "constant": ("training.constant", "a constant residual against the analytic controller"),
    "walk": ("baselines.walk", "one humanoid stands, then walks (closed loop)"),
    "walk-sweep": ("baselines.walk_sweep", "the walking targets over seeds 0–9"),
    "carry": ("baselines.evaluate", "a carrying episode, or --compare the three controllers"),
    "bench": ("coop_envs.bench", "environment speed, or --against a commit"),
    "soak": ("coop_envs.soak", "long random-action runs: exceptions, NaNs, memory"),
    "sensitivity": ("coop_envs.sensitivity", "what each action component does within a step"),
    "shake": ("baselines.shake", "dual-arm shake of a box held by friction (§6.5, Fig. 6.33)"),
}
"""Command → (module whose ``main(argv)`` runs it, one-line help)."""


def _delegate(command: str, argv: list[str]) -> int:
    module_name = DELEGATED[command][0]
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        print(
            f"coop-envs {command} needs {error.name!r}, which is not installed; install the "
            "training extra: pip install 'coop-envs[train]'",
            file=sys.stderr,
        )
        return 2
    return int(module.main(argv) or 0)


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
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in DELEGATED:  # every later argument belongs to the module
        return _delegate(argv[0], argv[1:])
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
    for name, (module, help_text) in DELEGATED.items():
        commands.add_parser(name, help=f"{help_text} (python -m {module})", add_help=False)
    args = parser.parse_args(argv)
    if args.command == "demo":
        return _demo(args.out, args.duration, args.seed)
    from coop_envs.case_studies import run_report

    return run_report(json_path=args.json)


if __name__ == "__main__":
    sys.exit(main())
