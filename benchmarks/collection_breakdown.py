"""Where an epoch's collection goes, part by part, in the configuration that trains.

``train_config_throughput.py`` compares collection with physics; this script says what the rest
is, and so how far each part could take ``collect_vs_physics`` if it cost nothing. It builds the
trainer a job builds (that script's ``compose`` and ``job_trainer``: ``scale=small``, the task's
PPO settings, one MuJoCo and one torch thread, the human reward), trains epoch by epoch
(``trainer.learn(1)``: the collection, then the update, whose memory traffic the next
collection pays for as in training) and times, inside each collection, every call of

  physics        ``mujoco.batch.Batch.step`` (the env step's substeps) and ``Batch.forward``
                 (a reset copy's kinematics)
  observation    the task's ``_compute`` (observation and reward-input fields, after every
                 step and reset)
  resets         ``BatchedTask.reset`` without the two above (reset noise, goal poses)
  policy         ``GaussianActor.sample`` (the network's forward pass, the draw, its log-prob)
  obs_stats      ``RunningObsNorm.observe`` / ``normalize`` (statistics and normalisation)
  reward         ``RewardTransform.step_inputs`` (the copies kept per step) and ``rewards_of``
                 (the epoch's one reward call)
  rest           what the epoch took besides (the env step's own bookkeeping: actions,
                 stability checks, scores, terminations; the collector's carry and stacking)

Each part's time is exclusive (a reset's physics and observation count under physics and
observation, not resets). After each epoch it times the physics limit as
``train_config_throughput.py`` defines it (its ``Physics``: ``mujoco.rollout`` of the same
model, copies and env steps from reset states under random controls, fallen copies restarted).
Per task it prints milliseconds per env step of all ``N`` copies (medians over ``--epochs``
epochs after ``--warmup``), each part's share, ``collect_vs_physics`` (limit / collection, as
in that script), ``own_physics_vs_limit`` (the training's own physics, the policy's states and
actions, over the limit's random ones: the same call costs the same for the same work, so this
is the states' cost) and, per part, the ratio collection would reach without it
(``without[part]`` = limit / (collection - part)), and without observation, policy and
statistics together (``kernel``: the most a compiled kernel of a task's step could take over).
The timers add ~1 us per call.

Usage::

    python benchmarks/collection_breakdown.py [--tasks ant humanoid ...] [--scale small]
        [--epochs 8] [--warmup 2] [--override KEY=VALUE ...]

Prints a table, then one JSON line ``{"results": {"<task>": {"ms_per_step": {...},
"collect_vs_physics": ..., "without": {...}}}, ...}``.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

from train_config_throughput import TASKS, Physics, compose, job_trainer, rounded

PARTS = ("physics", "observation", "resets", "policy", "obs_stats", "reward", "rest")
#: the parts a compiled per-step kernel of the task would take over, together
KERNEL = ("observation", "policy", "obs_stats")


class Timers:
    """Exclusive wall time per part: a timed call inside another counts only under its own."""

    def __init__(self) -> None:
        self.total = dict.fromkeys(PARTS, 0.0)
        self._stack: list[list[float]] = []  # [start, time of timed calls inside]

    def wrap(self, part: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            frame = [time.perf_counter(), 0.0]
            self._stack.append(frame)
            try:
                return fn(*args, **kwargs)
            finally:
                self._stack.pop()
                inclusive = time.perf_counter() - frame[0]
                self.total[part] += inclusive - frame[1]
                if self._stack:
                    self._stack[-1][1] += inclusive

        return timed

    def reset(self) -> None:
        self.total = dict.fromkeys(PARTS, 0.0)


def instrument(trainer: Any, timers: Timers) -> None:
    """Replace the collector's parts by timed wrappers of themselves (instance attributes)."""
    col = trainer.collector
    task = col._base.task
    batch = task.batch
    batch.step = timers.wrap("physics", batch.step)
    batch.forward = timers.wrap("physics", batch.forward)
    task._compute = timers.wrap("observation", task._compute)
    task.reset = timers.wrap("resets", task.reset)
    col.actor.sample = timers.wrap("policy", col.actor.sample)
    if col._norm is not None:
        col._norm.observe = timers.wrap("obs_stats", col._norm.observe)
        col._norm.normalize = timers.wrap("obs_stats", col._norm.normalize)
    col._reward.step_inputs = timers.wrap("reward", col._reward.step_inputs)
    col._reward.rewards_of = timers.wrap("reward", col._reward.rewards_of)


