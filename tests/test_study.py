"""The CPU study (``+study=cpu``): its grid and budgets, publishing, skipping and resuming."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from doubles import gone_within
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from roska.config import ConfigError, to_dataclass
from roska.main import run
from roska.metrics import planned_tts
from roska.publish import EPOCH_KEYS, publish, published_summary
from roska.records import RecordError, Summary
from roska.rundir import RunDirError

ROOT = Path(__file__).resolve().parents[1]
METHODS = ["sparse", "human", "eureka", "roska", "roska_frozen", "sparse_seq", "human_seq",
           "sparse_tts", "human_tts"]


def _compose(*overrides, hydra=False):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name="config", overrides=["+study=cpu", *overrides],
                       return_hydra_config=hydra)


def _study(*overrides, cwd, timeout=600):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    return subprocess.run(
        [sys.executable, "-m", "roska.main", "+study=cpu", *overrides],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout,
    )


def test_the_study_grid_is_two_tasks_by_nine_methods_by_three_seeds_on_joblib():
    cfg = _compose(hydra=True)
    params = cfg.hydra.sweeper.params
    assert params.task.split(",") == ["ant", "humanoid"]
    assert params.method.split(",") == METHODS
    assert params.seed.split(",") == ["0", "1", "2"]
    assert cfg.hydra.mode.name == "MULTIRUN"
    # one job per core: joblib's n_jobs=-1 (2 jobs of 1 thread on the 2-core machine)
    assert cfg.hydra.launcher.n_jobs == -1 and "joblib" in cfg.hydra.launcher._target_.lower()
    assert (cfg.mujoco_threads, cfg.torch_threads, cfg.resume) == (1, 1, "auto")
    assert cfg.results_dir == "results/cpu"
    # every method row of the grid exists and validates with the study's scale
    for m in METHODS:
        to_dataclass(_compose(f"method={m}", "task=humanoid"))


@pytest.mark.parametrize("overrides, name", [
    (["method=roska", "seed=2"], "ant_roska_seed2"),
    (["method=sparse_tts", "task=humanoid"], "humanoid_sparse_tts_seed0"),
    (["method=roska_fixed", "method.alpha=1"], "ant_roska_fixed_alpha1_seed0"),
    (["method=roska_fixed", "method.alpha=0.5"], "ant_roska_fixed_alpha0.5_seed0"),
    (["method=roska_fixed", "method.alpha=0"], "ant_roska_fixed_alpha0_seed0"),
])
def test_each_run_of_the_study_has_its_own_directory(overrides, name):
    # Table 2's rows share a method name: their alpha tells their directories apart
    cfg = _compose("task=ant", "seed=0", *overrides, hydra=True)
    assert cfg.hydra.sweep.subdir == name


@pytest.mark.parametrize("task, t_eureka", [("ant", 300), ("humanoid", 150)])
def test_each_task_gets_its_budget_with_the_papers_ratios_between_phases(task, t_eureka):
    cfg = to_dataclass(_compose(f"task={task}"))
    s = cfg.scale
    assert (s.name, s.epochs_eureka, s.rounds, s.samples) == ("cpu", t_eureka, 5, 6)
    # the paper's T_eureka 3000 : T_init 500 : T_best 2500 : T_BO 200 : T_post 300 : T_U 500
    assert [s.epochs_init, s.epochs_best, s.epochs_bo, s.epochs_post, s.epochs_uniform] == [
        t_eureka * r // 3000 for r in (500, 2500, 200, 300, 500)]
    paper = to_dataclass(_compose(f"task={task}", "scale=paper"))
    for row in ("eureka", "roska", "roska_tts056"):
        ours = to_dataclass(_compose(f"task={task}", f"method={row}"))
        theirs = to_dataclass(_compose(f"task={task}", f"method={row}", "scale=paper"))
        assert planned_tts(ours.method, ours.scale) * 3000 == (
            planned_tts(theirs.method, paper.scale) * t_eureka)


def _smoke_run(tmp_path, run_dir, method="human"):
    """A finished smoke run in ``run_dir``."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        dcfg = compose(config_name="config", overrides=[
            "task=ant", f"method={method}", "scale=smoke", "eval.episodes=2", "progress=false",
            "executor.kind=inprocess"])
    cfg = to_dataclass(dcfg)
    return cfg, run(cfg, run_dir)


