"""A whole run fed hostile rewards through ``llm=files`` finishes, and resuming it changes nothing.

The directory ``rewards/`` holds one good reward and two that pass every check before training
and turn bad in it: one slows down with the episode's age (over ``reward.max_step_ms``), one
allocates 8 GiB once episodes are 30 steps old (over the worker's 4 GB memory ceiling).
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e


REWARDS = Path(__file__).parent / "rewards"


def _main(*args, cwd):
    cmd = [sys.executable, "-m", "roska.main", *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=900)


def _candidates(run):
    return {c["name"]: c for c in json.loads((run / "candidates.json").read_text())["candidates"]}


def test_hostile_rewards_fail_alone_and_resume_changes_nothing(tmp_path):
    root = Path(__file__).resolve().parents[2]
    run = tmp_path / "run"
    args = [
        "task=ant", "method=eureka", "scale=smoke", "scale.samples=3", "llm=files",
        f"llm.path={REWARDS}", "executor.memory_gb=4", f"hydra.run.dir={run}", "progress=false",
    ]
    p = _main(*args, cwd=root)
    assert p.returncode == 0, p.stderr[-3000:]
    cands = _candidates(run)
    by_file = {}
    for c in cands.values():
        code = (run / c["code_path"]).read_text()
        kind = "slow" if "range(n * n" in code else "hog" if "2147483648" in code else "good"
        by_file.setdefault(kind, []).append(c)
    assert all(c["status"] == "ok" for c in by_file["good"])
    assert all(c["status"] == "train_failed" for c in by_file["slow"] + by_file["hog"])
    assert all("ms per step" in c["error"] and "reward.max_step_ms" in c["error"] for c in by_file["slow"])
    assert all("can't allocate memory" in c["error"] and "memory ceiling" in c["error"] for c in by_file["hog"])
    summary = json.loads((run / "summary.json").read_text())
    best = json.loads((run / "best" / "best.json").read_text())["reward"]["name"]
    assert best in {c["name"] for c in by_file["good"]}
    # resuming a finished run changes nothing
    p = _main(f"resume={run}", cwd=root)
    assert p.returncode == 0, p.stderr[-3000:]
    again = json.loads((run / "summary.json").read_text())
    for k in ("mts", "tts_epochs", "best_reward", "eval_score", "failed_candidates"):
        assert again[k] == summary[k], k
