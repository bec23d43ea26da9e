"""End-to-end smoke runs of ``python -m roska.main`` (torchrl sota-CI style: tiny budgets)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(*overrides, cwd):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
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
    assert (tmp_path / "best" / "reward.py").exists()
    # resume on a finished run loads everything and reports the same result
    q = _run(f"resume={tmp_path}", "progress=false", f"hydra.run.dir={tmp_path}/again", cwd=ROOT)
    assert q.returncode == 0, q.stderr[-3000:]
    assert json.loads((tmp_path / "summary.json").read_text())["mts"] == summary["mts"]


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
    assert summary["task"] == task and summary["method"] == method
    assert summary["epochs"] == 4 and summary["frames"] == 4 * 16 * 32
    lines = (run_dir / "records.jsonl").read_text().splitlines()
    assert len(lines) == 4
    assert summary["mts"] == pytest.approx(max(json.loads(x)["task_score"] for x in lines))
    assert (run_dir / "policy.pt").exists() and (run_dir / "config.yaml").exists()
    assert (run_dir / "logs" / "scalars" / "task_score.csv").exists()


def test_multirun_sweeps_seeds(tmp_path):
    p = _run(
        "-m", "task=ant", "method=human", "scale=smoke", "progress=false", "seed=0,1",
        "scale.epochs_eureka=1", f"hydra.sweep.dir={tmp_path}", cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    summaries = sorted(tmp_path.glob("*/summary.json"))
    assert len(summaries) == 2
    assert sorted(json.loads(s.read_text())["seed"] for s in summaries) == [0, 1]


@pytest.mark.parametrize(
    "override, message",
    [
        ("ppo.lrr=1", "Key 'lrr' not in 'PPOConfig'"),
        ("scale.num_envs=0", "scale.num_envs: must be >= 1"),
        ("ppo.gamma=2.0", "ppo.gamma: must be in (0, 1]"),
        ("method.name=foo", "method.name: must be one of"),
        ("llm=openai", "OPENAI_API_KEY"),
        ("task.name=antt", "unknown task 'antt'"),
        ("method.alpha=1.5", "method.alpha: must be in [0, 1]"),
    ],
)
def test_bad_config_fails_at_start_up_naming_the_key(tmp_path, override, message):
    p = _run(override, "scale=smoke", "method=eureka", f"hydra.run.dir={tmp_path}", cwd=ROOT)
    assert p.returncode != 0
    assert message in p.stderr + p.stdout