def test_publish_copies_the_small_records_and_trims_the_epoch_records(tmp_path):
    run_dir = tmp_path / "runs" / "ant_human_seed0"
    cfg, summary = _smoke_run(tmp_path, run_dir)
    assert list(run_dir.rglob("*.pt")), "the run wrote checkpoints"
    dest = publish(run_dir, tmp_path / "results" / run_dir.name)
    names = {p.relative_to(dest).as_posix() for p in dest.rglob("*") if p.is_file()}
    assert {"config.yaml", "summary.json", "rounds.json", "best/best.json",
            "best/eval.json", "jobs/b00_human/result.json"} <= names
    assert "candidates.json" not in names  # rounds.json holds the same candidates
    assert not [n for n in names if n.endswith((".pt", ".ts", ".csv", ".log"))], names
    result = json.loads((dest / "jobs/b00_human/result.json").read_text())
    full = json.loads((run_dir / "jobs/b00_human/result.json").read_text())
    assert len(result["records"]) == len(full["records"]) == 4  # smoke: T_eureka = 4
    assert all(set(r) == set(EPOCH_KEYS) for r in result["records"])
    assert [r["task_score"] for r in result["records"]] == [
        r["task_score"] for r in full["records"]]
    assert Summary.load(dest / "summary.json").mts == summary.mts
    # the published run is recognised as this config's, and another config's is refused
    assert published_summary(dest, cfg).mts == summary.mts
    other = to_dataclass(OmegaConf.merge(OmegaConf.structured(cfg), {"seed": 5}))
    with pytest.raises(RunDirError, match=r"seed \(0 -> 5\)"):
        published_summary(dest, other)
    # publishing again replaces the folder whole, leaving nothing beside it
    (dest / "stray.txt").write_text("x")
    publish(run_dir, dest)
    assert not (dest / "stray.txt").exists()
    assert sorted(p.name for p in dest.parent.iterdir()) == [run_dir.name]
    (dest / "summary.json").write_text("{not json")
    with pytest.raises(RecordError, match="delete"):
        published_summary(dest, cfg)


def test_an_unfinished_run_is_not_published(tmp_path):
    (tmp_path / "run").mkdir()
    with pytest.raises(RecordError, match="no finished run"):
        publish(tmp_path / "run", tmp_path / "out")


