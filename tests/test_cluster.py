"""The same study beyond one machine: Hydra's submitit launcher (``submitit_local``, the one
that runs without SLURM) and ``executor.kind=ray`` on a local Ray instance.

Both extras are installed by ``make test`` (``cluster`` and ``ray``). The Ray tests share one
local instance (2 CPUs, no dashboard), started once for the module; the jobs its workers run
may be the faulty runners of this module (the instance's workers find it on their path).
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from roska.config import PPOConfig, TaskConfig, register_configs, to_dataclass
from roska.evolution.executors import RayExecutor, make_executor
from roska.evolution.jobs import TrainJob, load_result, run_job
from roska.evolution.orchestrator import CoEvolution
from roska.records import JobResult, RewardSpec

ray = pytest.importorskip("ray", reason="the ray extra is not installed")

pytestmark = pytest.mark.cluster

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent


def _main(*overrides, extra_env=None):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    env.update(extra_env or {})
    return subprocess.run([sys.executable, "-m", "roska.main", *overrides], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)


def _summaries(sweep_dir):
    out = {}
    for path in sweep_dir.glob("*/summary.json"):
        s = json.loads(path.read_text())
        out[s["seed"]] = (s["status"], s["mts"])
    return out


# -- Hydra's submitit launcher ---------------------------------------------------------------
def test_a_seed_gives_the_same_mts_under_submitit_local_and_the_basic_launcher(tmp_path):
    # two epochs: the second epoch's score follows an update, so the update's threads count;
    # the jobs train in the run's own process (executor.kind=inprocess: no worker start-up)
    common = ["-m", "task=ant", "method=sparse", "scale=smoke", "seed=0,1",
              "scale.epochs_eureka=2", "eval.episodes=0", "executor.kind=inprocess",
              "progress=false"]
    basic = _main(*common, f"hydra.sweep.dir={tmp_path / 'basic'}")
    assert basic.returncode == 0, basic.stderr[-3000:]
    # submitit_local runs each job in its own process (both at once), as SLURM would; its
    # environment says 2 OpenMP threads, which roska's torch_threads=1 overrides
    sub = _main(*common, "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10",
                f"hydra.sweep.dir={tmp_path / 'submitit'}", extra_env={"OMP_NUM_THREADS": "2"})
    assert sub.returncode == 0, sub.stderr[-3000:]
    assert list((tmp_path / "submitit" / ".submitit").glob("*/*_result.pkl"))  # submitit's own
    got, want = _summaries(tmp_path / "submitit"), _summaries(tmp_path / "basic")
    assert set(got) == {0, 1} and all(status == "finished" for status, _ in got.values())
    assert got == want


# -- executor.kind=ray -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ray_address():
    """One local Ray instance for the module; its address (a run connects to it)."""
    assert not ray.is_initialized()
    path = os.pathsep.join(p for p in (str(TESTS), os.environ.get("PYTHONPATH", "")) if p)
    ctx = ray.init(address="local", num_cpus=2, include_dashboard=False,
                   runtime_env={"env_vars": {"PYTHONPATH": path}})
    yield ctx.address_info["gcs_address"]
    ray.shutdown()


def run_faulty(job, progress):
    """A Ray worker's job (tests): what its key says, else the torch threads it ran with."""
    kind = job.key.split("_")[0]
    if kind == "segv":
        os.kill(os.getpid(), signal.SIGSEGV)
    if kind == "raise":
        raise RuntimeError("a bug outside the job's own handling")
    if kind == "hang":
        progress(0.01)  # one epoch, then nothing
        time.sleep(3600)
    progress(0.01)
    return JobResult(key=job.key, status="ok", reason=f"{torch.get_num_threads()} threads, "
                     f"mujoco {job.mujoco_threads}, update {job.torch_threads}")


def crash_first_candidate(job, progress):
    """The job of batch 0's first candidate kills its Ray worker (a reward that segfaults)."""
    if job.key == "b00_reward_b00_a0_k0":
        os.kill(os.getpid(), signal.SIGSEGV)
    return run_job(job, progress)


def _job(tmp_path, key):
    return TrainJob(key=key, task=TaskConfig(name="ant"), ppo=PPOConfig(), num_envs=2,
                    mujoco_threads=2, reward=RewardSpec("builtin", "sparse"), seed=0, epochs=1,
                    out_dir=str(tmp_path / key))


