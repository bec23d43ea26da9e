"""``python -m roska.report RUN_DIR... [--out DIR]``: see :mod:`roska.report`."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the command line, write the report, print its path.

    Returns:
        0 when a report with at least one run was written, 1 when no finished run was found.
    """
    parser = argparse.ArgumentParser(
        prog="python -m roska.report",
        description="Markdown report (tables, plots) from roska run or sweep directories.",
    )
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR",
                        help="run directories or folders searched recursively for them")
    parser.add_argument("--out", default="report", metavar="DIR",
                        help="output folder for report.md and its PNGs (default: ./report)")
    args = parser.parse_args(argv)
    from roska.report.build import write_report
    from roska.report.runs import find_runs

    runs, skipped = find_runs(args.runs)
    print(write_report(runs, skipped, args.runs, args.out))
    for note in skipped:
        print(f"skipped {note}", file=sys.stderr)
    return 0 if runs else 1


if __name__ == "__main__":
    sys.exit(main())
