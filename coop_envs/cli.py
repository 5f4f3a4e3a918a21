"""The ``coop-envs`` command line: every command of the project under one entry point.

* ``coop-envs demo``: two humanoids carry the box under the analytic symmetry-type controller
  for a few seconds; writes the metrics (JSON) and the plots (PNG) to ``--out``.
* ``coop-envs report``: the chapter's case studies of §6.2–§6.3 computed by the library.
* ``coop-envs baseline | evaluate-policy | train | constant | walk | walk-sweep | bench | soak |
  sensitivity | shake``: the same as ``python -m`` of the module in :data:`DELEGATED`, with
  the same arguments (``coop-envs train --help`` prints that module's help).
* ``coop-envs carry`` and ``coop-envs evaluate``, the names of ``baseline`` and
  ``evaluate-policy`` before, still run them with a deprecation note (:data:`DEPRECATED`).

The delegated modules are imported by name when their command runs, so the package's lower
layers import nothing of ``baselines`` or ``training``, and ``train``, ``evaluate-policy`` and
``constant`` need the ``train`` extra only when they are used.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

DELEGATED = {
    "baseline": ("baselines.evaluate", "run the analytic controller; --compare all three"),
    "evaluate-policy": ("training.evaluate", "evaluate a trained policy against the analytic one"),
    "train": ("training.train", "train a residual policy (PPO)"),
    "constant": ("training.constant", "a constant residual against the analytic controller"),
    "walk": ("baselines.walk", "one humanoid stands, then walks (closed loop)"),
    "walk-sweep": ("baselines.walk_sweep", "the walking targets over seeds 0–9"),
    "bench": ("coop_envs.bench", "environment speed, or --against a commit"),
    "soak": ("coop_envs.soak", "long random-action runs: exceptions, NaNs, memory"),
    "sensitivity": ("coop_envs.sensitivity", "what each action component does within a step"),
    "shake": ("baselines.shake", "§6.5: shake a box held by friction alone"),
}
"""Command → (module whose ``main(argv)`` runs it, one-line help)."""

DEPRECATED = {"carry": "baseline", "evaluate": "evaluate-policy"}
"""Old command → the command it now is. Each still runs, after a note on stderr."""

LOCAL = {
    "demo": "two humanoids carry the box; metrics and plots",
    "report": "the case studies of §6.2–§6.3, by the library",
}
"""The commands this module runs itself → one-line help."""

# The command list is written here rather than by argparse, which measures sub-command names
# two columns short of where it prints them and so wraps "evaluate-policy" onto its own line.
_EPILOG = "\n".join(
    [
        "commands:",
        *(f"  {name:<16} {text}" for name, text in LOCAL.items()),
        *(f"  {name:<16} {text}" for name, (_, text) in DELEGATED.items()),
        "",
        "all but demo and report are `python -m MODULE`, with the same arguments:",
        *(f"  {name:<16} {module}" for name, (module, _) in DELEGATED.items()),
        "",
        "deprecated: " + ", ".join(f"{old} (now {new})" for old, new in DEPRECATED.items()),
    ]
)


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
    if argv and argv[0] in DEPRECATED:
        new = DEPRECATED[argv[0]]
        print(
            f"coop-envs {argv[0]} is deprecated and will be removed: it is now coop-envs {new} "
            f"({DELEGATED[new][1]})",
            file=sys.stderr,
        )
        argv[0] = new
    if argv and argv[0] in DELEGATED:  # every later argument belongs to the module
        return _delegate(argv[0], argv[1:])
    parser = argparse.ArgumentParser(
        prog="coop-envs",
        description="humanoid robots carrying one object together: every command of coop_envs",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", help="one of the commands below"
    )
    demo = commands.add_parser("demo", description=LOCAL["demo"])
    demo.add_argument("--out", default="out/demo", help="directory for metrics.json and PNGs")
    demo.add_argument("--duration", type=float, default=8.0, help="simulated time [s]")
    demo.add_argument("--seed", type=int, default=0)
    report = commands.add_parser("report", description=LOCAL["report"])
    report.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    for name in DELEGATED:
        commands.add_parser(name, add_help=False)
    args = parser.parse_args(argv)
    if args.command == "demo":
        return _demo(args.out, args.duration, args.seed)
    from coop_envs.case_studies import run_report

    return run_report(json_path=args.json)


if __name__ == "__main__":
    sys.exit(main())
