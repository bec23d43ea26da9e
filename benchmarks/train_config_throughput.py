"""Epoch time of the configuration that trains, against physics, compute and the starting commit.

What users and the study run: each task at ``scale=small`` (``--scale`` for ``cpu_ant``,
``cpu_humanoid``, ``paper``), its own PPO settings (``conf/ppo/<task>.yaml``), ``num_envs``
copies x ``ppo.horizon``, one MuJoCo thread and one torch thread, the human reward
(``--reward designer``: the offline designer's first reward for the task, the code a run's
first candidate trains on, checked and compiled as a candidate is). The trainer
is built as a job builds it (``roska.evolution.jobs._JobRun.make_trainer``):
``task_class(name, module)(num_envs=, seed=, nthread=, **task.kwargs)``, then
``PPOTrainer(task, reward, ppo, seed=)``, the config composed by Hydra as ``roska.main`` does.

Per task it measures, epoch by epoch, interleaved (so a busy shared machine slows all alike):

  epoch, collection, update   seconds of one ``trainer.learn(1)`` (its record's ``collect_s``,
                              ``update_s``), this checkout's roska, in a worker process
  baseline epoch              the same in a worker whose roska is a git worktree of the
                              starting commit (``--baseline``, under /tmp): same seed, same
                              epochs, same numbers, only the code's speed differs
  physics                     ``mujoco.rollout`` of the task's model, the same copies, env
                              steps (``num_envs x horizon``), frame skip and thread count,
                              random controls uniform over the control range (one per env
                              step, held for its substeps), every copy from its own reset
                              state; a fallen copy (torso below the termination height, checked
                              every 8 env steps) restarts, and manipulation copies restart
                              every 160 env steps (cubes do not stay on the floor)
  floor                       the same update in plain torch: the same networks (shared trunk
                              or two MLPs, ELU), frames, minibatches and mini-epochs; the
                              advantage pass (the critic on the epoch's observations and next
                              observations without gradient, the GAE recursion over the
                              horizon: ``floor_advantage_s``), then per mini-epoch one gather in
                              ``randperm`` order, per minibatch the forward pass, the loss with
                              the terms the config enables (clipped objective, value error,
                              clipped where ``clip_value``, bounds loss, entropy), backward,
                              gradient clipping where the config clips, fused Adam; with
                              ``ppo.update_precision=bfloat16`` the forward pass (and so its
                              backward) under ``torch.autocast`` in bfloat16, as in the trainer

Figures are medians over ``--epochs`` rounds after ``--warmup`` epochs (the two workers take
turns going first). Ratios (the JSON line), each the median of the rounds' own ratios:
``collect_vs_physics`` = physics / collection (1: nothing but physics), ``update_vs_floor`` =
update / floor, ``epoch_vs_baseline`` = epoch / baseline epoch, ``bound_vs_baseline`` =
(physics + floor) / baseline epoch: the least ``epoch_vs_baseline`` the same model, copies,
networks and PPO settings allow (collection at the physics limit, the update at its floor).

Usage::

    python benchmarks/train_config_throughput.py [--tasks ant humanoid ...] [--scale small]
        [--epochs 8] [--warmup 3] [--baseline REV | --no-baseline] [--override KEY=VALUE ...]
        [--precision float32|bfloat16]

Prints a table, then one JSON line ``{"results": {"<task>": {"ratios": {...}, ...}}, ...}``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

TASKS = ["ant", "humanoid", "shadow_hand", "shadow_hand_upside_down", "allegro_hand",
         "franka_cabinet"]
#: the commit issue 30's figures start from
BASELINE = "2749b6a"
ROOT = Path(__file__).resolve().parents[1]


# -- the job's trainer (runs in a worker: this checkout's roska or the baseline's) -----------
def compose(task: str, scale: str, overrides: list[str]) -> Any:
    """The run's config for ``task=<task> scale=<scale>``, composed as ``roska.main`` does."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    from roska.config import CONF_DIR, register_configs, to_dataclass

    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        dcfg = hydra_compose(config_name="config",
                             overrides=[f"task={task}", f"scale={scale}", *overrides])
    return to_dataclass(dcfg)