@pytest.mark.e2e
def test_the_study_command_publishes_skips_what_is_present_and_resumes(tmp_path):
    """One sweep of two smoke runs, then the same command again."""
    common = ["scale=smoke", "task=ant", "method=sparse,human_seq", "seed=0",
              "eval.episodes=2", f"hydra.sweep.dir={tmp_path / 'runs'}",
              f"results_dir={tmp_path / 'results'}"]
    p = _study(*common, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    results = tmp_path / "results"
    assert sorted(d.name for d in results.iterdir()) == ["ant_human_seq_seed0", "ant_sparse_seed0"]
    s = Summary.load(results / "ant_human_seq_seed0" / "summary.json")
    assert s.tts_epochs == 8  # human_seq at scale=smoke: ROSKA's sequential epochs 2+2+1+1+2
    mts = {d.name: Summary.load(d / "summary.json").mts for d in results.iterdir()}

    # the same command again: one run's records are present (skipped, its directory untouched);
    # the other's were removed from results/ and its run was interrupted before its summary
    # (continued in its own directory and published again, same MTS)
    kept = tmp_path / "runs" / "ant_human_seq_seed0" / "summary.json"
    stamp = kept.stat().st_mtime_ns
    shutil.rmtree(results / "ant_sparse_seed0")
    (tmp_path / "runs" / "ant_sparse_seed0" / "summary.json").unlink()
    p = _study(*common, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    out = p.stdout + p.stderr
    assert out.count("holds this run's finished records: skipped") == 1, out[-2000:]
    assert kept.stat().st_mtime_ns == stamp
    assert {d.name: Summary.load(d / "summary.json").mts for d in results.iterdir()} == mts


@pytest.mark.e2e
def test_a_sweeps_job_outside_the_design_is_skipped_and_writes_nothing(tmp_path):
    p = _study("scale=smoke", "task=ant", "method=sparse,human", "seed=0,1", "eval.episodes=2",
               "+design.ant_sparse=1", f"hydra.sweep.dir={tmp_path / 'runs'}",
               f"results_dir={tmp_path / 'results'}", cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    out = p.stdout + p.stderr
    assert "ant_human is not in the study's design: skipped" in out
    assert "ant_sparse has seeds 0-0 in the study's design, not 1: skipped" in out
    assert [d.name for d in (tmp_path / "results").iterdir()] == ["ant_sparse_seed0"]
    assert sorted(d.name for d in (tmp_path / "runs").iterdir()) == [
        "ant_sparse_seed0", "multirun.yaml"]


@pytest.mark.e2e
def test_a_run_directory_of_another_config_is_refused_by_resume_auto(tmp_path):
    run_dir = tmp_path / "run"
    cfg, _ = _smoke_run(tmp_path, run_dir)
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        other = to_dataclass(compose(config_name="config", overrides=[
            "task=ant", "method=human", "scale=smoke", "seed=3"]))
    from roska.rundir import holds_run_of

    assert holds_run_of(run_dir, cfg) is True
    assert holds_run_of(tmp_path / "empty", cfg) is False
    with pytest.raises(RunDirError, match=r"seed \(0 -> 3\)"):
        holds_run_of(run_dir, other)


@pytest.mark.e2e
def test_one_failing_job_of_a_joblib_sweep_leaves_the_others_running(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "roska.main", "-m", "hydra/launcher=joblib",
         "hydra.launcher.n_jobs=2", "task=ant", "method=sparse", "scale=smoke", "seed=-1,0",
         "eval.episodes=0", "progress=false", f"hydra.sweep.dir={tmp_path}"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600,
        env={k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")},
    )
    assert p.returncode != 0
    assert "seed: must be in [0, 2**31), got -1" in p.stderr
    done = list(tmp_path.glob("*seed0*/summary.json"))
    assert len(done) == 1 and Summary.load(done[0]).status == "finished"


@pytest.mark.process
def test_a_sweeps_job_stops_with_the_sweeps_process(tmp_path):
    """SIGTERM to the Hydra process alone (a ``kill``, a scheduler's) stops the joblib worker
    training its job; before, the worker trained on, holding the run's lock."""
    import signal
    import time

    run_dir = tmp_path / "runs" / "ant_human_seed0"
    cmd = [sys.executable, "-m", "roska.main", "+study=cpu", "hydra.launcher.n_jobs=2",
           "task=ant", "method=human", "seed=0", "scale=small", f"hydra.sweep.dir={run_dir.parent}",
           f"results_dir={tmp_path / 'results'}"]
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    sweep = subprocess.Popen(cmd, cwd=tmp_path, env=env, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 180  # imports and the worker's start on a loaded machine
        worker = None
        while worker is None:
            assert sweep.poll() is None, "the sweep ended before its job started"
            assert time.monotonic() < deadline, "the job never took its run's lock"
            time.sleep(0.5)
            try:
                worker = json.loads((run_dir / ".lock").read_text())["pid"]
            except (OSError, ValueError, KeyError):
                worker = None
        assert worker != sweep.pid  # the job trains in a worker of the launcher
        time.sleep(2)  # into its training
        sweep.send_signal(signal.SIGTERM)
        sweep.wait(timeout=60)
        assert gone_within(worker, 30), "the job's worker outlived the sweep's process"
        assert not (run_dir / "summary.json").exists()  # stopped, not finished
    finally:
        try:
            os.killpg(sweep.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def test_resume_must_not_be_empty():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        dcfg = compose(config_name="config", overrides=["resume=''"])
    with pytest.raises(ConfigError, match="resume"):
        to_dataclass(dcfg)


def test_the_study_yaml_names_only_rows_and_scales_that_exist():
    study = yaml.safe_load((ROOT / "conf/study/cpu.yaml").read_text())
    for task in study["hydra"]["sweeper"]["params"]["task"].split(","):
        assert (ROOT / "conf/scale" / f"cpu_{task}.yaml").exists()
        assert (ROOT / "conf/ppo" / f"{task}.yaml").exists()


def test_the_study_runs_on_another_launcher_by_naming_it():
    cfg = _compose("hydra/launcher=submitit_local", hydra=True)
    assert "submitit" in cfg.hydra.launcher._target_.lower()
    assert cfg.hydra.sweeper.params.method.split(",") == METHODS


@pytest.mark.e2e
def test_the_study_pages_results_section_says_what_results_cpu_holds():
    """The committed records and the study page's generated section agree (regenerate with
    ``python -m roska.report results/cpu --out docs/results/cpu/figures --readme
    docs/study.md``)."""
    p = subprocess.run(
        [sys.executable, "-m", "roska.report", "results/cpu", "--out", "docs/results/cpu/figures",
         "--check", "docs/study.md"],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, (p.stdout + p.stderr)[-4000:]


def test_the_study_pages_section_says_what_the_numbers_can_bear():
    """The generated section (checked against the records by the test above) has the final
    window in Table 1, Holm-adjusted verdicts with the primary endpoint named, ant's HNS
    refused and the alphas chosen per batch."""
    page = (ROOT / "docs" / "study.md").read_text()
    section = page[page.index("<!-- roska.report results: begin -->"):
                   page.index("<!-- roska.report results: end -->")]
    t1 = section[section.index("#### Table 1"):section.index("#### Paired")]
    assert "| method | ant MTS | ant final window | ant held-out evaluation |" in t1
    # ROSKA's final windows on ant: 1.07, 0.51, 1.03 (its last 10 % of epochs), mean 0.87
    assert "| roska | 1.93 ± 0.84 (n=3) | 0.87 ± 0.78 (n=3) | 0.89 ± 0.56 (n=3) |" in t1
    paired = section[section.index("#### Paired"):section.index("#### Table 2")]
    assert "Holm's step-down over this table's 18 comparisons" in paired
    assert "The **primary endpoint** is the held-out test of the kept policy" in paired
    assert "held-out evaluation p (Holm)" in paired
    # humanoid ROSKA − Eureka held-out: p 0.020 unadjusted, not resolved after Holm
    assert ("| humanoid | roska − eureka | +0.45 ± 0.81 (n=3) | 0.139 | 1.000 | no difference "
            "resolved | +0.32 ± 0.20 (n=3) | 0.020 | 0.315 | no difference resolved |") in paired
    hns = section[section.index("#### HNS"):section.index("#### Cost")]
    assert "| roska | undefined | 0.96 |" in hns
    assert ("ant (scale=cpu): HNS undefined: human − sparse MTS, paired by seed, is "
            "0.00 ± 0.41 (n=3)") in hns
    assert "#### Alphas chosen per batch" in section
