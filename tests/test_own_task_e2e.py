"""End to end: the README's own-task example (examples/point_mass) through ``python -m roska.main``,
exactly as documented, at scale=smoke with the embedded designer."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e


ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_point_mass_example_runs(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    run_dir = tmp_path / "run"
    p = subprocess.run(
        [sys.executable, "-m", "roska.main",
         f"hydra.searchpath=[file://{ROOT}/examples/point_mass/conf]", "task=point_mass",
         "scale=smoke", "progress=false", f"hydra.run.dir={run_dir}"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert "point_mass roska scale=smoke" in p.stdout and "MTS = " in p.stdout
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["task"] == "point_mass" and summary["batches"] == 2
    assert -3.0 < summary["mts"] <= 0.0  # minus the distance to the target
    reward = (run_dir / "best" / "reward.py").read_text()
    assert '"family": "generic"' in reward and "position" in reward
    cfg = (run_dir / "config.yaml").read_text()
    assert "module: examples.point_mass.task" in cfg
