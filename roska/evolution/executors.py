"""Where the K independent candidates of a round train: isolated worker processes (one or a
pool, :mod:`roska.evolution.workers`), this process (debugging), or Ray tasks (a local Ray
instance or a cluster).

Every job carries its own seed and writes its own result, so the executor changes wall time,
never results: ``map`` returns results in job order whatever order they finish in.
"""

from __future__ import annotations

import logging
import os
import time
from collections import deque
from collections.abc import Sequence
from typing import Any, Protocol

from roska.config import ConfigError
from roska.evolution.jobs import JobResult, TrainJob, result_path, run_job
from roska.evolution.workers import EPOCH_TIMES_KEPT, Runner, WorkerLimits, WorkerPoolExecutor
from roska.procs import fix_torch_threads

log = logging.getLogger(__name__)


class Executor(Protocol):
    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]: ...

    def close(self) -> None: ...


class InProcessExecutor:
    """Runs jobs one after the other in this process (the default)."""

    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]:
        return [run_job(j) for j in jobs]

    def close(self) -> None:
        pass


class LocalPoolExecutor(WorkerPoolExecutor):
    """``executor.kind=pool``: ``workers`` isolated worker processes at once, one torch and one
    MuJoCo thread per job (:class:`~roska.evolution.workers.WorkerPoolExecutor`).

    Args:
        workers: number of processes.
        limits: memory ceiling and stall limits of each worker.
    """

    def __init__(self, workers: int, limits: WorkerLimits | None = None) -> None:
        super().__init__(workers, limits, threads=1, force_threads=1)


def _ray_job(job: TrainJob, threads: int, run: Runner, beats: Any) -> JobResult:
    """A job in a Ray worker process: the run's torch threads, a heartbeat after every epoch."""
    fix_torch_threads(threads)  # the run's torch_threads, whatever Ray's OMP_NUM_THREADS says
    beats.beat.remote(job.key, 0.0)  # started: the stall clock runs from here

    def progress(epoch_s: float) -> None:
        beats.beat.remote(job.key, epoch_s)

    return run(job, progress)


class _Beats:
    """A Ray actor: when each running job last finished an epoch, on the actor's own clock."""

    def __init__(self) -> None:
        self.last: dict[str, float] = {}
        self.epoch_s: deque[float] = deque(maxlen=EPOCH_TIMES_KEPT)

    def beat(self, key: str, epoch_s: float) -> None:
        self.last[key] = time.monotonic()
        if epoch_s > 0:
            self.epoch_s.append(epoch_s)

    def poll(self, keys: list[str]) -> tuple[dict[str, float], list[float]]:
        """Seconds since each started job's last beat, and the epoch times seen so far.

        Args:
            keys: the jobs asked about (those not started yet are left out).

        Returns:
            ``({key: idle seconds}, epoch times)``, for :meth:`WorkerLimits.stalled`.
        """
        now = time.monotonic()
        idle = {k: now - self.last[k] for k in keys if k in self.last}
        return idle, list(self.epoch_s)

    def forget(self, key: str) -> None:
        self.last.pop(key, None)