def job_trainer(cfg: Any, nthread: int, reward: str, seed: int) -> Any:
    """The trainer a job of ``cfg`` builds (``_JobRun.make_trainer``); ``reward`` is
    ``human``, ``sparse`` or the path of reward code (checked and compiled as a candidate is)."""
    import tempfile

    from roska.envs import task_class
    from roska.reward.builtin import builtin_reward
    from roska.reward.pipeline import reward_from_source
    from roska.rl.trainer import PPOTrainer

    t = cfg.task
    task = task_class(t.name, t.module)(
        num_envs=cfg.scale.num_envs, seed=seed, nthread=nthread, **t.kwargs
    )
    if reward.endswith(".py"):
        workdir = tempfile.mkdtemp(prefix="roska_bench_reward_")
        fn = reward_from_source(Path(reward).read_text(), task, workdir, "designer")
    else:
        fn = builtin_reward(reward, task)
    return PPOTrainer(task, fn, cfg.ppo, seed=seed)


def designer_reward(cfg: Any, seed: int) -> Path:
    """The offline designer's first reward for ``cfg``'s task (what a run's first candidate
    trains on), written under /tmp: the same code for this checkout and the baseline."""
    from roska.envs import task_class
    from roska.llm.factory import make_designer
    from roska.llm.prompts import design_request
    from roska.reward.extract import extract_code

    t = cfg.task
    task = task_class(t.name, t.module)(num_envs=1, seed=seed, **t.kwargs)
    reply = make_designer(cfg.llm, seed=seed).generate(design_request(task, 1, seed=seed))[0]
    task.close()
    path = Path("/tmp") / f"roska_bench_{t.name}_designer_seed{seed}.py"
    path.write_text(extract_code(reply.text))
    return path


def worker(args: argparse.Namespace) -> None:
    """Build the job's trainer, then one ``learn(1)`` per ``epoch`` line on stdin."""
    import torch

    torch.set_num_threads(args.torch_threads)  # what every roska process does at start-up
    cfg = compose(args.task_name, args.scale, args.override)
    trainer = job_trainer(cfg, args.threads, args.reward, args.seed)
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        if line.strip() != "epoch":
            break
        rec = trainer.learn(1)[0]
        print(json.dumps({"collect_s": rec.collect_s, "update_s": rec.update_s,
                          "task_score": rec.task_score}), flush=True)
    trainer.close()


