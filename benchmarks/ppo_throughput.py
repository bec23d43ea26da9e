"""End-to-end PPO training frames/s (collection + update) on humanoid, roska vs two peers.

Same work in every row: nets [256, 128] (actor and critic), 4096 frames per batch, 5 PPO epochs
of minibatches of 512, GAE(0.99, 0.95), clipped objective.

  roska     : PPOTrainer on the natively batched task (256 copies x horizon 16 by default), on
              the same robot as the peers (Gymnasium's humanoid.xml; ``--model isaac``: roska's
              IsaacGym-like humanoid, whose physics is ~3x cheaper)
  torchrl   : torchrl's standard PPO recipe on GymEnv("Humanoid-v5") (Collector, GAE,
              ClipPPOLoss, Adam), written here from torchrl's public API
  sb3       : stable-baselines3 PPO("MlpPolicy", "Humanoid-v5", n_steps=4096, batch_size=512,
              n_epochs=5, net_arch=[256, 128])

  physics   : the 2-thread ``mujoco.rollout`` limit for the same robot and copies (env steps/s,
              benchmarks/env_throughput.py's physics rows), the ceiling of any PPO on it

Prints each row's frames/s and roska's time split (collection incl. policy inference, GAE,
update), the ratios, and a final JSON line. Usage:
``python benchmarks/ppo_throughput.py [--batches 6] [--skip-sb3]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import torch

FRAMES = 4096
MB = 512
EPOCHS = 5
HIDDEN = [256, 128]


def bench_roska(batches: int, update_threads: int, n: int, model: str) -> dict:
    from roska.config import PPOConfig
    from roska.envs import make_task
    from roska.reward.builtin import builtin_reward
    from roska.rl.trainer import PPOTrainer

    cfg = PPOConfig(
        horizon=FRAMES // n, ppo_epochs=EPOCHS, minibatch_size=MB, actor_hidden=HIDDEN,
        critic_hidden=HIDDEN, lr_schedule="constant", update_threads=update_threads,
    )
    task = make_task("humanoid", num_envs=n, seed=0, nthread=2, model=model)
    tr = PPOTrainer(task, builtin_reward("human", task), cfg, seed=0)
    tr.learn(1)  # warm-up
    split = {"collect_s": 0.0, "policy_s": 0.0, "gae_s": 0.0, "update_s": 0.0}
    t0 = time.perf_counter()
    for _ in range(batches):
        t1 = time.perf_counter()
        data = tr.collect()
        t2 = time.perf_counter()
        with torch.no_grad():
            tr.advantage(data)
        t3 = time.perf_counter()
        tr.update(data)  # recomputes GAE inside; subtracted below
        t4 = time.perf_counter()
        split["collect_s"] += t2 - t1
        split["gae_s"] += t3 - t2
        split["update_s"] += (t4 - t3) - (t3 - t2)
    total = time.perf_counter() - t0
    # policy inference alone, on the same batch shapes as collection
    obs = data["observation"][:, 0]
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        td = TensorDict({"observation": obs}, batch_size=[n])
        torch.set_num_threads(1)
        tp = time.perf_counter()
        for _ in range(FRAMES // n):
            tr.actor(td.clone())
        split["policy_s"] = (time.perf_counter() - tp) * batches
    frames = batches * FRAMES
    return {
        "frames_per_s": frames / total,
        "collect_frames_per_s": frames / split["collect_s"],
        "update_frames_per_s": frames / split["update_s"],
        "split_s": split,
        "total_s": total,
    }


def bench_torchrl(batches: int) -> dict:
    from tensordict.nn import TensorDictModule
    from torch import nn
    from torchrl.collectors import Collector
    from torchrl.envs import DoubleToFloat, GymEnv, TransformedEnv
    from torchrl.modules import (
        MLP,
        NormalParamExtractor,
        ProbabilisticActor,
        TanhNormal,
        ValueOperator,
    )
    from torchrl.objectives import ClipPPOLoss
    from torchrl.objectives.value import GAE

    torch.set_num_threads(1)
    env = TransformedEnv(GymEnv("Humanoid-v5"), DoubleToFloat())
    od = env.observation_spec["observation"].shape[-1]
    ad = env.action_spec.shape[-1]
    actor_net = nn.Sequential(MLP(in_features=od, out_features=2 * ad, num_cells=HIDDEN, activation_class=nn.Tanh), NormalParamExtractor())
    actor = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"], spec=env.action_spec, distribution_class=TanhNormal,
        distribution_kwargs={"low": env.action_spec.space.low, "high": env.action_spec.space.high},
        return_log_prob=True,
    )
    critic = ValueOperator(MLP(in_features=od, out_features=1, num_cells=HIDDEN, activation_class=nn.Tanh), in_keys=["observation"])
    collector = Collector(env, actor, frames_per_batch=FRAMES, total_frames=FRAMES * (batches + 1))
    adv = GAE(gamma=0.99, lmbda=0.95, value_network=critic, average_gae=False)
    loss = ClipPPOLoss(actor, critic, clip_epsilon=0.2, entropy_coeff=0.0, normalize_advantage=True)
    opt = torch.optim.Adam(loss.parameters(), lr=3e-4)
    tc = tu = 0.0
    t0 = None
    t_prev = time.perf_counter()
    for i, data in enumerate(collector):
        t1 = time.perf_counter()
        if i == 1:
            t0 = t_prev
        if i >= 1:
            tc += t1 - t_prev
        with torch.no_grad():
            adv(data)
        flat = data.reshape(-1)
        for _ in range(EPOCHS):
            perm = torch.randperm(flat.shape[0])
            for s in range(0, flat.shape[0], MB):
                out = loss(flat[perm[s : s + MB]])
                lv = out["loss_objective"] + out["loss_critic"] + out.get("loss_entropy", 0.0)
                opt.zero_grad()
                lv.backward()
                opt.step()
        t2 = time.perf_counter()
        if i >= 1:
            tu += t2 - t1
        t_prev = t2
    total = time.perf_counter() - t0
    frames = batches * FRAMES
    collector.shutdown()
    return {"frames_per_s": frames / total, "collect_frames_per_s": frames / tc, "update_frames_per_s": frames / tu}


def bench_sb3(batches: int) -> dict:
    import gymnasium
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    model = PPO(
        "MlpPolicy", gymnasium.make("Humanoid-v5"), n_steps=FRAMES, batch_size=MB, n_epochs=EPOCHS,
        policy_kwargs={"net_arch": HIDDEN}, device="cpu", verbose=0, seed=0,
    )
    model.learn(total_timesteps=FRAMES)  # warm-up
    t0 = time.perf_counter()
    model.learn(total_timesteps=batches * FRAMES, reset_num_timesteps=False)
    total = time.perf_counter() - t0
    return {"frames_per_s": batches * FRAMES / total}


def bench_physics(n: int, seconds: float, model: str) -> dict:
    from env_throughput import physics_rows

    from roska.envs import make_task

    task = make_task("humanoid", num_envs=1, model=model)
    rows = physics_rows(task.model, n, task.frame_skip, seconds, task.termination_height)
    return {"rollout_2t_steps_per_s": rows["rollout_2t"], "rollout_1t_steps_per_s": rows["rollout_1t"]}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--batches", type=int, default=6)
    p.add_argument("--update-threads", type=int, default=1)
    p.add_argument("--num-envs", type=int, default=256, help="roska copies (horizon = 4096 / this)")
    p.add_argument(
        "--model", default="gymnasium", choices=["gymnasium", "isaac"],
        help="roska's humanoid robot: gymnasium (default: Humanoid-v5's model, as the peers run) "
        "or isaac (roska's default robot, cheaper physics)",
    )
    p.add_argument("--skip-torchrl", action="store_true")
    p.add_argument("--skip-sb3", action="store_true")
    args = p.parse_args()
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
    res = {"physics": bench_physics(args.num_envs, 4.0, args.model)}
    res["roska"] = bench_roska(args.batches, args.update_threads, args.num_envs, args.model)
    if not args.skip_torchrl:
        res["torchrl"] = bench_torchrl(args.batches)
    if not args.skip_sb3:
        res["sb3"] = bench_sb3(args.batches)
    print(f"# PPO on humanoid (roska: model={args.model}), {FRAMES} frames/batch, {EPOCHS} epochs, minibatch {MB}, nets {HIDDEN}; "
          f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}")
    print(f"{'row':10s}{'frames/s':>12s}{'collect f/s':>14s}{'update f/s':>14s}")
    for k, v in res.items():
        if k == "physics":
            continue
        print(f"{k:10s}{v['frames_per_s']:>12,.0f}{v.get('collect_frames_per_s', float('nan')):>14,.0f}"
              f"{v.get('update_frames_per_s', float('nan')):>14,.0f}")
    s = res["roska"]["split_s"]
    tot = res["roska"]["total_s"]
    print("roska split: " + ", ".join(f"{k[:-2]} {v:.2f}s ({v / tot:.0%})" for k, v in s.items())
          + "  (policy inference is part of collection)")
    limit = res["physics"]["rollout_2t_steps_per_s"]
    print(f"physics limit (2-thread mujoco.rollout, {args.num_envs} copies): {limit:,.0f} steps/s")
    ratios = {"roska_vs_physics_limit": res["roska"]["frames_per_s"] / limit}
    if "torchrl" in res:
        ratios["roska_vs_torchrl"] = res["roska"]["frames_per_s"] / res["torchrl"]["frames_per_s"]
    if "sb3" in res:
        ratios["roska_vs_sb3"] = res["roska"]["frames_per_s"] / res["sb3"]["frames_per_s"]
    print("ratios: " + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items()))
    print(json.dumps({"benchmark": "ppo_throughput", "model": args.model, "results": res,
                      "ratios": ratios}))


if __name__ == "__main__":
    main()
