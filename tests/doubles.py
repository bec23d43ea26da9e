"""Test doubles and helpers shared by the orchestrator, study and reliability tests
(``tests/`` is on sys.path)."""

import os
import time

from roska.evolution.executors import InProcessExecutor
from roska.llm.base import Reply


def gone_within(pid, seconds):
    """Whether process ``pid`` has ended within ``seconds`` (polled)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


class ScriptedDesigner:
    """Replies from a script, one list of K texts per request."""

    model = "scripted"

    def __init__(self, script):
        self.script = list(script)
        self.requests = []

    def generate(self, request):
        self.requests.append(request)
        return [Reply(text=t, model=self.model) for t in self.script.pop(0)]


class KilledAfter(InProcessExecutor):
    """Trains ``n`` jobs, then the run is killed (``KeyboardInterrupt``)."""

    def __init__(self, n):
        self.left = n

    def map(self, jobs):
        out = []
        for j in jobs:
            if self.left == 0:
                raise KeyboardInterrupt("killed")
            self.left -= 1
            out.append(super().map([j])[0])
        return out


def _killed_after(n):
    """A training progress callback that kills the run (``KeyboardInterrupt``) at its
    ``n``-th epoch."""
    seen = []

    def progress(epoch_s):
        seen.append(epoch_s)
        if len(seen) == n:
            raise KeyboardInterrupt("killed")

    return progress


class KilledInSearch(InProcessExecutor):
    """The run is killed (``KeyboardInterrupt``) in its first alpha-search job, after ``n``
    of the epochs that job trains (its trials' and its final phase's); the jobs before it
    finish."""

    def __init__(self, n):
        self.n = n

    def map(self, jobs):
        from roska.evolution.jobs import run_job

        return [
            run_job(job) if job.search is None else run_job(job, _killed_after(self.n))
            for job in jobs
        ]


class KilledInJob(InProcessExecutor):
    """The run is killed (``KeyboardInterrupt``) while its first job trains, after ``n`` of
    its epochs (their scalars logged: a kill between two checkpoints)."""

    def __init__(self, n):
        self.n = n

    def map(self, jobs):
        from roska.evolution.jobs import run_job

        return [run_job(jobs[0], _killed_after(self.n))]