class Worker:
    """A worker process (``--worker``) with ``PYTHONPATH`` at ``root`` (None: this checkout)."""

    def __init__(self, task: str, args: argparse.Namespace, root: Path | None) -> None:
        env = dict(os.environ)
        env["PYTHONPATH"] = str(root if root is not None else ROOT)
        env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
        cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--task-name", task,
               "--scale", args.scale, "--threads", str(args.threads), "--torch-threads",
               str(args.torch_threads), "--reward", args.reward, "--seed", str(args.seed)]
        for o in args.override:
            cmd += ["--override", o]
        if root is None and args.precision != "float32":
            cmd += ["--override", f"ppo.update_precision={args.precision}"]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     text=True, env=env, cwd="/tmp")
        self._read()

    def _read(self) -> dict:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"worker {self.proc.args} ended (rc {self.proc.wait()})")
        return json.loads(line)

    def epoch(self) -> dict:
        assert self.proc.stdin is not None
        self.proc.stdin.write("epoch\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait(timeout=60)


# -- physics and compute limits (this process) -----------------------------------------------
class Physics:
    """``mujoco.rollout`` of ``num_envs`` bare copies of the task's model for one epoch's steps."""

    def __init__(self, task: Any, steps: int, nthread: int, seed: int = 0) -> None:
        import mujoco
        import numpy as np
        from mujoco import rollout

        self.model = model = task.model
        self.fs, self.n, self.steps = task.frame_skip, task.num_envs, steps
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.init = np.zeros((self.n, mujoco.mj_stateSize(model, spec)))
        for i in range(self.n):  # every copy from its own reset state
            mujoco.mj_getState(model, task.get_data(i), self.init[i], spec)
        self.term_z = getattr(task, "termination_height", None)
        self.chunk = 8
        self.rng = np.random.default_rng(seed)
        self.lo, self.hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
        self.state = self.init.copy()
        self.datas = [mujoco.MjData(model) for _ in range(nthread)]
        self.roll = rollout.Rollout(nthread=nthread)
        self.calls = 0

    def epoch(self) -> float:
        """Seconds for ``steps`` env steps of every copy (controls drawn beforehand)."""
        import numpy as np

        chunks = math.ceil(self.steps / self.chunk)
        ctrls = [np.repeat(self.rng.uniform(self.lo, self.hi, (self.n, self.chunk, self.model.nu)),
                           self.fs, axis=1) for _ in range(chunks)]
        t0 = time.perf_counter()
        for ctrl in ctrls:
            st, _ = self.roll.rollout(self.model, self.datas, self.state, ctrl)
            nxt = st[:, -1, :].copy()
            self.calls += 1
            if self.term_z is not None:  # state = [time, qpos...]: qpos[2] is the torso height
                fallen = nxt[:, 3] < self.term_z
                nxt[fallen] = self.init[fallen]
            elif self.calls % 20 == 0:
                nxt = self.init.copy()
            self.state = nxt
        return time.perf_counter() - t0

    def close(self) -> None:
        self.roll.close()


class Floor:
    """The PPO update's arithmetic in plain torch, on the trainer's shapes."""

    def __init__(self, cfg: Any, obs_dim: int, act_dim: int, frames: int) -> None:
        import torch
        from torch import nn

        g = torch.Generator().manual_seed(0)
        act = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh}[cfg.activation]

        def body(dims: list[int]) -> list[nn.Module]:
            out: list[nn.Module] = []
            for a, b in zip(dims[:-1], dims[1:], strict=True):
                out += [nn.Linear(a, b), act()]
            return out

        hid = list(cfg.actor_hidden)
        if cfg.shared_trunk:
            self.trunk = nn.Sequential(*body([obs_dim, *hid]))
            self.pi = nn.Linear(hid[-1], act_dim)
            self.v = nn.Linear(hid[-1], 1)
        else:
            self.trunk = nn.Identity()
            self.pi = nn.Sequential(*body([obs_dim, *hid]), nn.Linear(hid[-1], act_dim))
            ch = list(cfg.critic_hidden)
            self.v = nn.Sequential(*body([obs_dim, *ch]), nn.Linear(ch[-1], 1))
        self.log_std = nn.Parameter(torch.zeros(act_dim))
        mods = nn.ModuleList([self.trunk, self.pi, self.v])
        self.params = [self.log_std, *mods.parameters()]
        self.opt = torch.optim.Adam(self.params, lr=float(cfg.lr), fused=True)
        self.data = [
            torch.randn(frames, obs_dim, generator=g),  # observation
            torch.randn(frames, act_dim, generator=g),  # action
            -torch.rand(frames, generator=g) * act_dim,  # old log-prob
            torch.randn(frames, 1, generator=g),  # advantage
            torch.randn(frames, 1, generator=g),  # value target
            torch.randn(frames, 1, generator=g),  # old value
        ]
        self.next_obs = torch.randn(frames, obs_dim, generator=g)
        self.live = (torch.rand(frames // cfg.horizon, cfg.horizon, generator=g) > 0.02).float()
        k = cfg.num_minibatches
        self.mb = max(1, frames // k) if k else min(cfg.minibatch_size, frames)
        self.frames, self.cfg = frames, cfg

    def update(self) -> tuple[float, float]:
        """Seconds of one update: ``(all of it, the minibatch loop alone)``.

        All of it: the advantage pass (the critic on the epoch's observations and next
        observations, no gradient, then the GAE recursion over the horizon) and the minibatch
        loop (per mini-epoch one gather in ``randperm`` order; per minibatch the forward pass,
        the loss with the terms the config enables: clipped objective, value error (clipped
        where ``clip_value``), bounds loss, entropy; backward, gradient clipping where the
        config clips, fused Adam).
        """
        import torch

        cfg, n, mb = self.cfg, self.frames, self.mb
        eps = cfg.clip_epsilon
        clip = math.isfinite(cfg.max_grad_norm)
        bf16 = cfg.update_precision == "bfloat16"
        t0 = time.perf_counter()
        obs, act, old_lp, adv, vt, v_old = self.data
        with torch.no_grad():
            steps = cfg.horizon
            values = self.v(self.trunk(obs))
            next_values = self.v(self.trunk(self.next_obs))
            r = vt.reshape(-1, steps)
            v, nv = values.reshape(-1, steps), next_values.reshape(-1, steps)
            gae = torch.zeros_like(r[:, 0])
            out = torch.empty_like(r)
            for t in range(steps - 1, -1, -1):
                delta = r[:, t] + cfg.gamma * nv[:, t] * self.live[:, t] - v[:, t]
                gae = delta + cfg.gamma * cfg.lmbda * self.live[:, t] * gae
                out[:, t] = gae
        t1 = time.perf_counter()
        for _ in range(cfg.ppo_epochs):
            perm = torch.randperm(n)
            obs_p, act_p, lp_p, adv_p, vt_p, vo_p = (x.index_select(0, perm) for x in self.data)
            for s in range(0, n - mb + 1, mb):
                o, a, lp0 = obs_p[s:s + mb], act_p[s:s + mb], lp_p[s:s + mb]
                with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                    h = self.trunk(o)
                    loc, value = self.pi(h), self.v(h)
                loc, value = loc.float(), value.float()
                std = self.log_std.exp()
                lp = (-((a - loc) ** 2) / (2 * std**2) - self.log_std - 0.9189385).sum(-1)
                w = (lp - lp0).exp().unsqueeze(-1)
                ad = adv_p[s:s + mb]
                ad = (ad - ad.mean()) / ad.std().clamp_min(1e-6)
                loss = -torch.minimum(w * ad, w.clamp(1 - eps, 1 + eps) * ad).mean()
                err = (vt_p[s:s + mb] - value) ** 2
                if cfg.clip_value:
                    vo = vo_p[s:s + mb]
                    err = torch.maximum(err, (vt_p[s:s + mb] - (vo + (value - vo).clamp(-eps, eps))) ** 2)
                loss = loss + cfg.critic_coeff * err.mean()
                if cfg.bounds_loss_coef > 0:
                    bound = (loc - 1.1).clamp_min(0) ** 2 + (-loc - 1.1).clamp_min(0) ** 2
                    loss = loss + cfg.bounds_loss_coef * bound.sum(-1).mean()
                if cfg.entropy_coeff > 0:
                    loss = loss - cfg.entropy_coeff * (self.log_std.sum() + 1.4189385 * len(std))
                self.opt.zero_grad(set_to_none=True)
                loss.backward()
                if clip:
                    torch.nn.utils.clip_grad_norm_(self.params, cfg.max_grad_norm, foreach=True)
                self.opt.step()
        t2 = time.perf_counter()
        return t2 - t0, t2 - t1


# -- the run ---------------------------------------------------------------------------------
def baseline_tree(rev: str) -> Path:
    """A git worktree of ``rev`` under /tmp (made once, reused)."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", rev], check=True,
                         capture_output=True, text=True).stdout.strip()
    path = Path("/tmp") / f"roska_bench_{sha}"
    if not (path / "roska").is_dir():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), sha],
                       check=True, capture_output=True)
    return path


def rounded(x: Any) -> Any:
    """``x`` with every float (also in nested dicts) rounded to 4 places, for the JSON line."""
    if isinstance(x, float):
        return round(x, 4)
    if isinstance(x, dict):
        return {k: rounded(v) for k, v in x.items()}
    return x


def median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")


def bench_task(name: str, args: argparse.Namespace, base: Path | None) -> dict:
    import torch

    cfg = compose(name, args.scale, [*args.override, f"ppo.update_precision={args.precision}"])
    frames = cfg.scale.num_envs * cfg.ppo.horizon
    if args.reward == "designer":
        args = argparse.Namespace(**{**vars(args), "reward": str(designer_reward(cfg, args.seed))})
    probe = job_trainer(cfg, args.threads, args.reward, args.seed)
    task = probe.task
    physics = Physics(task, cfg.ppo.horizon, args.threads)
    floor = Floor(cfg.ppo, task.observation_dim, task.action_dim, frames)
    probe.close()
    workers = {"this": Worker(name, args, None)}
    if base is not None:
        workers["baseline"] = Worker(name, args, base)
    rows: dict[str, list[dict]] = {k: [] for k in workers}
    phys, flo, flo_adv = [], [], []
    old = torch.get_num_threads()
    torch.set_num_threads(args.torch_threads)
    try:
        for i in range(args.warmup + args.epochs):
            order = list(workers) if i % 2 == 0 else list(workers)[::-1]  # neither always first
            for k in order:
                r = workers[k].epoch()
                if i >= args.warmup:
                    rows[k].append(r)
            p, (f, f_loop) = physics.epoch(), floor.update()
            if i >= args.warmup:
                phys.append(p)
                flo.append(f)
                flo_adv.append(f - f_loop)
    finally:
        torch.set_num_threads(old)
        for w in workers.values():
            w.close()
        physics.close()

    def summary(rs: list[dict]) -> dict:
        return {
            "epoch_s": median([r["collect_s"] + r["update_s"] for r in rs]),
            "collect_s": median([r["collect_s"] for r in rs]),
            "update_s": median([r["update_s"] for r in rs]),
        }

    out: dict[str, Any] = summary(rows["this"])
    out.update(physics_s=median(phys), floor_s=median(flo),
               floor_advantage_s=median(flo_adv), num_envs=cfg.scale.num_envs,
               horizon=cfg.ppo.horizon, frames=frames, minibatch=floor.mb,
               ppo_epochs=cfg.ppo.ppo_epochs)
    this = rows["this"]
    coll = [r["collect_s"] for r in this]
    upd = [r["update_s"] for r in this]
    ep = [c + u for c, u in zip(coll, upd, strict=True)]

    def paired(a: list[float], b: list[float]) -> float:
        # the median of each round's ratio: the two sides of a round saw the same machine load
        return median([x / y for x, y in zip(a, b, strict=True)])

    ratios = {
        "collect_vs_physics": paired(phys, coll),
        "update_vs_floor": paired(upd, flo),
        "epoch_vs_physics": paired(phys, ep),
    }
    if "baseline" in rows:
        out["baseline"] = summary(rows["baseline"])
        bc = [r["collect_s"] for r in rows["baseline"]]
        bu = [r["update_s"] for r in rows["baseline"]]
        base_ep = [c + u for c, u in zip(bc, bu, strict=True)]
        ratios["epoch_vs_baseline"] = paired(ep, base_ep)
        ratios["bound_vs_baseline"] = paired([p + f for p, f in zip(phys, flo, strict=True)],
                                             base_ep)
        ratios["collect_vs_baseline"] = paired(coll, bc)
        ratios["update_vs_baseline"] = paired(upd, bu)
        # same seed, same code path: the scores must agree (a check that both trained alike)
        out["same_scores"] = [r["task_score"] for r in rows["this"]] == [
            r["task_score"] for r in rows["baseline"]
        ]
    out["ratios"] = ratios
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=TASKS)
    p.add_argument("--scale", default="small")
    p.add_argument("--epochs", type=int, default=8, help="timed epochs per task and side")
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--threads", type=int, default=1, help="MuJoCo threads (the job's nthread)")
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--reward", default="human",
                   help="human, sparse, designer (the offline designer's first reward for the "
                        "task) or the path of reward code")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--override", action="append", default=[], help="extra Hydra overrides")
    p.add_argument("--precision", choices=("float32", "bfloat16"), default="float32",
                   help="this checkout's ppo.update_precision (and the floor's); the baseline "
                   "predates the option and updates in float32")
    p.add_argument("--baseline", default=BASELINE, help="the commit to compare with")
    p.add_argument("--no-baseline", action="store_true")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--task-name", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        worker(args)
        return
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    base = None if args.no_baseline else baseline_tree(args.baseline)
    results = {name: bench_task(name, args, base) for name in args.tasks}
    import torch

    print(f"# scale={args.scale}, {args.threads} MuJoCo / {args.torch_threads} torch thread(s), "
          f"medians of {args.epochs} epochs; {platform.machine()}, {os.cpu_count()} cores, "
          f"torch {torch.__version__}; update in {args.precision}; "
          f"baseline {args.baseline if base else 'none'}")
    head = ("task", "copies", "epoch", "collect", "update", "physics", "floor", "phys/coll",
            "upd/floor", "base epoch", "epoch/base", "bound/base")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name, r in results.items():
        ra = r["ratios"]
        b = r.get("baseline", {})
        cells = [name, str(r["num_envs"]), f"{r['epoch_s']:.3f}", f"{r['collect_s']:.3f}",
                 f"{r['update_s']:.3f}", f"{r['physics_s']:.3f}", f"{r['floor_s']:.3f}",
                 f"{ra['collect_vs_physics']:.2f}", f"{ra['update_vs_floor']:.2f}",
                 f"{b['epoch_s']:.3f}" if b else "-",
                 f"{ra['epoch_vs_baseline']:.2f}" if b else "-",
                 f"{ra['bound_vs_baseline']:.2f}" if b else "-"]
        print("| " + " | ".join(cells) + " |")

    print(json.dumps({"results": rounded(results), "scale": args.scale, "threads": args.threads,
                      "torch_threads": args.torch_threads, "precision": args.precision,
                      "baseline": args.baseline if base else None,
                      "machine": f"{platform.machine()} {os.cpu_count()} cores"}))


if __name__ == "__main__":
    main()
