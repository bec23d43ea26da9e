"""End-to-end smoke runs of ``python -m roska.main`` (torchrl sota-CI style: tiny budgets)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(*overrides, cwd):
    env = dict(os.environ)
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    return subprocess.run(
        [sys.executable, "-m", "roska.main", *overrides],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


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
    ],
)
def test_bad_config_fails_at_start_up_naming_the_key(tmp_path, override, message):
    p = _run(override, "scale=smoke", f"hydra.run.dir={tmp_path}", cwd=ROOT)
    assert p.returncode != 0
    assert message in p.stderr + p.stdout
