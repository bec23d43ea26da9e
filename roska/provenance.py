"""Which source a run ran: the git commit of the roska checkout that is imported.

A study's records name the commit each run ran at (``Summary.commits``), so that a reader can
check them against a pre-registration's commit (it must be an ancestor of every run's) and
rebuild the code of any run.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

#: the checkout's paths whose local changes make a run's code differ from its commit
SOURCE_PATHS = ("roska", "conf", "prompts", "envs_assets", "pyproject.toml", "constraints.txt")
DIRTY = "+dirty"


def _git(root: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=20, check=False
    )


def source_commit(root: str | Path | None = None) -> str:
    """The commit of the checkout roska runs from, ``""`` where that is unknown.

    Args:
        root: the directory to ask (default: the one above the imported ``roska`` package,
            the checkout's root in a clone).

    Returns:
        The full commit hash; with ``+dirty`` appended when the source (:data:`SOURCE_PATHS`)
        differs from that commit; ``""`` when ``root`` is not the top of a git checkout
        holding roska (an installed wheel) or git is missing.
    """
    base = Path(root) if root is not None else Path(__file__).resolve().parent.parent
    try:
        top = _git(base, "rev-parse", "--show-toplevel")
        if top.returncode != 0 or Path(top.stdout.strip()).resolve() != base.resolve():
            return ""  # a wheel inside some other repository's tree is not that repository
        head = _git(base, "rev-parse", "HEAD")
        if head.returncode != 0:
            return ""
        diff = _git(base, "diff", "--quiet", "HEAD", "--", *SOURCE_PATHS)
    except (OSError, subprocess.SubprocessError):
        return ""
    return head.stdout.strip() + (DIRTY if diff.returncode == 1 else "")


__all__ = ["DIRTY", "SOURCE_PATHS", "source_commit"]
