"""The ``coop-envs`` command line: ``coop-envs report`` prints the chapter's case studies."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="coop-envs", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    report = commands.add_parser(
        "report", help="compute the case studies of §6.2–§6.3 with the library and print them"
    )
    report.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = parser.parse_args(argv)
    if args.command == "report":
        from coop_envs.case_studies import run_report

        return run_report(json_path=args.json)
    parser.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
