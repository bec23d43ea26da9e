"""Env steps/s of roska's batched tasks against the physics limit and Gymnasium/torchrl peers.

All copies are counted; an env step is ``frame_skip`` physics substeps. Every row runs random
actions (uniform over the control range), in one process, side by side, so the ratios hold on a
noisy shared machine better than the absolute figures.

Rows per task:
  physics limit : ``mujoco.rollout`` over N bare copies of the same model, 1 and 2 threads, and a
                  bare ``mj_step`` Python loop on one core: no observations, and for ant and
                  humanoid a fallen copy restarts (checked every 20 steps) as in the env, so
                  both simulate the same mix of standing and falling bodies
  roska         : the batched task (observation, reward-input state, human reward, task score,
                  resets of finished copies), its Gymnasium ``make_vec`` face, its torchrl face
  gymnasium     : ``<Task>-v5`` single env, ``SyncVectorEnv`` and ``AsyncVectorEnv`` (8 copies)
  torchrl       : ``GymEnv("<Task>-v5")`` (torchrl's wrapper of the Gymnasium env)
  (Gymnasium/torchrl rows exist for ant and humanoid only: Gymnasium has no peer of the others.)

Usage: ``python benchmarks/env_throughput.py [--tasks ant humanoid] [--num-envs 64] [--seconds 4]``
Prints a table, then one JSON line with every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys

import mujoco
import numpy as np
from manip_physics import physics_limit, roska_batched, timed
from mujoco import rollout

GYM_IDS = {"ant": "Ant-v5", "humanoid": "Humanoid-v5"}


def physics_rows(
    model: mujoco.MjModel, n: int, frame_skip: int, seconds: float, term_z: float
) -> dict:
    rng = np.random.default_rng(0)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    chunk = 20  # env steps per call
    data0 = mujoco.MjData(model)
    mujoco.mj_forward(model, data0)
    size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    state0 = np.zeros(size)
    mujoco.mj_getState(model, data0, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    init = np.tile(state0, (n, 1))
    ctrl = rng.uniform(lo, hi, size=(n, chunk * frame_skip, model.nu))
    out = {}
    for nthread in (1, 2):
        datas = [mujoco.MjData(model) for _ in range(nthread)]
        with rollout.Rollout(nthread=nthread) as r:
            state = {"s": init.copy()}

            def run(r=r, datas=datas, state=state) -> int:
                st, _ = r.rollout(model, datas, state["s"], ctrl)
                nxt = st[:, -1, :].copy()
                # as the env does: a copy whose torso fell below the termination height starts
                # again (checked per chunk of 20 steps; state = [time, qpos..., ...])
                fallen = nxt[:, 3] < term_z
                nxt[fallen] = init[fallen]
                state["s"] = nxt
                return n * chunk

            out[f"rollout_{nthread}t"] = timed(run, seconds)
    d = mujoco.MjData(model)
    u = rng.uniform(lo, hi, size=(1000, model.nu))

    def loop() -> int:
        for i in range(chunk):
            d.ctrl[:] = u[i % 1000]
            for _ in range(frame_skip):
                mujoco.mj_step(model, d)
        if d.qpos[2] < term_z:
            mujoco.mj_resetData(model, d)
        return chunk

    out["mj_step_loop_1core"] = timed(loop, seconds)
    return out


def roska_rows(name: str, n: int, seconds: float) -> dict:
    import gymnasium
    import torch

    import roska.envs
    from roska.envs import make_task
    from roska.reward.builtin import builtin_reward
    from roska.rl.env import make_env

    torch.set_num_threads(1)
    out = {}
    out["roska_batched"] = roska_batched(name, n, seconds)
    g = torch.Generator().manual_seed(0)
    venv = gymnasium.make_vec(roska.envs.GYM_IDS[name], num_envs=n)
    venv.reset(seed=0)
    a = venv.action_space

    def vec() -> int:
        for _ in range(20):
            venv.step(a.sample())
        return 20 * n

    out["roska_gym_make_vec"] = timed(vec, seconds)
    venv.close()
    task2 = make_task(name, num_envs=n, seed=0, nthread=2)
    env = make_env(task2, builtin_reward("human", task2))

    env._last = env.reset()

    def trl_step() -> int:
        td = env._last
        for _ in range(20):
            td["action"] = torch.rand(n, task2.action_dim, generator=g) * 2 - 1
            _, td = env.step_and_maybe_reset(td)
        env._last = td
        return 20 * n

    out["roska_torchrl_env"] = timed(trl_step, seconds)
    return out


def peer_rows(name: str, seconds: float) -> dict:
    import gymnasium

    out = {}
    gid = GYM_IDS[name]
    env = gymnasium.make(gid)
    env.reset(seed=0)

    def single() -> int:
        for _ in range(100):
            _, _, te, tr, _ = env.step(env.action_space.sample())
            if te or tr:
                env.reset()
        return 100

    out["gymnasium_single"] = timed(single, seconds)
    env.close()
    for kind, cls in (("sync", gymnasium.vector.SyncVectorEnv), ("async", gymnasium.vector.AsyncVectorEnv)):
        venv = cls([lambda: gymnasium.make(gid) for _ in range(8)])
        venv.reset(seed=0)

        def vec(venv=venv) -> int:
            for _ in range(20):
                venv.step(venv.action_space.sample())
            return 20 * 8

        out[f"gymnasium_{kind}_x8"] = timed(vec, seconds)
        venv.close()
    from torchrl.envs import GymEnv

    tenv = GymEnv(gid)
    td = tenv.reset()

    def trl_simple() -> int:
        nonlocal td
        for _ in range(50):
            td = tenv.rand_action(td)
            _, td = tenv.step_and_maybe_reset(td)
        return 50

    out["torchrl_GymEnv"] = timed(trl_simple, seconds)
    tenv.close()
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--tasks",
        nargs="+",
        default=["ant", "humanoid", "shadow_hand", "shadow_hand_upside_down", "allegro_hand",
                 "franka_cabinet"],
    )
    p.add_argument("--num-envs", type=int, default=64)
    p.add_argument("--seconds", type=float, default=4.0)
    args = p.parse_args()
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
    from roska.envs import make_task

    results: dict[str, dict[str, float]] = {}
    for name in args.tasks:
        task = make_task(name, num_envs=1)
        if name in GYM_IDS:
            row = physics_rows(
                task.model, args.num_envs, task.frame_skip, args.seconds, task.termination_height
            )
        else:  # manipulation: rollout from the task's own reset states (benchmarks/manip_physics)
            lim = physics_limit(name, args.num_envs, args.seconds)
            row = {k: lim[k] for k in ("rollout_1t", "rollout_2t", "mj_step_loop_1core")}
        row.update(roska_rows(name, args.num_envs, args.seconds))
        if name in GYM_IDS:
            row.update(peer_rows(name, args.seconds))
        row["ratio_roska_batched_vs_rollout_2t"] = row["roska_batched"] / row["rollout_2t"]
        row["ratio_roska_torchrl_vs_rollout_2t"] = row["roska_torchrl_env"] / row["rollout_2t"]
        row["ratio_roska_torchrl_vs_torchrl_GymEnv"] = (
            row["roska_torchrl_env"] / row["torchrl_GymEnv"] if "torchrl_GymEnv" in row else float("nan")
        )
        results[name] = row
    print(f"# env steps/s, {args.num_envs} copies where batched; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, mujoco {mujoco.__version__}")
    keys = list(dict.fromkeys(k for r in results.values() for k in r))
    print(f"{'path':40s}" + "".join(f"{t:>14s}" for t in results))
    for k in keys:
        vals = [results[t].get(k, float("nan")) for t in results]
        fmt = "{:>14.3f}" if k.startswith("ratio") else "{:>14,.0f}"
        print(f"{k:40s}" + "".join(fmt.format(v) for v in vals))
    print(json.dumps({"benchmark": "env_throughput", "num_envs": args.num_envs, "results": results}))


if __name__ == "__main__":
    main()
