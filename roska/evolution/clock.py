"""How long a run took over every process that worked on it (``<run>/clock.json``).

A run that is stopped (a session ends, a node is preempted) and resumed is timed by several
processes; ``Summary.wall_s`` is only the last one's. :class:`RunClock` keeps one entry per
process in ``clock.json``: the seconds from that process's start to its last beat (every
``interval`` seconds while it runs, and when it ends). A killed process loses at most the time
since its last beat, so the total counts every process's time to within ``interval``, including
the work of a killed process that its successor redoes. Each entry also names the commit the
process ran (:func:`roska.provenance.source_commit`; ``Summary.commits``).
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType

from roska.provenance import source_commit
from roska.records import RecordError, read_json, write_json

log = logging.getLogger(__name__)

CLOCK_FILE = "clock.json"


def _has_progress(run_dir: Path) -> bool:
    """Whether an earlier process left work in ``run_dir`` (batch records or job results)."""
    jobs = run_dir / "jobs"
    return (run_dir / "rounds.json").exists() or (jobs.is_dir() and any(jobs.iterdir()))


class RunClock:
    """The elapsed seconds of each process that ran a run directory, kept in ``clock.json``.

    Use as a context manager around the run: on entry it reads the earlier processes' entries
    and starts a daemon thread that rewrites the file every ``interval`` seconds; on exit it
    stops the thread and writes the final entry.

    An earlier process whose time is unknown is a ``None`` entry: a directory with progress
    but no ``clock.json`` (written by a roska before the clock), or a damaged ``clock.json``
    (a warning names it; the run goes on, since the clock is not worth stopping a run for).
    Its :meth:`total` is then NaN, and its commit ``""`` (unknown), as in a ``clock.json``
    written before commits were kept.

    Args:
        run_dir: the run directory.
        interval: seconds between beats (> 0).
        now: the monotonic clock (seconds); a test may pass a fake one.
        commit: the commit this process runs (default: :func:`~roska.provenance.source_commit`).
    """

    def __init__(self, run_dir: str | os.PathLike[str], interval: float = 30.0,
                 now: Callable[[], float] = time.monotonic, commit: str | None = None) -> None:
        if not interval > 0:
            raise ValueError(f"RunClock: interval must be > 0 seconds, got {interval!r}")
        self.path = Path(run_dir) / CLOCK_FILE
        self.interval = float(interval)
        self._now = now
        self._t0 = now()
        self.earlier: list[float | None] = []
        self.earlier_commits: list[str] = []
        self.commit = source_commit() if commit is None else commit
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._write_lock = threading.Lock()

    def _read_earlier(self) -> tuple[list[float | None], list[str]]:
        if not self.path.exists():
            return ([None], [""]) if _has_progress(self.path.parent) else ([], [])
        try:
            data = read_json(self.path)
            entries = data["wall_s"]
            if not isinstance(entries, list) or not all(
                    x is None or (isinstance(x, (int, float)) and x >= 0) for x in entries):
                raise ValueError("'wall_s' is not a list of seconds")
            commits = data.get("commits", [""] * len(entries))
            if not (isinstance(commits, list) and len(commits) == len(entries)
                    and all(isinstance(c, str) for c in commits)):
                raise ValueError("'commits' is not a list of one commit per process")
        except (RecordError, KeyError, TypeError, ValueError) as err:
            log.warning("%s: damaged (%s); the earlier processes' time is counted as unknown",
                        self.path, err)
            return [None], [""]
        return [None if x is None else float(x) for x in entries], list(commits)

    def elapsed(self) -> float:
        """Seconds since this process's clock started."""
        return self._now() - self._t0

    def entries(self) -> list[float | None]:
        """Every process's seconds, this one's so far last."""
        return [*self.earlier, self.elapsed()]

    def total(self) -> float:
        """Seconds of all processes (NaN when an earlier one's time is unknown)."""
        e = self.entries()
        return math.nan if any(x is None for x in e) else float(sum(e))  # type: ignore[arg-type]

    def commits(self) -> list[str]:
        """Every process's commit (``""``: unknown), this one's last."""
        return [*self.earlier_commits, self.commit]

    @property
    def processes(self) -> int:
        """How many processes worked on the run, this one included."""
        return len(self.earlier) + 1

    def beat(self) -> None:
        """Write ``clock.json`` now."""
        with self._write_lock:
            write_json(self.path, {"wall_s": self.entries(), "commits": self.commits()})

    def _loop(self) -> None:
        while not self._stop.wait(self.interval):
            try:
                self.beat()
            except OSError as err:  # a full disk must not kill the run; the next beat retries
                log.warning("%s: cannot write (%s)", self.path, err)

    def __enter__(self) -> RunClock:
        self.earlier, self.earlier_commits = self._read_earlier()
        self._t0 = self._now()
        self.beat()
        self._thread = threading.Thread(target=self._loop, name="roska-run-clock", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        try:
            self.beat()
        except OSError as err:
            log.warning("%s: cannot write (%s)", self.path, err)


__all__ = ["CLOCK_FILE", "RunClock"]