class RayExecutor:
    """``executor.kind=ray``: every job a Ray task, on a local Ray instance or a cluster.

    Jobs run with the run's thread settings: the Ray worker's torch threads are the run's
    ``torch_threads`` (fixed before every job, whatever ``OMP_NUM_THREADS`` Ray set), and each
    job keeps its own ``mujoco_threads`` and update threads, so results are those of the
    ``isolated`` executor. Ray reserves as many CPUs per job as it uses threads at once.

    A job whose Ray worker dies (a segfault in its reward, a kill, Ray's memory monitor) or
    that finishes no epoch within the stall limit (its task is then cancelled, its worker
    killed) fails alone, the candidate's fault, with its ``result.json`` written, as in the
    isolated workers; a task that raises outside the job's own handling, or a node or object
    lost, is an infrastructure fault (trained again on resume). Tasks are never retried by Ray.
    ``executor.memory_gb`` is not applied (Ray's workers are shared between jobs): Ray's own
    memory monitor stops a job that exhausts its node.

    Jobs write their results under the run directory, so on a cluster of several machines it
    must be on a file system every node mounts at the same path.

    Args:
        address: Ray's address (``None`` or ``"local"``: a local instance of ``num_cpus`` CPUs,
            no dashboard, unless Ray is already initialised in this process; ``"auto"``,
            ``"host:port"`` or ``"ray://host:port"``: a running cluster).
        cpus_per_job: CPUs Ray reserves per job (0: as many as the job's threads, at most the
            cluster's CPUs).
        limits: stall limits (``stall_timeout_s``, ``stall_factor``).
        threads: torch threads of the Ray worker while it runs a job (the run's
            ``torch_threads``; 0: leave them).
        num_cpus: CPUs of a local instance (``None``: Ray's default, the machine's).
        run: what a Ray worker does with a job (a picklable ``(job, progress) -> JobResult``;
            default :func:`~roska.evolution.jobs.run_job`; tests inject faults).
    """

    def __init__(
        self,
        address: str | None = None,
        cpus_per_job: int = 0,
        limits: WorkerLimits | None = None,
        threads: int = 1,
        num_cpus: int | None = None,
        run: Runner = run_job,
    ) -> None:
        try:
            import ray
        except ImportError:  # pragma: no cover - depends on the install
            raise ConfigError(
                "executor.kind: executor.kind=ray needs Ray: pip install 'roska[ray]'"
            ) from None
        self._ray = ray
        self.started = False  # whether this executor started Ray (then close() stops it)
        if not ray.is_initialized():
            if address in (None, "local"):
                ray.init(address="local", num_cpus=num_cpus, include_dashboard=False)
            else:
                try:
                    ray.init(address=address)
                except ConnectionError as err:
                    raise ConfigError(
                        f"executor.address: no Ray cluster at {address!r} ({err})") from None
            self.started = True
        self.cpus_per_job = cpus_per_job
        self.limits = limits or WorkerLimits()
        if self.limits.memory_gb > 0:
            log.warning("executor.memory_gb=%s is not applied to Ray's workers (Ray's memory "
                        "monitor stops a job that exhausts its node)", self.limits.memory_gb)
        self.threads = threads
        self.run = run
        # Ray's handles: their .remote() methods are made at run time, beyond a type checker
        self._remote: Any = ray.remote(max_retries=0)(_ray_job)
        self._beats: Any = ray.remote(_Beats).options(num_cpus=0).remote()

    def _cpus(self, job: TrainJob) -> float:
        if self.cpus_per_job > 0:
            return self.cpus_per_job
        want = max(job.mujoco_threads, job.torch_threads, self.threads, 1)
        return min(want, self._ray.cluster_resources().get("CPU", want))

    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]:
        """Run ``jobs`` as Ray tasks; results in job order (a dead worker's job: failed)."""
        ray = self._ray
        results: list[JobResult | None] = [None] * len(jobs)
        pending = {
            self._remote.options(num_cpus=self._cpus(j)).remote(
                j, self.threads, self.run, self._beats): i
            for i, j in enumerate(jobs)
        }
        stalled: dict[Any, str] = {}
        try:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
                for ref in ready:
                    i = pending.pop(ref)
                    results[i] = self._result(ref, jobs[i], stalled.pop(ref, None))
                    self._beats.forget.remote(jobs[i].key)
                if pending:
                    self._stop_stalled(pending, jobs, stalled)
        except BaseException:  # an interrupt: no task of this run goes on without it
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception:  # noqa: BLE001 - Ray itself is gone
                    pass
            raise
        return [r for r in results if r is not None]

    def _stop_stalled(self, pending: dict[Any, int], jobs: Sequence[TrainJob],
                      stalled: dict[Any, str]) -> None:
        """Cancel the pending tasks that break the stall rule (:meth:`WorkerLimits.stalled`).

        Args:
            pending: the tasks still running, with their jobs' indices.
            jobs: the jobs of this ``map``.
            stalled: the failure reason of each task stopped so far (added to).
        """
        try:
            idle, epoch_s = self._ray.get(
                self._beats.poll.remote([jobs[i].key for i in pending.values()]), timeout=30)
        except self._ray.exceptions.RayError:  # the heartbeat actor is gone: no stall check
            return
        for ref, i in pending.items():
            if ref in stalled:
                continue
            cause = self.limits.stalled(idle.get(jobs[i].key, 0.0), epoch_s)
            if cause is not None:
                stalled[ref] = cause
                self._ray.cancel(ref, force=True)

    def _result(self, ref: Any, job: TrainJob, stalled: str | None) -> JobResult:
        """The job's result, or its failure: the candidate's when its worker died."""
        exc = self._ray.exceptions
        try:
            return self._ray.get(ref)
        except (exc.WorkerCrashedError, exc.OutOfMemoryError, exc.TaskCancelledError) as err:
            if stalled is None and isinstance(err, exc.TaskCancelledError):
                return self._failed(job, "infrastructure", f"its Ray task was cancelled ({err})")
            if stalled is not None:
                cause = stalled
            elif isinstance(err, exc.OutOfMemoryError):
                cause = "the Ray worker training it was killed by Ray's memory monitor"
            else:
                cause = ("the Ray worker training it died (a crash in its reward or training: "
                         "a segfault, a kill)")
            return self._failed(job, "candidate", cause)
        except exc.RayTaskError as err:  # raised outside the job's own handling
            cause = err.cause if err.cause is not None else err
            first = str(cause).splitlines()
            return self._failed(job, "infrastructure", "the Ray worker could not run the job: "
                                f"{type(cause).__name__}: {first[0] if first else ''}")
        except exc.RayError as err:  # a node or an object lost, Ray itself failing
            return self._failed(job, "infrastructure", f"Ray failed to run the job: "
                                f"{type(err).__name__}: {str(err).splitlines()[0]}")

    @staticmethod
    def _failed(job: TrainJob, fault: str, reason: str) -> JobResult:
        result = JobResult(key=job.key, status="failed", fault=fault, reason=reason)
        os.makedirs(job.out_dir, exist_ok=True)
        result.save(result_path(job))
        return result

    def close(self) -> None:
        """Stop Ray if this executor started it (a cluster, or Ray started by the caller,
        is left running)."""
        if self._ray.is_initialized():
            try:
                self._ray.kill(self._beats)
            except Exception:  # noqa: BLE001 - already gone with its cluster
                pass
            if self.started:
                self._ray.shutdown()
        self.started = False


def make_executor(
    kind: str, workers: int = 2, address: str | None = None, limits: WorkerLimits | None = None,
    threads: int = 1,
) -> Executor:
    """``isolated`` | ``pool`` | ``inprocess`` | ``ray`` (see :class:`roska.config.ExecutorConfig`).

    ``threads``: torch threads of an ``isolated`` worker, fixed at its start, and of a Ray
    worker while it runs a job (the run's ``torch_threads``); ``pool`` jobs use one each,
    ``inprocess`` the run's own. ``address``: Ray's (``None``: a local instance).
    """
    if kind == "isolated":
        return WorkerPoolExecutor(1, limits, threads=threads)
    if kind == "pool":
        return LocalPoolExecutor(workers, limits)
    if kind == "inprocess":
        return InProcessExecutor()
    if kind == "ray":
        return RayExecutor(address, limits=limits, threads=threads)
    raise ValueError(f"executor.kind must be isolated, pool, inprocess or ray, got {kind!r}")