def bench_task(name: str, args: argparse.Namespace) -> dict[str, Any]:
    cfg = compose(name, args.scale, args.override)
    trainer = job_trainer(cfg, 1, "human", args.seed)
    col = trainer.collector
    steps = col.horizon
    limit = Physics(col._base.task, steps, 1, args.seed)
    timers = Timers()
    instrument(trainer, timers)
    rounds: list[dict[str, float]] = []
    for i in range(args.warmup + args.epochs):
        timers.reset()
        wall = trainer.learn(1)[0].collect_s  # collection, then the update (as training runs)
        parts = dict(timers.total)
        parts["rest"] = wall - sum(v for k, v in parts.items() if k != "rest")
        parts["collection"] = wall
        parts["limit"] = limit.epoch()  # interleaved: a busy machine slows both alike
        if i >= args.warmup:
            rounds.append({k: v / steps * 1e3 for k, v in parts.items()})
    limit.close()
    trainer.close()
    ms = {k: statistics.median(r[k] for r in rounds) for k in (*PARTS, "collection", "limit")}
    # each ratio is the median of the epochs' own ratios
    without = {
        k: statistics.median(r["limit"] / (r["collection"] - r[k]) for r in rounds)
        for k in PARTS
        if k != "physics"
    }
    without["kernel"] = statistics.median(
        r["limit"] / (r["collection"] - sum(r[k] for k in KERNEL)) for r in rounds
    )
    return {
        "num_envs": col.num_envs,
        "horizon": steps,
        "ms_per_step": ms,
        "collect_vs_physics": statistics.median(r["limit"] / r["collection"] for r in rounds),
        "own_physics_vs_limit": statistics.median(r["physics"] / r["limit"] for r in rounds),
        "without": without,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tasks", nargs="+", default=TASKS, choices=TASKS)
    p.add_argument("--scale", default="small")
    p.add_argument("--epochs", type=int, default=8)
    p.add_argument("--warmup", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--override", action="append", default=[])
    args = p.parse_args()

    import torch

    torch.set_num_threads(1)  # what every roska process does at start-up
    results = {t: bench_task(t, args) for t in args.tasks}
    print(f"ms per env step of all copies (share of collection); scale={args.scale}")
    print(f"{'task':24s} {'collect':>8s} {'limit':>6s} " + " ".join(f"{k:>11s}" for k in PARTS))
    for t, r in results.items():
        ms = r["ms_per_step"]
        cells = " ".join(f"{ms[k]:5.2f} ({ms[k] / ms['collection']:3.0%})" for k in PARTS)
        print(f"{t:24s} {ms['collection']:8.2f} {ms['limit']:6.2f} {cells}")
    print()
    cols = [k for k in PARTS if k != "physics"] + ["kernel"]
    print("limit / collection as is and without each part; own = the training's physics / limit")
    print(f"{'task':24s} {'own':>5s} {'as is':>6s} " + " ".join(f"{k:>11s}" for k in cols))
    for t, r in results.items():
        w = r["without"]
        print(
            f"{t:24s} {r['own_physics_vs_limit']:5.2f} {r['collect_vs_physics']:6.2f} "
            + " ".join(f"{w[k]:11.2f}" for k in cols)
        )

    print(
        json.dumps(
            {
                "results": rounded(results),
                "scale": args.scale,
                "epochs": args.epochs,
                "cpu": platform.processor() or platform.machine(),
            }
        )
    )


if __name__ == "__main__":
    main()