@pytest.mark.slow  # 19 s in one run, 507 s and a stall of more than 5 min in two others: Ray
# sometimes waits long before it starts a worker after one died (not understood yet)
def test_ray_jobs_keep_the_runs_threads_and_a_dead_worker_fails_its_job_alone(tmp_path,
                                                                              ray_address):
    ex = make_executor("ray", threads=3)  # Ray is running: this executor neither starts it...
    assert isinstance(ex, RayExecutor) and not ex.started
    ex.run = run_faulty
    jobs = [_job(tmp_path, k) for k in ("good_a", "segv_b", "raise_c", "good_d")]
    res = ex.map(jobs)
    assert [r.status for r in res] == ["ok", "failed", "failed", "ok"]
    assert res[0].reason == res[3].reason == "3 threads, mujoco 2, update 0"
    assert res[1].fault == "candidate" and "Ray worker training it died" in res[1].reason
    assert res[2].fault == "infrastructure" and "a bug outside" in res[2].reason
    for job, r in zip(jobs[1:3], res[1:3], strict=True):  # recorded, as the isolated workers do
        stored = load_result(job)
        assert stored is not None and (stored.status, stored.fault) == ("failed", r.fault)
    assert ex.map([_job(tmp_path, "good_e")])[0].status == "ok"  # the next worker works
    ex.close()
    assert ray.is_initialized()  # ... nor stops it


def test_a_ray_job_that_stops_finishing_epochs_is_stopped(tmp_path, ray_address):
    ex = RayExecutor(run=run_faulty)
    ex.limits = type(ex.limits)(stall_timeout_s=2.0, stall_factor=1.0)
    t0 = time.monotonic()
    res = ex.map([_job(tmp_path, "hang_a"), _job(tmp_path, "good_b")])
    assert time.monotonic() - t0 < 60
    assert res[0].status == "failed" and res[0].fault == "candidate"
    assert "no epoch finished" in res[0].reason
    assert res[1].status == "ok"
    ex.close()


def _cfg(*overrides):
    from hydra import compose, initialize_config_dir

    register_configs()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return to_dataclass(compose(config_name="config", overrides=list(overrides)))


EUREKA = ["task=ant", "method=eureka", "scale=smoke", "eval.episodes=0", "progress=false",
          "mujoco_threads=1"]


def test_executor_ray_gives_the_mts_of_executor_isolated(tmp_path, ray_address):
    from roska.main import run

    isolated = run(_cfg(*EUREKA, "executor.kind=isolated"), tmp_path / "isolated")
    # the command line, connecting to the running instance as a cluster's driver would
    p = _main(*EUREKA, "executor.kind=ray", f"executor.address={ray_address}",
              f"hydra.run.dir={tmp_path / 'ray'}")
    assert p.returncode == 0, p.stderr[-3000:]
    summary = json.loads((tmp_path / "ray" / "summary.json").read_text())
    assert summary["status"] == "finished"
    assert summary["mts"] == isolated.mts and summary["tts_epochs"] == isolated.tts_epochs == 16
    assert summary["best_batch"] == isolated.best_batch
    scores = {}
    for name in ("isolated", "ray"):
        cands = json.loads((tmp_path / name / "candidates.json").read_text())["candidates"]
        scores[name] = [(c["name"], c["status"], c["score"]) for c in cands]
    assert scores["ray"] == scores["isolated"]
    assert ray.cluster_resources().get("CPU") == 2  # the run's driver left the instance running


def test_a_reward_that_kills_its_ray_worker_is_a_failed_candidate(tmp_path, ray_address):
    cfg = _cfg(*EUREKA, "scale.rounds=1", "executor.kind=ray")
    ex = RayExecutor(run=crash_first_candidate)
    try:
        summary = CoEvolution(cfg, tmp_path, executor=ex).run()
    finally:
        ex.close()
    assert summary.status == "finished" and summary.failed_candidates == 1
    cands = json.loads((tmp_path / "candidates.json").read_text())["candidates"]
    assert [c["status"] for c in cands] == ["train_failed", "ok"]
    assert "Ray worker training it died" in cands[0]["error"]
    crashed = json.loads((tmp_path / "jobs" / cands[0]["job"] / "result.json").read_text())
    assert crashed["fault"] == "candidate"
    assert summary.fitness_value == cands[1]["score"]
