"""Configs, scripted designers and interrupted runs for the run-directory tests."""

import json
import os
import subprocess
import sys
from pathlib import Path

from doubles import KilledAfter, KilledInJob, KilledInSearch, ScriptedDesigner  # noqa: F401 - re-exported to the tests
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from roska.config import register_configs, to_dataclass

ROOT = Path(__file__).resolve().parents[2]
CONF = str(ROOT / "conf")
#: tiny runs: smoke scale, 3 SC-BO evaluations, no held-out evaluation unless asked, jobs in
#: this process when roska.main builds the executor
FAST = [
    "scale=smoke", "method.initial_points=[0.0,1.0]", "method.bo_evaluations=3",
    "ppo.update_threads=1", "progress=false", "eval.episodes=0", "executor.kind=inprocess",
]

GOOD = """Here is a reward.
```python
import torch
from typing import Dict, Tuple

def compute_reward(velocity: torch.Tensor, up_proj: torch.Tensor) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    forward = {w} * velocity[:, 0]
    upright = 0.1 * up_proj
    return forward + upright, {{"forward": forward, "upright": upright}}
```
"""
BAD = "I cannot write code today."


def compose_cfg(*overrides):
    """The composed DictConfig of ``overrides`` (as Hydra gives it to ``main``)."""
    register_configs()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def cfg_for(*overrides):
    return to_dataclass(compose_cfg(*overrides))


def write_config(run_dir, cfg):
    """``config.yaml`` as ``roska.main`` writes it."""
    Path(run_dir).mkdir(parents=True, exist_ok=True)
    (Path(run_dir) / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))



def comparable(summary, run_dir):
    """A summary's figures, its paths relative to ``run_dir`` (wall time, processes and their
    commits left out)."""
    data = summary.to_json()
    for key in ("wall_s", "run_wall_s", "processes", "commits"):
        data.pop(key)
    root = str(Path(run_dir).resolve())

    def rel(p):
        return os.path.relpath(p, root) if p else p

    data["best_reward"] = rel(data["best_reward"])
    data["best_checkpoint"] = rel(data["best_checkpoint"])
    for e in data["best_history"]:
        e["code"] = rel(e["code"])
    return data


def json_texts(run_dir):
    return {p: p.read_text() for p in Path(run_dir).rglob("*.json")}


def main_cmd(*overrides, cwd, env_drop=("_API_KEY",), timeout=600):
    """``python -m roska.main`` in a subprocess, without API keys."""
    env = {k: v for k, v in os.environ.items() if not k.endswith(env_drop)}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    return subprocess.run(
        [sys.executable, "-m", "roska.main", *overrides], cwd=cwd, env=env,
        capture_output=True, text=True, timeout=timeout,
    )


def stored_results(run_dir):
    return {p.parent.name: json.loads(p.read_text())
            for p in sorted(Path(run_dir, "jobs").glob("*/result.json"))}
