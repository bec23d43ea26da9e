"""Where the K independent candidates of a round train: in-process, a process pool, or Ray.

Every job carries its own seed and writes its own result, so the executor changes wall time,
never results: ``map`` returns results in job order whatever order they finish in.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Protocol

from roska.evolution.jobs import JobResult, TrainJob, run_job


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


class LocalPoolExecutor:
    """A local process pool (``spawn``), one torch thread and one MuJoCo thread per worker.

    Args:
        workers: number of processes.
    """

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"executor.workers must be >= 1, got {workers}")
        self.workers = workers
        self._pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"))

    def map(self, jobs: Sequence[TrainJob]) -> list[JobResult]:
        import dataclasses

        jobs = [dataclasses.replace(j, mujoco_threads=1, torch_threads=1) for j in jobs]
        return list(self._pool.map(_run_one_threaded, jobs))

    def close(self) -> None:
        self._pool.shutdown()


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


def make_executor(kind: str, workers: int = 2, address: str | None = None) -> Executor:
    """``inprocess`` | ``pool`` | ``ray``."""
    if kind == "inprocess":
        return InProcessExecutor()
    if kind == "pool":
        return LocalPoolExecutor(workers)
    if kind == "ray":
        return RayExecutor(address)
    raise ValueError(f"executor.kind must be inprocess, pool or ray, got {kind!r}")
