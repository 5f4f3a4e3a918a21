"""The ``--compare`` tables of the analytic controllers, recorded as the behaviour that a
restructuring of the hot path must keep (``tests/golden/compare/{n}r_{path}.json``).

::

    python -m tests.golden.tables                     # re-run every recorded run, compare
    python -m tests.golden.tables --robots 2 --paths straight --controllers symmetry --seeds 0 1

Each recorded file is ``baselines.evaluate --compare`` on 6ca4784 (before the controller was
split into phases): two or four humanoids, 0.1 m/s, 20 s, seeds 0–9, straight or on a 3 m
arc, all three controllers. A re-run is compared run by run: every episode metric (falls and
their times, ZMP margins, F^I and m^I peaks, RMS and spikes per label, object errors, distance)
within ±1 % (:mod:`tests.golden.metric_tree`; bit for bit is the aim, and the report says when
it holds), never the wall-clock figures. ``--record`` writes the files anew (only on the
commit before a change, and say so in the commit). Exit code 1 on any mismatch.

``tests/test_golden.py`` re-runs one of these runs in every test run; the whole set
is ≈ 1 CPU-hour.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from baselines.evaluate import compare, markdown_table, run_carry, without_series
from coop_envs.controllers.carry import CONTROLLERS

from . import metric_tree

FOLDER = Path(__file__).with_name("compare")
PATHS = {"straight": {}, "arc": {"path": "arc", "radius": 3.0}}
SPEED, DURATION = 0.1, 20.0
SEEDS = tuple(range(10))
WALL_CLOCK = ("wall_s", "real_time_factor", "controller_us_per_step")


def table_path(n_robots: int, path: str) -> Path:
    return FOLDER / f"{n_robots}r_{path}.json"


def recorded(n_robots: int, path: str) -> dict:
    """The recorded comparison of ``n_robots`` humanoids on ``path``."""
    return json.loads(table_path(n_robots, path).read_text())


def episode_metrics(run: dict) -> dict:
    """A run's metrics without its wall-clock figures."""
    return {k: v for k, v in run.items() if k not in WALL_CLOCK}


def rerun(n_robots: int, path: str, controller: str, seed: int) -> dict:
    """One recorded run again on this code (metrics only)."""
    return without_series(run_carry(n_robots, controller, SPEED, DURATION, seed, **PATHS[path]))


def check(n_robots: int, path: str, controller: str, seed: int) -> tuple[list[str], bool]:
    """The mismatches of one re-run against its recording, and whether it is bit for bit. A
    top-level field the recording lacks is left out when it is None: an option added after
    the recording, at its default (e.g. ``sensor_faults``); any other new field differs."""
    runs = recorded(n_robots, path)["runs"][controller]
    (expected,) = [r for r in runs if r["seed"] == seed]
    got = episode_metrics(rerun(n_robots, path, controller, seed))
    expected = episode_metrics(expected)
    got = {k: v for k, v in got.items() if k in expected or v is not None}
    return metric_tree.mismatches(got, expected), got == expected


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tests.golden.tables", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--robots", type=int, nargs="+", choices=(2, 4), default=[2, 4])
    parser.add_argument("--paths", nargs="+", choices=tuple(PATHS), default=list(PATHS))
    parser.add_argument("--controllers", nargs="+", choices=CONTROLLERS, default=CONTROLLERS)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS))
    parser.add_argument("--workers", type=int, default=1, help="processes for --record")
    parser.add_argument("--record", action="store_true", help="write the tables anew")
    args = parser.parse_args(argv)
    failed = 0
    for n in args.robots:
        for path in args.paths:
            if args.record:
                FOLDER.mkdir(exist_ok=True)
                result = compare(n, args.seeds, SPEED, DURATION, args.workers, **PATHS[path])
                table_path(n, path).write_text(json.dumps(result, indent=1) + "\n")
                print(markdown_table(result))
                continue
            for controller in args.controllers:
                for seed in args.seeds:
                    problems, exact = check(n, path, controller, seed)
                    verdict = (
                        "bit for bit" if exact else ("within ±1 %" if not problems else "DIFFERS")
                    )
                    print(f"{n}r {path} {controller} seed {seed}: {verdict}")
                    for line in problems:
                        print(f"    {line}")
                    failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
