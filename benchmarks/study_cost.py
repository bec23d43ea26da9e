"""Core-hours of a study: seconds per training epoch, times each method's planned TTS epochs.

For each task (default ``ant humanoid``) and for two scales, ``paper`` (64 envs) and
``--scale`` (default ``small``), this builds the trainer a training job builds (the task's
``conf/ppo`` settings, the scale's env count, ``ppo.horizon`` steps per epoch, the built-in
``human`` reward) in this one process with 1 torch and 1 MuJoCo thread, trains ``--warmup``
epochs, then times ``--epochs`` more:

  wall_s     mean seconds per epoch, collection + update (the epoch records' collect_s +
             update_s, what a job's ``result.json`` records)
  cpu_s      this process's CPU seconds per epoch over the same epochs (what a core-hour
             counts, and the wall time of an uncontended core: the figure to trust on a
             loaded machine)

Then, from each method's planned TTS at that scale (:func:`roska.metrics.planned_tts`, the
epochs its schedule trains: ``summary.json``'s ``planned_tts_epochs``), the core-hours of one
run (one core per run: ``epochs x cpu_s / 3600``) and of the grid ``--tasks x --methods x
--seeds``. Not counted: start-up, reward checks and compiles, SC-BO fits, held-out evaluation
(``benchmarks/coevolution_overhead.py`` measures that overhead as a ratio).

Usage::

    python benchmarks/study_cost.py [--tasks ant humanoid] [--scale small] \
        [--methods sparse human eureka roska ...] [--seeds 3] [--epochs 24] [--warmup 3]

Prints a table per task and one JSON line.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
METHODS = ["sparse", "human", "eureka", "roska", "roska_frozen", "sparse_seq", "human_seq",
           "sparse_tts", "human_tts"]


def compose(*overrides: str):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    from roska.config import register_configs, to_dataclass

    register_configs()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return to_dataclass(hydra_compose(config_name="config", overrides=list(overrides)))


def epoch_cost(cfg, epochs: int, warmup: int, reward: str) -> dict:
    """Seconds per epoch of ``cfg``'s task/PPO/scale, trained as a job trains (one thread)."""
    from roska.envs import task_class
    from roska.reward.builtin import builtin_reward
    from roska.rl.trainer import PPOTrainer

    torch.set_num_threads(1)
    ppo = dataclasses.replace(cfg.ppo, update_threads=1)
    task = task_class(cfg.task.name, cfg.task.module)(
        num_envs=cfg.scale.num_envs, seed=0, nthread=1, **cfg.task.kwargs)
    trainer = PPOTrainer(task, builtin_reward(reward, task), ppo, seed=0)
    try:
        trainer.learn(warmup)
        c0, w0 = time.process_time(), time.perf_counter()
        recs = trainer.learn(epochs)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    finally:
        trainer.close()
    return {
        "num_envs": cfg.scale.num_envs,
        "frames_per_epoch": trainer.frames_per_epoch,
        "epochs_timed": len(recs),
        "wall_s": statistics.fmean(r.collect_s + r.update_s for r in recs),
        "collect_s": statistics.fmean(r.collect_s for r in recs),
        "update_s": statistics.fmean(r.update_s for r in recs),
        "outside_wall_s": wall / len(recs),
        "cpu_s": cpu / len(recs),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=["ant", "humanoid"])
    p.add_argument("--scale", default="small", help="the scale compared with paper")
    p.add_argument("--methods", nargs="+", default=METHODS)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--epochs", type=int, default=24, help="epochs timed, after the warm-up")
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--reward", default="human", help="built-in reward trained on")
    args = p.parse_args()
    from roska.metrics import planned_tts

    scales = ["paper"] + ([args.scale] if args.scale != "paper" else [])
    out: dict = {"tasks": {}, "grid": {}}
    for task in args.tasks:
        out["tasks"][task] = {}
        for scale in scales:
            cost = epoch_cost(compose(f"task={task}", f"scale={scale}"), args.epochs,
                              args.warmup, args.reward)
            runs = {}
            for m in args.methods:
                cfg = compose(f"task={task}", f"scale={scale}", f"method={m}")
                epochs = planned_tts(cfg.method, cfg.scale)
                runs[m] = {"tts_epochs": epochs,
                           "core_hours": epochs * cost["cpu_s"] / 3600,
                           "core_hours_wall": epochs * cost["wall_s"] / 3600}
            cost["runs"] = runs
            out["tasks"][task][scale] = cost
            print(f"{task} scale={scale}: {cost['num_envs']} envs x {cost['frames_per_epoch'] // cost['num_envs']} steps, "
                  f"{cost['wall_s']:.3f} s/epoch wall (collect {cost['collect_s']:.3f}, update "
                  f"{cost['update_s']:.3f}), {cost['cpu_s']:.3f} CPU s/epoch", file=sys.stderr)
            for m, r in runs.items():
                print(f"  {m:<14} {r['tts_epochs']:>7} epochs  {r['core_hours']:9.2f} core-h"
                      f"  ({r['core_hours_wall']:.2f} at the wall time)", file=sys.stderr)
    for scale in scales:
        per = {m: sum(out["tasks"][t][scale]["runs"][m]["core_hours"] for t in args.tasks)
               * args.seeds for m in args.methods}
        out["grid"][scale] = {"runs": len(args.tasks) * len(args.methods) * args.seeds,
                              "core_hours_by_method": per, "core_hours": sum(per.values())}
        print(f"grid scale={scale}: {len(args.tasks)} tasks x {len(args.methods)} methods x "
              f"{args.seeds} seeds = {out['grid'][scale]['core_hours']:.1f} core-hours",
              file=sys.stderr)
    out["settings"] = {"epochs": args.epochs, "warmup": args.warmup, "reward": args.reward,
                       "seeds": args.seeds, "methods": args.methods, "torch_threads": 1,
                       "mujoco_threads": 1, "cpu": platform.processor() or platform.machine(),
                       "cores": os.cpu_count(), "load_avg_1m": os.getloadavg()[0]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
