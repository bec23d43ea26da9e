"""What a job checkpoint costs, against the epoch it follows.

Builds the study's trainer for a task (its PPO settings from ``conf/ppo/<task>.yaml``, 32
copies, the human reward), trains a few epochs, then times what a job's checkpoint does every
``executor.checkpoint_s`` (300 s by default): ``PPOTrainer.resume_state()`` and ``torch.save``
of it, plus the file's size, and, for the reverse, a fresh trainer's ``load_resume_state``.

  epoch_s        mean wall time of the timed epochs (collection + update)
  checkpoint_s   mean time to build and write one checkpoint
  ratio          checkpoint_s / epoch_s (one checkpoint in 300 s costs ratio x epoch_s / 300 s
                 of the job's time)

Usage::

    python benchmarks/checkpoint_cost.py [--task humanoid] [--epochs 5] [--repeats 5]

Prints a table and one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import torch
from omegaconf import OmegaConf

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import PPOTrainer
from roska.torch_state import torch_threads

ROOT = Path(__file__).resolve().parents[1]


def ppo_config(task: str) -> PPOConfig:
    """The task's PPO settings as the study runs them (``conf/ppo/<task>.yaml``)."""
    raw = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "ppo" / f"{task}.yaml"))
    known = set(PPOConfig.__dataclass_fields__)
    return PPOConfig(**{k: v for k, v in raw.items() if k in known})


def build(task_name: str, cfg: PPOConfig, seed: int) -> PPOTrainer:
    task = make_task(task_name, num_envs=32, seed=seed, nthread=1)
    return PPOTrainer(task, builtin_reward("human", task), cfg, seed=seed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="humanoid")
    ap.add_argument("--epochs", type=int, default=5, help="epochs timed (after 2 of warm-up)")
    ap.add_argument("--repeats", type=int, default=5, help="checkpoints timed")
    args = ap.parse_args()
    cfg = ppo_config(args.task)
    with torch_threads(1), tempfile.TemporaryDirectory() as tmp:
        tr = build(args.task, cfg, 0)
        tr.learn(2)
        epoch_s = statistics.mean(r.wall_s for r in tr.learn(args.epochs))
        path = os.path.join(tmp, "checkpoint.pt")
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            torch.save(tr.resume_state(), path)
            times.append(time.perf_counter() - t0)
        size = os.path.getsize(path)
        other = build(args.task, cfg, 1)
        t0 = time.perf_counter()
        other.load_resume_state(torch.load(path, weights_only=False))
        load_s = time.perf_counter() - t0
    ckpt_s = statistics.mean(times)
    print(f"task {args.task}: {tr.frames_per_epoch} frames per epoch, PPO {cfg.actor_hidden}")
    print(f"{'epoch_s':>14} {'checkpoint_s':>14} {'load_s':>10} {'size_MB':>10} {'ratio':>8}")
    print(f"{epoch_s:14.3f} {ckpt_s:14.4f} {load_s:10.4f} {size / 2**20:10.2f} {ckpt_s / epoch_s:8.4f}")
    print(json.dumps({"task": args.task, "epoch_s": epoch_s, "checkpoint_s": ckpt_s,
                      "load_s": load_s, "size_bytes": size,
                      "ratios": {"checkpoint_vs_epoch": ckpt_s / epoch_s}}))


if __name__ == "__main__":
    main()
