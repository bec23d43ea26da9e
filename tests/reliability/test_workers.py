"""Isolated workers: a job that kills, hangs or exhausts its worker fails alone, with its cause."""

import dataclasses
import os
import time

import pytest
from doubles import gone_within
from reliability_faults import run_faulty

from roska.config import PPOConfig, TaskConfig
from roska.evolution.jobs import TrainJob, load_result
from roska.evolution.workers import WorkerLimits, WorkerPoolExecutor
from roska.records import RewardSpec

pytestmark = pytest.mark.process


def _job(tmp_path, key):
    return TrainJob(
        key=key, task=TaskConfig(name="ant"), ppo=PPOConfig(), num_envs=2, mujoco_threads=1,
        reward=RewardSpec("builtin", "sparse"), seed=0, epochs=1, out_dir=str(tmp_path / key),
    )


@pytest.fixture
def pool():
    made = []

    def make(**kw):
        ex = WorkerPoolExecutor(run=run_faulty, **kw)
        made.append(ex)
        return ex

    yield make
    for ex in made:
        ex.close()


@pytest.mark.parametrize("fault, cause", [("segv", "SIGSEGV"), ("oob", "SIGSEGV")])
def test_a_job_that_kills_its_worker_fails_alone_and_the_pool_goes_on(tmp_path, pool, fault, cause):
    ex = pool(workers=1)
    jobs = [_job(tmp_path, "good_a"), _job(tmp_path, f"{fault}_b"), _job(tmp_path, "good_c")]
    res = ex.map(jobs)
    assert [r.status for r in res] == ["ok", "failed", "ok"]
    assert f"killed by {cause}" in res[1].reason and res[1].fault == "candidate"
    assert ex.replaced == 1
    # recorded: a resumed run loads the failure instead of training the candidate again
    stored = load_result(jobs[1])
    assert stored is not None and stored.status == "failed" and cause in stored.reason
    assert ex.map([_job(tmp_path, "good_d")])[0].status == "ok"  # the replacement works


def test_a_job_that_stops_finishing_epochs_is_stopped(tmp_path, pool):
    ex = pool(workers=2, limits=WorkerLimits(stall_timeout_s=2.0, stall_factor=1.0))
    t0 = time.monotonic()
    res = ex.map([_job(tmp_path, "hang_a"), _job(tmp_path, "good_b")])
    assert time.monotonic() - t0 < 60
    assert res[0].status == "failed" and "no epoch finished" in res[0].reason
    assert res[1].status == "ok"


def test_a_job_over_the_memory_ceiling_fails_without_taking_the_machine(tmp_path, pool):
    ex = pool(workers=1, limits=WorkerLimits(memory_gb=3.0))
    res = ex.map([_job(tmp_path, "alloc_a"), _job(tmp_path, "good_b")])
    assert res[0].status == "failed"
    assert "MemoryError" in res[0].reason or "memory" in res[0].reason
    assert res[1].status == "ok"


def test_an_error_outside_the_job_is_an_infrastructure_fault(tmp_path, pool):
    ex = pool(workers=1)
    res = ex.map([_job(tmp_path, "raise_a")])
    assert res[0].status == "failed" and res[0].fault == "infrastructure"
    assert "a bug outside" in res[0].reason


def test_workers_die_with_the_run(tmp_path):
    """A worker's parent killed with -9 takes the worker with it (PR_SET_PDEATHSIG), while
    the worker is in a job: it reads nothing from its pipe then, so the pipe's end does not
    stop it, only the signal does."""
    import pickle
    import subprocess
    import sys

    job = tmp_path / "job.pkl"
    job.write_bytes(pickle.dumps(_job(tmp_path, "busy_a")))
    code = (
        "import pickle, sys\n"
        f"sys.path.insert(0, {os.path.dirname(__file__)!r})\n"
        "from roska.evolution.workers import WorkerPoolExecutor\n"
        "from reliability_faults import run_faulty\n"
        "ex = WorkerPoolExecutor(workers=1, run=run_faulty)\n"
        f"ex.map([pickle.loads(open({str(job)!r}, 'rb').read())])\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code])
    busy = tmp_path / "busy_a" / "busy"
    deadline = time.monotonic() + 120  # the worker's imports take ~20 s on a loaded machine
    while not busy.is_file() or not busy.read_text():
        assert parent.poll() is None, "the run ended before its worker took the job"
        assert time.monotonic() < deadline, "the worker never started its job"
        time.sleep(0.2)
    worker = int(busy.read_text())
    parent.kill()
    parent.wait()
    if not gone_within(worker, 30):
        os.kill(worker, 9)
        pytest.fail("the worker outlived its parent")


def test_same_results_as_in_process(tmp_path):
    """The real run_job in a worker gives the result it gives in this process."""
    from roska.evolution.jobs import run_job

    # one torch thread in both places (a run sets its process's count from torch_threads)
    job = dataclasses.replace(
        _job(tmp_path, "real"), epochs=2, ppo=PPOConfig(horizon=4), torch_threads=1
    )
    ex = WorkerPoolExecutor(workers=1)
    try:
        pooled = ex.map([job])[0]
    finally:
        ex.close()
    local = run_job(dataclasses.replace(job, out_dir=str(tmp_path / "local")))
    assert pooled.status == local.status == "ok"
    assert [r["task_score"] for r in pooled.records] == [r["task_score"] for r in local.records]
