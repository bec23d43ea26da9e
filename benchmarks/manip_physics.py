"""Physics limit of the manipulation tasks: bare ``mujoco.rollout`` env steps/s of each task's model.

For the throughput table (``benchmarks/env_throughput.py``): :func:`physics_limit` runs N bare
copies of a task's own ``MjModel`` (with the sensors and mocap goal roska adds) at the task's
frame skip, from the task's reset states, under random controls uniform over the control range
(one per env step, held for its substeps), with ``mujoco.rollout`` on 1 and 2 threads, plus a bare ``mj_step`` Python loop on one core. No
observations, rewards or resets: the ceiling roska's batched task can approach.

Usage::

    python benchmarks/manip_physics.py [--tasks shadow_hand ...] [--num-envs 64] [--seconds 4]
        [--with-roska]

Prints one JSON line per task. ``--with-roska`` adds roska's batched task (2 threads; random
actions, resets of finished copies) and its ratio to the 2-thread rollout.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import mujoco
import numpy as np
from mujoco import rollout

MANIPULATION = ["shadow_hand", "shadow_hand_upside_down", "allegro_hand", "franka_cabinet"]


def timed(fn: Callable[[], int], seconds: float) -> float:
    """Call ``fn`` (returns env steps done) until ``seconds`` pass; steps per second."""
    fn()  # warm-up
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        steps += fn()
    return steps / (time.perf_counter() - t0)


def physics_limit(task_name: str, num_envs: int = 64, seconds: float = 4.0) -> dict:
    """Bare physics env steps/s of ``task_name``'s model at its frame skip.

    Args:
        task_name: a registered roska task (any, not only the manipulation ones).
        num_envs: copies simulated per rollout call.
        seconds: measuring time per figure (after one warm-up call).

    Returns:
        ``{"task", "num_envs", "frame_skip", "substep_s", "rollout_1t", "rollout_2t",
        "mj_step_loop_1core"}``: the last three in env steps per second, all copies counted.
    """
    from roska.envs import make_task

    task = make_task(task_name, num_envs=num_envs, seed=0, nthread=1)
    model, fs, n = task.model, task.frame_skip, num_envs
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    size = mujoco.mj_stateSize(model, spec)
    init = np.zeros((n, size))
    for i in range(n):  # every copy from its own reset state (cube in hand, drawer closed)
        mujoco.mj_getState(model, task.get_data(i), init[i], spec)
    task.close()
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    chunk = 10  # env steps per call
    # one random control per env step, held for its frame_skip substeps (as an action is)
    ctrl = np.repeat(rng.uniform(lo, hi, size=(n, chunk, model.nu)), fs, axis=1)
    out: dict = {"task": task_name, "num_envs": n, "frame_skip": fs, "substep_s": model.opt.timestep}
    for nthread in (1, 2):
        datas = [mujoco.MjData(model) for _ in range(nthread)]
        with rollout.Rollout(nthread=nthread) as r:
            state = {"s": init.copy(), "calls": 0}

            def run(r=r, datas=datas, state=state) -> int:
                st, _ = r.rollout(model, datas, state["s"], ctrl)
                state["calls"] += 1
                # restart from the reset states now and then, so cubes do not stay on the floor
                state["s"] = init.copy() if state["calls"] % 20 == 0 else st[:, -1, :].copy()
                return n * chunk

            out[f"rollout_{nthread}t"] = timed(run, seconds)
    d = mujoco.MjData(model)
    mujoco.mj_setState(model, d, init[0], spec)
    u = rng.uniform(lo, hi, size=(1000, model.nu))

    def loop() -> int:
        for i in range(chunk):
            d.ctrl[:] = u[i % 1000]
            for _ in range(fs):
                mujoco.mj_step(model, d)
        return chunk

    out["mj_step_loop_1core"] = timed(loop, seconds)
    return out


def roska_batched(task_name: str, num_envs: int = 64, seconds: float = 4.0) -> float:
    """Env steps/s of roska's batched task (2 threads, random actions, resets of finished copies)."""
    import torch

    from roska.envs import make_task

    torch.set_num_threads(1)
    task = make_task(task_name, num_envs=num_envs, seed=0, nthread=2)
    g = torch.Generator().manual_seed(0)

    def core() -> int:
        for _ in range(10):
            o = task.step(torch.rand(num_envs, task.action_dim, generator=g) * 2 - 1)
            done = o.terminated | o.truncated
            if done.any():
                task.reset(done)
        return 10 * num_envs

    return timed(core, seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=MANIPULATION)
    parser.add_argument("--num-envs", type=int, default=64)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--with-roska", action="store_true")
    args = parser.parse_args()
    for name in args.tasks:
        row = physics_limit(name, args.num_envs, args.seconds)
        if args.with_roska:
            row["roska_batched"] = roska_batched(name, args.num_envs, args.seconds)
            row["ratio_roska_vs_rollout_2t"] = row["roska_batched"] / row["rollout_2t"]
        print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()}))


if __name__ == "__main__":
    main()
