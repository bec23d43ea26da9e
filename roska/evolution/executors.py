"""Where the K independent candidates of a round train: isolated worker processes (one or a
pool, :mod:`roska.evolution.workers`), this process (debugging), or Ray.

Every job carries its own seed and writes its own result, so the executor changes wall time,
never results: ``map`` returns results in job order whatever order they finish in.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from roska.evolution.jobs import JobResult, TrainJob, run_job
from roska.evolution.workers import WorkerLimits, WorkerPoolExecutor


class Executor(Protocol):
    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]: ...

    def close(self) -> None: ...


class InProcessExecutor:
    """Runs jobs one after the other in this process (the default)."""

    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]:
        return [run_job(j) for j in jobs]

    def close(self) -> None:
        pass


def _run_one_threaded(job: TrainJob) -> JobResult:
    import torch

    torch.set_num_threads(1)
    return run_job(job)


class LocalPoolExecutor(WorkerPoolExecutor):
    """``executor.kind=pool``: ``workers`` isolated worker processes at once, one torch and one
    MuJoCo thread per job (:class:`~roska.evolution.workers.WorkerPoolExecutor`).

    Args:
        workers: number of processes.
        limits: memory ceiling and stall limits of each worker.
    """

    def __init__(self, workers: int, limits: WorkerLimits | None = None) -> None:
        super().__init__(workers, limits, threads=1, force_threads=1)


class RayExecutor:
    """Ray tasks (for clusters): ``ray.init(address)``, one CPU per job by default.

    Args:
        address: Ray cluster address (``None`` or ``"local"`` starts a local instance).
        cpus_per_job: CPUs Ray reserves per job (its torch/MuJoCo threads).
    """

    def __init__(self, address: str | None = None, cpus_per_job: int = 1) -> None:
        try:
            import ray
        except ImportError as err:  # pragma: no cover - depends on the install
            raise ImportError(
                "executor=ray needs Ray: pip install 'ray[default]'"
            ) from err
        self._ray = ray
        if not ray.is_initialized():
            ray.init(address=None if address in (None, "local") else address)
        self._remote = ray.remote(num_cpus=cpus_per_job)(_run_one_threaded)
        self.cpus_per_job = cpus_per_job

    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]:
        import dataclasses

        n = self.cpus_per_job
        jobs = [dataclasses.replace(j, mujoco_threads=n, torch_threads=n) for j in jobs]
        return list(self._ray.get([self._remote.remote(j) for j in jobs]))

    def close(self) -> None:
        pass


def make_executor(
    kind: str, workers: int = 2, address: str | None = None, limits: WorkerLimits | None = None,
    threads: int = 1,
) -> Executor:
    """``isolated`` | ``pool`` | ``inprocess`` | ``ray`` (see :class:`roska.config.ExecutorConfig`).

    ``threads``: torch threads of an ``isolated`` worker, fixed at its start (the run's
    ``torch_threads``); ``pool`` and ``ray`` jobs use one each, ``inprocess`` the run's own.
    """
    if kind == "isolated":
        return WorkerPoolExecutor(1, limits, threads=threads)
    if kind == "pool":
        return LocalPoolExecutor(workers, limits)
    if kind == "inprocess":
        return InProcessExecutor()
    if kind == "ray":
        return RayExecutor(address)
    raise ValueError(f"executor.kind must be isolated, pool, inprocess or ray, got {kind!r}")
