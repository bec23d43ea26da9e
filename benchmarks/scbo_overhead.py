"""SC-BO's own cost (GP fit + acquisition per proposal) against PPO training time on ant.

Runs SC-BO (J=12, the paper's initial points) over a synthetic objective that costs nothing, so
``overhead_s`` is the search's own time, and times PPO epochs on ant (``--num-envs`` copies x
horizon 32 frames per epoch, default 64 x 32 = 2048), in the same process.

Ratios printed: median overhead per proposal / one PPO epoch, and / one evaluation of T_BO
epochs (T_BO = 10 at scale=small, 200 at scale=paper). Usage:
``python benchmarks/scbo_overhead.py [--repeats 5] [--epochs 10] [--num-envs 64]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys

import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5, help="SC-BO runs (x6 proposals each)")
    p.add_argument("--epochs", type=int, default=10, help="PPO epochs timed")
    p.add_argument("--num-envs", type=int, default=64, help="copies per epoch (x horizon 32)")
    args = p.parse_args()
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
    from roska.config import PPOConfig
    from roska.envs import make_task
    from roska.evolution.search import SCBO, EvalResult
    from roska.reward.builtin import builtin_reward
    from roska.rl.trainer import PPOTrainer

    overhead = []
    for r in range(args.repeats):
        rng = np.random.default_rng(r)
        x_star = rng.uniform()

        def evaluate(alpha: float, rng=rng, x_star=x_star) -> EvalResult:
            return EvalResult(-((alpha - x_star) ** 2) + 0.05 * rng.normal(), 1, 1)

        overhead += SCBO(seed=r).run(evaluate).overhead_s
    task = make_task("ant", num_envs=args.num_envs, seed=0)
    tr = PPOTrainer(task, builtin_reward("human", task), PPOConfig(horizon=32), seed=0)
    tr.learn(1)
    epoch_s = [rec.wall_s for rec in tr.learn(args.epochs)]
    ov, ep = statistics.median(overhead), statistics.median(epoch_s)
    res = {
        "overhead_median_s": ov,
        "overhead_p90_s": float(np.percentile(overhead, 90)),
        "proposals": len(overhead),
        "ppo_epoch_median_s": ep,
        "ratio_per_epoch": ov / ep,
        "ratio_per_eval_small_T_BO_10": ov / (10 * ep),
        "ratio_per_eval_paper_T_BO_200": ov / (200 * ep),
    }
    print(f"SC-BO proposal (GP fit + acquisition): median {ov * 1e3:.0f} ms over {len(overhead)}")
    print(f"PPO epoch on ant ({args.num_envs * 32} frames + update): median {ep * 1e3:.0f} ms")
    for k in ("ratio_per_epoch", "ratio_per_eval_small_T_BO_10", "ratio_per_eval_paper_T_BO_200"):
        print(f"{k:34s} {res[k]:.2%}")
    print(json.dumps({"benchmark": "scbo_overhead", "results": res}))


if __name__ == "__main__":
    main()
