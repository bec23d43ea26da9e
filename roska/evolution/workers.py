"""Isolated training workers: a candidate's reward cannot hang, exhaust or kill the run.

Every job runs in a worker process of a persistent local pool (spawned once, reused across
jobs and rounds, so its start-up is paid once per worker). Each worker

* has a memory ceiling (``RLIMIT_AS``, ``executor.memory_gb``): an allocation beyond it fails
  inside the reward or the training, and the job fails with that cause;
* reports a heartbeat after every epoch (every alpha trial's too): a job that finishes no epoch
  for ``executor.stall_timeout_s`` (or for ``executor.stall_factor`` x the median epoch time
  seen so far, whichever is longer) is stopped (its worker is killed);
* dies with the run (``PR_SET_PDEATHSIG``), so ``kill -9`` of the run leaves no worker behind.

A worker that dies (a segfault in a reward, the kernel's out-of-memory killer, a stall) is
replaced; its job is recorded as failed, the candidate's fault, with the cause ("the worker
training it was killed by SIGSEGV"), and its ``result.json`` is written, so the candidate is
never selected and a resumed run does not train it again. The round goes on with the other
jobs. A slow reward that still returns is stopped inside the worker by the reward transform's
per-step limit (``reward.max_step_ms``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import multiprocessing as mp
import os
import signal
import statistics
import time
import traceback
from collections import deque
from collections.abc import Callable, Collection, Iterator, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any

from roska.evolution.jobs import TrainJob, result_path, run_job
from roska.procs import (
    describe_exit,
    die_with_parent,
    fix_torch_threads,
    limit_memory,
    machine_memory_bytes,
)
from roska.records import JobResult

Runner = Callable[[TrainJob, Callable[[float], None]], JobResult]

#: share of the machine's memory the workers may use together, when executor.memory_gb is 0
MEMORY_SHARE = 0.8
#: how many of the latest epoch times the stall rule's median is taken over
EPOCH_TIMES_KEPT = 256
#: markers of an allocation that failed (Python, torch's CPU allocator, C++)
_ALLOC_FAILED = ("MemoryError", "can't allocate memory", "not enough memory", "bad_alloc")


@dataclasses.dataclass(frozen=True)
class WorkerLimits:
    """What a worker may use.

    Attributes:
        memory_gb: address-space ceiling per worker in GiB (0: :data:`MEMORY_SHARE` of the
            machine's memory split between the workers).
        stall_timeout_s: the longest a job may go without finishing an epoch.
        stall_factor: ... or this many median epoch times, whichever is longer.
    """

    memory_gb: float = 0.0
    stall_timeout_s: float = 120.0
    stall_factor: float = 20.0

    def stall_limit(self, epoch_s: Collection[float]) -> float:
        """How long a job may go without finishing an epoch.

        Args:
            epoch_s: the epoch times seen so far (any job's; the latest
                :data:`EPOCH_TIMES_KEPT`).

        Returns:
            ``stall_timeout_s``, or ``stall_factor`` x the median of ``epoch_s`` when that is
            longer (none seen: ``stall_timeout_s``).
        """
        median = statistics.median(epoch_s) if epoch_s else 0.0
        return max(self.stall_timeout_s, self.stall_factor * median)

    def stalled(self, idle_s: float, epoch_s: Collection[float]) -> str | None:
        """The stall rule, for every executor that watches heartbeats.

        Args:
            idle_s: seconds since the job last finished an epoch (or started).
            epoch_s: the epoch times seen so far (see :meth:`stall_limit`).

        Returns:
            The job's failure reason when ``idle_s`` is over :meth:`stall_limit`, else
            ``None``.
        """
        limit = self.stall_limit(epoch_s)
        if idle_s <= limit:
            return None
        return (
            f"stopped: no epoch finished in {idle_s:.0f} s (limit {limit:.0f} s: "
            "executor.stall_timeout_s, or executor.stall_factor x the median epoch time); "
            "a reward or training that hangs"
        )

    def memory_bytes(self, workers: int) -> int:
        """The ceiling per worker in bytes (0: none known).

        Args:
            workers: how many workers share the machine's memory.

        Returns:
            ``memory_gb`` in bytes, else :data:`MEMORY_SHARE` of the machine's memory split
            between ``workers``.
        """
        if self.memory_gb > 0:
            return int(self.memory_gb * 2**30)
        total = machine_memory_bytes()
        return int(total * MEMORY_SHARE / max(workers, 1)) if total else 0


def _worker_main(
    conn: Connection, beat: Any, parent_pid: int, memory_bytes: int, threads: int, run: Runner
) -> None:
    """A worker's life: jobs in, results out, until ``None`` or the parent's death."""
    die_with_parent(parent_pid)
    # Ctrl-C reaches the whole process group: the run handles it (and stops its workers), a
    # worker printing its own KeyboardInterrupt traceback would only bury the run's one line
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    limit_memory(memory_bytes)
    fix_torch_threads(threads)  # the run's torch_threads, whatever OMP_NUM_THREADS says
    ceiling = f"{memory_bytes / 2**30:.1f} GB" if memory_bytes else "no"

    def progress(epoch_s: float) -> None:
        beat[0] = time.monotonic()
        beat[1] = epoch_s

    while True:
        try:
            job = conn.recv()
        except EOFError:
            return
        if job is None:
            return
        progress(0.0)  # the job started: the stall clock runs from here
        try:
            result = run(job, progress)
            if result.status == "failed" and any(m in result.reason for m in _ALLOC_FAILED):
                result.reason += f" (over the worker's memory ceiling: {ceiling}, executor.memory_gb)"
                result.save(result_path(job))
            conn.send(("ok", result))
        except BaseException as err:  # noqa: BLE001 - reported to the parent, the worker lives on
            conn.send(("error", f"{type(err).__name__}: {err}\n{traceback.format_exc()}"))


def start_spawned(proc: Any) -> None:
    """Start a spawned process, also from a process whose default start method a fresh
    interpreter does not know.

    A spawned child first sets the parent's default start method; in a worker of Hydra's
    joblib launcher that is loky's own (``"loky"``), which the child cannot find, and it dies
    at start-up. For the duration of the start the default is then ``spawn``.

    The child starts with SIGINT blocked: a Ctrl-C reaches the whole process group, and a
    child still importing its modules (before its own code can ignore it) would print a
    KeyboardInterrupt traceback under the run's one line. The signal mask is inherited across
    ``fork`` and ``exec``; in this process SIGINT is only held back while the child starts
    (a Ctrl-C then arrives right after, not lost).
    """
    method = mp.get_start_method(allow_none=True)
    with _sigint_blocked():
        if method is None or method in mp.get_all_start_methods():
            proc.start()
            return
        mp.set_start_method("spawn", force=True)
        try:
            proc.start()
        finally:
            try:
                mp.set_start_method(method, force=True)
            except ValueError:  # pragma: no cover - the method's module is gone
                pass


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """SIGINT held back in this thread while the block runs (delivered when it ends)."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class _Worker:
    def __init__(self, ctx: Any, memory_bytes: int, threads: int, run: Runner) -> None:
        self.beat = ctx.Array("d", [0.0, 0.0], lock=False)
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(
            target=_worker_main,
            args=(child, self.beat, os.getpid(), memory_bytes, threads, run),
            daemon=True,
        )
        start_spawned(self.proc)
        child.close()
        self.job: tuple[int, TrainJob] | None = None
        self.last_beat = math.inf

    def send(self, index: int, job: TrainJob) -> None:
        self.job = (index, job)
        self.beat[0] = 0.0  # set by the worker when it starts the job (after its own start-up)
        self.last_beat = math.inf
        self.conn.send(job)

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()


class WorkerPoolExecutor:
    """Jobs in a persistent pool of isolated worker processes (module docstring).

    Args:
        workers: number of worker processes (jobs running at once).
        limits: memory ceiling and stall limits.
        threads: torch threads of each worker process, fixed at its start (the run's
            ``torch_threads``; 0: torch's default, which follows ``OMP_NUM_THREADS``); jobs set
            their own update threads and MuJoCo threads as they say.
        force_threads: when > 0, every job runs with this many torch and MuJoCo threads
            (the ``pool`` executor: one each, so that workers share the cores).
        run: what a worker does with a job (a picklable function ``(job, progress) ->
            JobResult``; default :func:`~roska.evolution.jobs.run_job`; tests inject faults).
    """

    def __init__(
        self,
        workers: int = 1,
        limits: WorkerLimits | None = None,
        threads: int = 0,
        force_threads: int = 0,
        run: Runner = run_job,
    ) -> None:
        if workers < 1:
            raise ValueError(f"executor.workers must be >= 1, got {workers}")
        self.workers = workers
        self.limits = limits or WorkerLimits()
        self.threads = threads
        self.force_threads = force_threads
        self.run = run
        self._ctx = mp.get_context("spawn")
        self._pool: list[_Worker] = []
        self._epoch_s: deque[float] = deque(maxlen=EPOCH_TIMES_KEPT)
        self.replaced = 0

    def _spawn(self) -> _Worker:
        return _Worker(self._ctx, self.limits.memory_bytes(self.workers), self.threads, self.run)

    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]:
        """Run ``jobs`` on the workers; results in job order (a dead worker's job: failed)."""
        if self.force_threads > 0:
            n = self.force_threads
            jobs = [dataclasses.replace(j, mujoco_threads=n, torch_threads=n) for j in jobs]
        while len(self._pool) < min(self.workers, max(len(jobs), 1)):
            self._pool.append(self._spawn())
        todo = deque(enumerate(jobs))
        results: list[JobResult | None] = [None] * len(jobs)
        while todo or any(w.job for w in self._pool):
            for w in self._pool:
                if w.job is None and todo:
                    w.send(*todo.popleft())
            busy = [w for w in self._pool if w.job is not None]
            ready = wait([w.conn for w in busy] + [w.proc.sentinel for w in busy], timeout=1.0)
            for w in busy:
                if w.conn in ready:
                    self._receive(w, results)
            for i, w in enumerate(self._pool):
                if w.job is None:
                    continue
                cause = None
                if not w.proc.is_alive():
                    cause = f"the worker training it was {describe_exit(w.proc.exitcode)}"
                else:
                    self._watch(w)
                    idle = max(0.0, time.monotonic() - w.last_beat)
                    cause = self.limits.stalled(idle, self._epoch_s)
                if cause is not None:
                    index, job = w.job
                    results[index] = self._dead_job(job, cause)
                    w.kill()
                    self._pool[i] = self._spawn()
                    self.replaced += 1
        return [r for r in results if r is not None]

    def _watch(self, w: _Worker) -> None:
        beat, epoch_s = w.beat[0], w.beat[1]
        if beat > 0 and (beat > w.last_beat or math.isinf(w.last_beat)):
            w.last_beat = beat
            if epoch_s > 0:
                self._epoch_s.append(epoch_s)

    def _receive(self, w: _Worker, results: list[JobResult | None]) -> None:
        assert w.job is not None
        index, job = w.job
        try:
            kind, payload = w.conn.recv()
        except (EOFError, OSError):
            return  # died while sending: handled as a dead worker
        w.job = None
        if kind == "ok":
            results[index] = payload
            return
        # an error outside the job's own handling (loading its stored result, pickling...):
        # not the candidate's doing; retried on resume
        result = JobResult(
            key=job.key, status="failed", fault="infrastructure",
            reason=f"the worker could not run the job: {payload.splitlines()[0]}",
        )
        result.save(result_path(job))
        results[index] = result

    @staticmethod
    def _dead_job(job: TrainJob, cause: str) -> JobResult:
        result = JobResult(key=job.key, status="failed", fault="candidate", reason=cause)
        os.makedirs(job.out_dir, exist_ok=True)
        result.save(result_path(job))
        return result

    def close(self) -> None:
        """Stop the workers (each finishes nothing: the pool is idle between maps)."""
        for w in self._pool:
            try:
                w.conn.send(None)
            except (OSError, BrokenPipeError):
                pass
        deadline = time.monotonic() + 10
        for w in self._pool:
            w.proc.join(max(0.0, deadline - time.monotonic()))
            w.kill()
        self._pool = []

    def __del__(self) -> None:  # a pool dropped without close() still stops its workers
        for w in getattr(self, "_pool", []):
            if w.proc.is_alive():
                w.proc.kill()
