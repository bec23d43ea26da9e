"""End-to-end smoke runs of ``python -m roska.main`` (torchrl sota-CI style: tiny budgets)."""

import dataclasses
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from roska.records import Summary

ROOT = Path(__file__).resolve().parents[1]
SUMMARY_KEYS = {f.name for f in dataclasses.fields(Summary)}


def _run(*overrides, cwd, extra_env=None):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    env.update(extra_env or {})
    return subprocess.run(
        [sys.executable, "-m", "roska.main", *overrides],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_default_main_job_is_roska_and_runs_at_smoke_scale(tmp_path):
    p = _run(
        "scale=smoke", "method.initial_points=[0.0,1.0]", "method.bo_evaluations=3",
        "progress=false", f"hydra.run.dir={tmp_path}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert "ant roska scale=smoke" in p.stdout and "MTS = " in p.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["method"] == "roska" and summary["batches"] == 2
    assert set(summary) == SUMMARY_KEYS
    assert summary["eval_episodes"] == 8 and summary["eval_score"] is not None
    assert (tmp_path / "best" / "reward.py").exists()
    assert p.stdout.splitlines()[0] == f"roska: ant roska scale=smoke seed=0 -> {tmp_path}"
    last = p.stdout.splitlines()[-1]
    assert last.startswith(f"ant roska scale=smoke seed=0: held-out {summary['eval_score']:.4f}")
    # resume on a finished run loads everything and reports the same result, in its own
    # directory: Hydra's directory for the resume is not left behind
    q = _run(f"resume={tmp_path}", "progress=false", f"hydra.run.dir={tmp_path}/again", cwd=ROOT)
    assert q.returncode == 0, q.stderr[-3000:]
    assert q.stdout.startswith(f"roska: resuming ant roska scale=smoke seed=0 in {tmp_path} (")
    assert "2 batches asked" in q.stdout.splitlines()[0]
    assert json.loads((tmp_path / "summary.json").read_text())["mts"] == summary["mts"]
    assert not (tmp_path / "again").exists()


@pytest.mark.e2e
@pytest.mark.parametrize("fitness", ["mts", "smoothed", "validation"])
def test_each_fitness_runs_roska_and_names_itself_its_kept_epoch_and_se(tmp_path, fitness):
    p = _run(
        "task=ant", "method=roska", "scale=smoke", f"fitness={fitness}",
        "method.initial_points=[0.0,1.0]", "method.bo_evaluations=3", "progress=false",
        f"hydra.run.dir={tmp_path}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    s = json.loads((tmp_path / "summary.json").read_text())
    assert (s["fitness"], s["keep"]) == (fitness, "best")
    assert s["fitness_se"] > 0 and math.isfinite(s["fitness_se"])
    # the kept state's epoch within its job, the same number best/best.json names
    best = json.loads((tmp_path / "best" / "best.json").read_text())
    assert s["best_epoch"] == best["best_epoch"] >= 1
    assert s["fitness_value"] == pytest.approx(best["score"])
    # validation episodes are env steps too: counted for that fitness only
    assert (s["validation_frames"] > 0) == (fitness == "validation")


@pytest.mark.e2e
@pytest.mark.parametrize("task, method", [("humanoid", "human"), ("ant", "sparse")])
def test_smoke_run_prints_mts_and_writes_records(tmp_path, task, method):
    run_dir = tmp_path / "run"
    p = _run(
        f"task={task}", f"method={method}", "scale=smoke", "progress=false",
        f"hydra.run.dir={run_dir}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert "MTS = " in p.stdout
    summary = json.loads((run_dir / "summary.json").read_text())
    assert set(summary) == SUMMARY_KEYS  # the same shape as a co-evolution run's
    assert summary["eval_episodes"] == 8 and len(summary["eval_ci95"]) == 2
    assert summary["task"] == task and summary["method"] == method
    assert summary["tts_epochs"] == 4 and summary["tts_frames"] == 4 * 16 * 32
    job = json.loads((run_dir / "jobs" / f"b00_{method}" / "result.json").read_text())
    assert len(job["records"]) == 4
    assert summary["mts"] == pytest.approx(max(r["task_score"] for r in job["records"]))
    assert (run_dir / "best" / "policy.pt").exists() and (run_dir / "config.yaml").exists()
    assert (run_dir / "jobs" / f"b00_{method}" / "logs" / "scalars" / "task_score.csv").exists()


USER_METHOD = """\
# a method row that lives outside the package: Eureka's loop with a winner extension
name: my_eureka_plus
rewards: designer
first: eureka
evolve: false
search: none
post: none
extend_first: init
extend: init
feedback: winner
dynamic_population: false
rounds: 2
samples: 1
"""


@pytest.mark.e2e
def test_a_method_defined_outside_the_package_runs(tmp_path):
    conf = tmp_path / "myconf"
    (conf / "method").mkdir(parents=True)
    (conf / "method" / "my_eureka_plus.yaml").write_text(USER_METHOD)
    run_dir = tmp_path / "run"
    p = _run(
        f"hydra.searchpath=[file://{conf}]", "method=my_eureka_plus", "scale=smoke",
        "progress=false", f"hydra.run.dir={run_dir}", cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    # 2 batches x 1 candidate x T_eureka (4) + 2 winner extensions of T_init (2)
    assert summary["method"] == "my_eureka_plus"
    assert summary["tts_epochs"] == summary["planned_tts_epochs"] == 2 * 4 + 2 * 2
    assert (run_dir / "jobs" / "b01_winner" / "result.json").exists()


# ROSKA at scale=smoke (T_init 2, T_best 2, T_BO 1, T_post 1, N = K = 2, J = 12; the arithmetic
# is in tests/test_metrics.py): its final policy trains 2 + 2 + (1 + 1 + 2) = 8 epochs in
# sequence; its TTS is 2 x 2 + 2 + 2 x (12 x 1 + 1) + 2 = 34. The user row above (Eureka with
# T_init extensions, 2 x 1 candidates): sequential T_eureka 4 + T_init 2 = 6, TTS 2 x 4 + 2 x 2.
@pytest.mark.e2e
@pytest.mark.parametrize(
    "overrides, epochs, label",
    [
        (["method=sparse", "method.epochs=sequential"], 8, "sparse(epochs=sequential)"),
        (["method=sparse", "method.epochs=tts"], 34, "sparse(epochs=tts)"),
        (["method=human_seq", "method.compare=my_eureka_plus"], 6,
         "human_seq(epochs=sequential of my_eureka_plus)"),
    ],
)
def test_a_baseline_trains_the_compared_rows_planned_epochs(tmp_path, overrides, epochs, label):
    conf = tmp_path / "myconf"
    (conf / "method").mkdir(parents=True)
    (conf / "method" / "my_eureka_plus.yaml").write_text(USER_METHOD)
    run_dir = tmp_path / "run"
    p = _run(
        "task=ant", *overrides, "scale=smoke", "eval.episodes=0", "progress=false",
        # the end state is kept: the policy trained the whole budget in sequence
        "policy.keep=last",
        f"hydra.searchpath=[file://{conf}]", f"hydra.run.dir={run_dir}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert f"(TTS {epochs} epochs) -> {run_dir}" in p.stdout  # the run dir is still Hydra's
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["label"] == label and summary["batches"] == summary["candidates"] == 1
    assert summary["tts_epochs"] == summary["planned_tts_epochs"] == epochs
    assert summary["sequential_epochs"] == epochs
    job = next((run_dir / "jobs").glob("b00_*/result.json"))
    assert len(json.loads(job.read_text())["records"]) == epochs


@pytest.mark.e2e
def test_multirun_sweeps_seeds(tmp_path):
    p = _run(
        "-m", "task=ant", "method=human", "scale=smoke", "progress=false", "seed=0,1",
        "scale.epochs_eureka=1", f"hydra.sweep.dir={tmp_path}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    summaries = sorted(tmp_path.glob("*/summary.json"))
    assert len(summaries) == 2
    assert sorted(json.loads(s.read_text())["seed"] for s in summaries) == [0, 1]


@pytest.mark.e2e
@pytest.mark.parametrize(
    "override, message",
    [
        ("ppo.lrr=1", "Key 'lrr' not in 'PPOConfig'"),
        ("scale.num_envs=0", "scale.num_envs: must be >= 1"),
        ("ppo.gamma=2.0", "ppo.gamma: must be in (0, 1]"),
        ("method.search=foo", "method.search: must be scbo, uniform, fixed or none"),
        ("method.first=foo", "method.first: budget 'foo'"),
        ("llm=openai", "OPENAI_API_KEY"),
        ("task.name=antt", "unknown task 'antt'"),
        ("method.alpha=1.5", "method.alpha: must be in [0, 1]"),
        ("method.epochs=sequential", "method.epochs: only a row whose reward is fixed"),
    ],
)
def test_bad_config_fails_at_start_up_naming_the_key(tmp_path, override, message):
    p = _run(override, "scale=smoke", "method=eureka", f"hydra.run.dir={tmp_path}", cwd=ROOT)
    assert p.returncode != 0
    assert message in p.stderr + p.stdout


@pytest.mark.parametrize(
    "override, message",
    [
        ("ppo.max_lr=-0.001", "ppo.lr: must lie in [ppo.min_lr, ppo.max_lr]"),
        ("ppo.min_lr=0.1", "ppo.lr: must lie in [ppo.min_lr, ppo.max_lr]"),
        ("ppo.kl_threshold=-1", "ppo.kl_threshold: must be > 0"),
        ("ppo.critic_coeff=-5", "ppo.critic_coeff: must be > 0"),
        ("method.initial_points=[0.5,0.5]", "method.initial_points: must be distinct"),
        ("seed=-1", "seed: must be in [0, 2**31)"),
        ("torch_threads=0", "torch_threads: must be >= 1"),
        ("logger=mlflow", "logger: must be one of csv, tensorboard, both, wandb, none"),
        ("ppo.update_precision=float16", "ppo.update_precision: must be float32 or bfloat16"),
    ],
)
def test_values_that_would_train_nonsense_fail_naming_the_key(override, message):
    from hydra import compose, initialize_config_dir

    from roska.config import ConfigError, register_configs, to_dataclass

    register_configs()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[override])
    with pytest.raises(ConfigError, match=re.escape(message)):
        to_dataclass(cfg)


def _installed(module):
    import importlib.util

    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        return False


def report_threads(job, progress):
    """A worker's job (tests): its torch thread count, in the result's reason."""
    import torch

    from roska.records import JobResult

    return JobResult(key=job.key, status="ok", reason=str(torch.get_num_threads()))


@pytest.mark.process
@pytest.mark.parametrize("omp", ["1", "2"])
def test_workers_fix_torch_threads_whatever_omp_num_threads_says(tmp_path, monkeypatch, omp):
    from roska.config import PPOConfig, TaskConfig
    from roska.evolution.executors import make_executor
    from roska.evolution.jobs import TrainJob
    from roska.evolution.workers import WorkerPoolExecutor
    from roska.records import RewardSpec

    assert make_executor("isolated", threads=3).threads == 3
    monkeypatch.setenv("OMP_NUM_THREADS", omp)  # what a launcher leaves (joblib's workers: 1)
    job = TrainJob(key="probe", task=TaskConfig(), ppo=PPOConfig(), num_envs=1, mujoco_threads=1,
                   reward=RewardSpec("builtin", "sparse"), seed=0, epochs=1,
                   out_dir=str(tmp_path / "probe"))
    ex = WorkerPoolExecutor(1, threads=3, run=report_threads)
    try:
        (res,) = ex.map([job])
    finally:
        ex.close()
    assert res.reason == "3"


@pytest.mark.e2e
@pytest.mark.skipif(not _installed("hydra_plugins.hydra_joblib_launcher"),
                    reason="the sweep extra (hydra-joblib-launcher) is not installed")
def test_a_seed_gives_the_same_mts_under_the_basic_and_the_joblib_launcher(tmp_path):
    common = ["-m", "task=ant", "method=human", "scale=smoke", "seed=0", "progress=false",
              "eval.episodes=0"]
    # n_jobs=1: joblib runs the job in this process; n_jobs=2: in a loky worker, whose
    # OMP_NUM_THREADS loky sets to cores // n_jobs
    joblib = ["hydra/launcher=joblib", "hydra.launcher.n_jobs"]
    launchers = {"basic": [], "joblib1": [joblib[0], f"{joblib[1]}=1"],
                 "joblib2": [joblib[0], f"{joblib[1]}=2"]}
    mts = {}
    for name, extra in launchers.items():
        p = _run(*common, *extra, f"hydra.sweep.dir={tmp_path / name}", cwd=ROOT)
        assert p.returncode == 0, p.stderr[-3000:]
        (path,) = (tmp_path / name).glob("*/summary.json")
        mts[name] = json.loads(path.read_text())["mts"]
    assert mts["joblib1"] == mts["joblib2"] == mts["basic"], mts


@pytest.mark.e2e
def test_run_level_records_in_tensorboard_and_csv(tmp_path):
    run_dir = tmp_path / "run"
    p = _run(
        "scale=smoke", "method.initial_points=[0.0,1.0]", "method.bo_evaluations=3",
        "logger=both", "eval.episodes=0", "progress=false", f"hydra.run.dir={run_dir}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    llm = summary["llm"]
    assert llm["prompt_tokens"] > 0 and llm["cost_usd_spent"] == llm["cost_usd_replayed"] == 0.0
    evolved = [c for c in json.loads((run_dir / "candidates.json").read_text())["candidates"]
               if c["search"] is not None]
    assert evolved
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(run_dir / "tb"), size_guidance={"scalars": 0, "tensors": 0})
    acc.Reload()
    tags = acc.Tags()
    assert {"run/best_score", "run/alpha", "llm/prompt_tokens", "llm/completion_tokens",
            "llm/cost_usd"} <= set(tags["scalars"])
    alphas = acc.Scalars("run/alpha")
    assert sorted(a.value for a in alphas) == pytest.approx(
        sorted(c["search"]["best_alpha"] for c in evolved))
    best = acc.Scalars("run/best_score")
    assert [b.step for b in best] == sorted(b.step for b in best)  # vs. cumulative epochs
    assert best[-1].step == summary["tts_epochs"]
    assert best[-1].value == pytest.approx(summary["fitness_value"])  # V: the fitness
    tokens = acc.Scalars("llm/prompt_tokens")
    assert tokens[-1].value == llm["prompt_tokens"]
    assert any(t.startswith("run/best_reward") for t in tags["tensors"])
    assert list((run_dir / "tb").glob("*/events.out.tfevents.*"))  # add_hparams' own run
    # the same in CSV: scalars, the best reward's code and the config as text
    logs = run_dir / "logs"
    assert (logs / "scalars" / "run" / "alpha.csv").exists()
    assert (logs / "scalars" / "llm" / "cost_usd.csv").exists()
    texts = list((logs / "texts" / "run").glob("best_reward*.txt"))
    assert texts and any("def compute_reward" in t.read_text() for t in texts)
    hparams = (logs / "texts" / "hparams0.txt").read_text()
    assert "ppo.lr: " in hparams and "torch_threads: 1" in hparams


@pytest.mark.e2e
@pytest.mark.skipif(not _installed("wandb"), reason="the wandb extra is not installed")
def test_logger_wandb_writes_an_offline_run(tmp_path):
    run_dir = tmp_path / "run"
    p = _run(
        "task=ant", "method=human", "scale=smoke", "logger=wandb", "eval.episodes=0",
        "progress=false", f"hydra.run.dir={run_dir}", cwd=ROOT,
        extra_env={"WANDB_MODE": "offline", "WANDB_SILENT": "true"},
    )
    assert p.returncode == 0, p.stderr[-3000:]
    (offline,) = (run_dir / "wandb").glob("offline-run-*")
    assert list(offline.glob("*.wandb"))
    # the jobs log to CSV (one W&B run per run, not per job)
    assert (run_dir / "jobs" / "b00_human" / "logs" / "scalars" / "task_score.csv").exists()


def test_logger_wandb_without_the_extra_fails_at_start_up_naming_it(monkeypatch):
    import importlib.util

    from hydra import compose, initialize_config_dir

    from roska.config import ConfigError, register_configs, to_dataclass
    from roska.rl import loggers

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "wandb" else find_spec(name, *a))
    register_configs()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["logger=wandb"])
    with pytest.raises(ConfigError, match=re.escape("logger: logger=wandb needs the wandb package: "
                                                    "pip install 'roska[wandb]'")):
        to_dataclass(cfg)  # before anything runs or is written
    with pytest.raises(ConfigError, match=re.escape("pip install 'roska[wandb]'")):
        loggers.make_logger_for("wandb", Path("unused"))


@pytest.mark.e2e
@pytest.mark.parametrize("override", ["tsk=ant", "+tsk=ant", "+task.nme=ant", "sed=3"])
def test_a_misspelt_key_fails_naming_the_key_and_leaves_no_directory(tmp_path, override):
    p = _run(override, "scale=smoke", cwd=tmp_path)
    assert p.returncode == 1
    key = {"sed=3": "seed", "+task.nme=ant": "name"}.get(override, "task")
    assert f"(did you mean '{key}'?)" in p.stderr
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "outputs").exists()


@pytest.mark.e2e
def test_a_failed_start_leaves_no_directory(tmp_path):
    p = _run("task.name=antt", "scale=smoke", cwd=tmp_path)
    assert p.returncode == 1 and "unknown task 'antt'" in p.stderr
    assert not (tmp_path / "outputs").exists()


def test_override_keys_are_checked_before_hydra_composes():
    from roska.config import ConfigError, check_override_keys

    check_override_keys(["-m", "task=ant", "+study=cpu", "hydra/launcher=joblib", "seed=1,2",
                         "ppo.lr=1e-3", "hydra.run.dir=x", "--cfg", "job"])
    for bad, near in (("tsk=ant", "task"), ("+tsk=ant", "task"), ("~mthod", "method"),
                      ("++sed=2", "seed")):
        with pytest.raises(ConfigError, match=rf"unknown key .* \(did you mean '{near}'\?\)"):
            check_override_keys([bad])


def test_composed_keys_are_checked_against_the_schema():
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from roska.config import CONF_DIR, ConfigError, check_config_keys, register_configs

    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config")
    check_config_keys(cfg)
    OmegaConf.update(cfg, "scale.epochs_bogus", 3, force_add=True)  # what Hydra's + does
    with pytest.raises(ConfigError, match=r"unknown key 'scale.epochs_bogus'"):
        check_config_keys(cfg)


@pytest.mark.process
def test_ctrl_c_prints_one_line_with_the_resume_command(tmp_path):
    import signal

    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env["LITELLM_LOCAL_MODEL_COST_MAP"] = "True"
    p = subprocess.Popen(
        [sys.executable, "-m", "roska.main", "scale=smoke", "progress=false"], cwd=tmp_path,
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    first = p.stdout.readline()  # printed before training starts
    run_dir = first.strip().rsplit(" -> ", 1)[1]
    import time

    time.sleep(6)  # in the middle of batch 0's jobs
    os.killpg(p.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err[-2000:]
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) <= 5 and "Traceback" not in err, err[-2000:]
    assert lines[-1].endswith(f"python -m roska.main resume={run_dir}")


@pytest.mark.parametrize("native, warned", [(False, True), (True, False), (None, False)])
def test_bfloat16_on_a_cpu_without_it_warns_at_start_up(monkeypatch, caplog, tmp_path, native,
                                                         warned):
    import roska.main as main_module
    from roska.config import Config, ConfigError

    cfg = Config()
    cfg.ppo.update_precision = "bfloat16"
    cfg.task.name = "no_such_task"  # run() stops right after its start-up checks
    monkeypatch.setattr(main_module, "native_bfloat16", lambda: native)
    with caplog.at_level("WARNING", logger="roska.main"), pytest.raises(ConfigError):
        main_module.run(cfg, tmp_path / "run")
    assert ("without bfloat16 instructions" in caplog.text) is warned
    assert not (tmp_path / "run").exists()
