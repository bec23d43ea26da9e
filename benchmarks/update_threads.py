"""PPO update time with 1 and 2 torch threads, on an idle machine and beside a busy process.

The update of ``benchmarks/ppo_throughput.py`` (humanoid, 4096 frames x 5 mini-epochs,
minibatch 512, nets [256, 128]) is timed in fresh child processes, each under one setting:

  threads      ``ppo.update_threads`` 1 or 2
  contention   none, or one other process spinning on a core for the whole measurement (what
               a second training run or any other job does on a 2-core machine)
  omp          the default OpenMP wait policy, or ``OMP_WAIT_POLICY=PASSIVE`` in the child's
               environment (threads sleep at a barrier instead of spinning)

An OpenMP team of 2 on a machine with one free core waits at every barrier for the thread
that lost its core; each small matmul of a minibatch has such barriers. Prints the median
update time of each setting, the ratios to 1 thread in the same condition, and a JSON line.
Usage: ``python benchmarks/update_threads.py [--repeats 5]``
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import subprocess
import sys
import time

CHILD = r"""
import json, statistics, sys, time, torch
from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import PPOTrainer
threads, repeats = int(sys.argv[1]), int(sys.argv[2])
cfg = PPOConfig(horizon=16, ppo_epochs=5, minibatch_size=512, actor_hidden=[256, 128],
                critic_hidden=[256, 128], lr_schedule="constant", update_threads=threads)
task = make_task("humanoid", num_envs=256, seed=0, nthread=1)
tr = PPOTrainer(task, builtin_reward("human", task), cfg, seed=0)
data = tr.collect()
tr.update(data.clone())
ts = []
for _ in range(repeats):
    d = data.clone()
    t = time.perf_counter()
    tr.update(d)
    ts.append(time.perf_counter() - t)
print(json.dumps({"median_s": statistics.median(ts), "min_s": min(ts)}))
"""


def _spin(stop: mp.Event) -> None:
    x = 0
    while not stop.is_set():
        for _ in range(10000):
            x += 1


def measure(threads: int, contention: bool, passive: bool, repeats: int, root: str) -> dict:
    env = dict(os.environ)
    if passive:
        env["OMP_WAIT_POLICY"] = "PASSIVE"
    stop = mp.Event()
    spinner = mp.Process(target=_spin, args=(stop,), daemon=True) if contention else None
    if spinner is not None:
        spinner.start()
        time.sleep(0.5)
    try:
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(threads), str(repeats)],
            cwd=root, env=env, capture_output=True, text=True, check=True, timeout=1200,
        )
    finally:
        if spinner is not None:
            stop.set()
            spinner.join()
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    res: dict[str, dict] = {}
    for contention in (False, True):
        for passive in (False, True):
            for threads in (1, 2):
                key = f"{threads}t_{'busy' if contention else 'idle'}_{'passive' if passive else 'default'}"
                res[key] = measure(threads, contention, passive, args.repeats, root)
                print(f"{key:24s} median {res[key]['median_s']:.3f} s", flush=True)
    ratios = {}
    for cond in ("idle", "busy"):
        for omp in ("default", "passive"):
            one, two = res[f"1t_{cond}_{omp}"], res[f"2t_{cond}_{omp}"]
            ratios[f"2t_over_1t_{cond}_{omp}"] = two["median_s"] / one["median_s"]
    print("ratios (2-thread time / 1-thread time): "
          + ", ".join(f"{k[11:]} {v:.2f}" for k, v in ratios.items()))
    print(json.dumps({"benchmark": "update_threads", "results": res, "ratios": ratios}))


if __name__ == "__main__":
    main()
