"""``python -m roska.report RUN_DIR... [--out DIR] [--readme README | --check README]``.

See :mod:`roska.report`.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from roska.report.build import write_report
from roska.report.prereg import PreregError, find_preregistration
from roska.report.readme import ReadmeError, readme_diff, splice, write_readme
from roska.report.runs import find_runs


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the command line, write the report (and the README's section), print its path.

    Args:
        argv: the arguments (default: ``sys.argv[1:]``).

    Returns:
        0 when a report with at least one run was written (and, with ``--check``, the README's
        section says what the records say); 1 when no finished run was found or ``--check``
        found a difference (printed as a unified diff); 2 when the README cannot be used (no
        such file, no markers) or a run folder's ``preregistration.json`` is bad
        (:mod:`roska.report.prereg`).
    """
    parser = argparse.ArgumentParser(
        prog="python -m roska.report",
        description="Markdown report (tables, plots) from roska run or sweep directories.",
    )
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR",
                        help="run directories or folders searched recursively for them")
    parser.add_argument("--out", default="report", metavar="DIR",
                        help="output folder for report.md, results.md and their PNGs "
                             "(default: ./report)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--readme", metavar="README",
                      help="rewrite the results section of README (between its roska.report "
                           "markers) in place; figure links relative to README's folder")
    mode.add_argument("--check", metavar="README",
                      help="write nothing (the report goes to a temporary folder); exit 1 "
                           "with a unified diff when README's results section differs from "
                           "what the records give (give the --out that --readme had: the "
                           "figure links name it)")
    args = parser.parse_args(argv)
    readme = Path(args.readme or args.check) if (args.readme or args.check) else None
    if readme is not None:
        try:
            splice(readme.read_text(), "", readme.name)  # fail before writing anything
        except (OSError, ReadmeError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
    try:
        find_preregistration(args.runs)  # fail before writing anything
    except PreregError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    runs, skipped = find_runs(args.runs)
    if not runs:  # nothing to report: write nothing (an old report stays as it was)
        for note in skipped:
            print(f"skipped {note}", file=sys.stderr)
        print("no finished runs found: nothing written"
              + (f"; {readme} left as it is" if readme is not None else ""), file=sys.stderr)
        return 1
    if args.check:  # nothing written beside the README: the report goes to a temporary folder
        with tempfile.TemporaryDirectory() as tmp:
            md = write_report(runs, skipped, args.runs, tmp, readme, figures_at=args.out)
            section = (md.parent / "results.md").read_text()
    else:
        md = write_report(runs, skipped, args.runs, args.out, readme)
        section = (md.parent / "results.md").read_text()
        print(md)
    for note in skipped:
        print(f"skipped {note}", file=sys.stderr)
    if readme is None:
        return 0
    if args.readme:
        changed = write_readme(readme, section)
        print(f"{readme}: results section {'rewritten' if changed else 'unchanged'}",
              file=sys.stderr)
    else:
        diff = readme_diff(readme, section)
        if diff:
            sys.stdout.writelines(diff)
            print(f"{readme}: results section differs from the records (rerun with --readme)",
                  file=sys.stderr)
            return 1
        print(f"{readme}: results section matches the records", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
