"""PPO on a batched task with torchrl: Collector -> GAE -> ClipPPOLoss -> Adam.

An **epoch** is one collection of ``num_envs x horizon`` frames plus its PPO update (the rl_games
convention the paper counts its budgets in).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import time
from collections.abc import Callable, Iterator
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import IndependentNormal, ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from roska.config import PPOConfig
from roska.envs.base import BatchedTask
from roska.rl.env import make_env, obs_norm_transform, reward_transform
from roska.rl.transforms import ReturnNormalizer, RewardFailure, RewardFunction

ACTIVATIONS: dict[str, type[nn.Module]] = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh}


@dataclasses.dataclass
class EpochRecord:
    """Figures of one epoch (collection + update).

    Attributes:
        epoch: index of the epoch within this trainer's life (0-based).
        frames: total env frames collected by this trainer so far.
        task_score: mean task score over all copies and steps of the epoch.
        episode_length: mean length of the episodes that ended in the epoch (nan if none did).
        reward: mean training reward per step.
        terms: mean of each reward term per step.
        losses: mean PPO losses (``loss_objective``, ``loss_critic``, ``loss_entropy``) and
            ``kl_approx``.
        lr: learning rate used in the update.
        collect_s, update_s, wall_s: seconds spent collecting, updating, in all.
    """

    epoch: int
    frames: int
    task_score: float
    episode_length: float
    reward: float
    terms: dict[str, float]
    losses: dict[str, float]
    lr: float
    collect_s: float
    update_s: float
    wall_s: float

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def scalars(self) -> dict[str, float]:
        """Flat ``{name: value}`` for loggers."""
        out = {
            "task_score": self.task_score,
            "episode_length": self.episode_length,
            "reward": self.reward,
            "lr": self.lr,
            "collect_s": self.collect_s,
            "update_s": self.update_s,
        }
        out.update({f"terms/{k}": v for k, v in self.terms.items()})
        out.update({f"losses/{k}": v for k, v in self.losses.items()})
        return out


class TrainingFailed(RuntimeError):
    """Training stopped (e.g. a non-finite reward); ``records`` holds the epochs completed."""

    def __init__(self, reason: str, records: list[EpochRecord]) -> None:
        super().__init__(reason)
        self.reason = reason
        self.records = records


@contextlib.contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """Run the block with ``n`` intra-op torch threads (``n <= 0``: leave as is)."""
    old = torch.get_num_threads()
    if n > 0:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)


class _GaussianPolicyNet(nn.Module):
    """MLP mean and a state-independent log standard deviation."""

    def __init__(self, mlp: nn.Module, action_dim: int, init_log_std: float) -> None:
        super().__init__()
        self.mlp = mlp
        self.log_std = nn.Parameter(torch.full((action_dim,), float(init_log_std)))

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        loc = self.mlp(obs)
        return loc, self.log_std.clamp(-5.0, 2.0).exp().expand_as(loc)


def mlp(in_dim: int, hidden: list[int], out_dim: int, activation: str, out_gain: float) -> nn.Sequential:
    """Orthogonally initialised MLP ``in_dim -> hidden... -> out_dim``."""
    if activation not in ACTIVATIONS:
        raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}, got {activation!r}")
    layers: list[nn.Module] = []
    d = in_dim
    for h in hidden:
        lin = nn.Linear(d, h)
        nn.init.orthogonal_(lin.weight, math.sqrt(2))
        nn.init.zeros_(lin.bias)
        layers += [lin, ACTIVATIONS[activation]()]
        d = h
    out = nn.Linear(d, out_dim)
    nn.init.orthogonal_(out.weight, out_gain)
    nn.init.zeros_(out.bias)
    layers.append(out)
    return nn.Sequential(*layers)


def build_actor_critic(
    obs_dim: int, action_dim: int, cfg: PPOConfig
) -> tuple[ProbabilisticActor, ValueOperator]:
    """Gaussian actor (``observation -> loc, scale -> action``) and critic (``-> state_value``)."""
    net = _GaussianPolicyNet(
        mlp(obs_dim, list(cfg.actor_hidden), action_dim, cfg.activation, 0.01),
        action_dim,
        cfg.init_log_std,
    )
    actor = ProbabilisticActor(
        TensorDictModule(net, in_keys=["observation"], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"],
        distribution_class=IndependentNormal,
        return_log_prob=True,
        default_interaction_type=ExplorationType.RANDOM,
    )
    critic = ValueOperator(
        mlp(obs_dim, list(cfg.critic_hidden), 1, cfg.activation, 1.0), in_keys=["observation"]
    )
    return actor, critic


class PPOTrainer:
    """PPO on one batched task under a swappable reward.

    The trainer owns the torchrl env stack (:func:`roska.rl.env.make_env`), a ``Collector`` that
    keeps episodes running across epochs, ``GAE``, ``ClipPPOLoss`` and Adam.

    Args:
        task: the batched task (its ``num_envs`` copies are the PPO batch's width).
        reward: the reward function to train on.
        cfg: PPO hyper-parameters.
        seed: seeds network init, the env copies and action sampling.
        logger: optional torchrl ``Logger``; every epoch's scalars are logged at ``frames``.
        log_prefix: prefix of the logged names (e.g. ``"round1/cand2/"``).
    """

    def __init__(
        self,
        task: BatchedTask,
        reward: RewardFunction,
        cfg: PPOConfig,
        seed: int = 0,
        logger: Any = None,
        log_prefix: str = "",
    ) -> None:
        cfg.validate()
        self.cfg = cfg
        self.task = task
        self.seed = int(seed)
        self.logger = logger
        self.log_prefix = log_prefix
        torch.manual_seed(self.seed)
        task.seed(self.seed)
        self.env = make_env(task, reward, obs_norm=cfg.obs_norm)
        self.actor, self.critic = build_actor_critic(task.observation_dim, task.action_dim, cfg)
        self.advantage = GAE(
            gamma=cfg.gamma, lmbda=cfg.lmbda, value_network=self.critic, average_gae=False
        )
        self.loss = ClipPPOLoss(
            self.actor,
            self.critic,
            clip_epsilon=cfg.clip_epsilon,
            entropy_bonus=cfg.entropy_coeff > 0,
            entropy_coeff=cfg.entropy_coeff if cfg.entropy_coeff > 0 else None,
            critic_coeff=cfg.critic_coeff,
            loss_critic_type="l2",
            normalize_advantage=True,
        )
        self.lr = float(cfg.lr)
        self.optim = torch.optim.Adam(self.loss.parameters(), lr=self.lr)
        self.frames_per_epoch = task.num_envs * cfg.horizon
        self.reward_norm = (
            ReturnNormalizer(task.num_envs, cfg.gamma) if cfg.normalize_reward else None
        )
        self.collector = Collector(
            self.env,
            self.actor,
            frames_per_batch=self.frames_per_epoch,
            total_frames=-1,
            # reward terms change names when the reward is swapped: no preallocated buffers
            use_buffers=False,
            auto_register_policy_transforms=False,
        )
        self.epoch = 0
        self.frames = 0
        self.failed: str | None = None

    # -- reward ------------------------------------------------------------------------------
    def set_reward(self, reward: RewardFunction) -> None:
        """Hot-swap the reward; env, collector and running episodes are kept."""
        reward_transform(self.env).set_reward(reward)

    @property
    def reward(self) -> RewardFunction:
        return reward_transform(self.env).reward

    # -- training ----------------------------------------------------------------------------
    def collect(self) -> TensorDictBase:
        """One epoch's data ``[N, horizon]`` from the current policy (stochastic actions)."""
        with torch_threads(1), set_exploration_type(ExplorationType.RANDOM), torch.no_grad():
            return self.collector.rollout()

    def update(self, data: TensorDictBase) -> dict[str, float]:
        """GAE and ``ppo_epochs`` passes of minibatch PPO over ``data``; mean losses."""
        cfg = self.cfg
        with torch_threads(cfg.update_threads):
            with torch.no_grad():
                if self.reward_norm is not None:
                    key = ("next", "reward")
                    r = data.get(key).squeeze(-1)
                    done = data.get(("next", "done")).squeeze(-1)
                    data.set(key, self.reward_norm(r, done).unsqueeze(-1))
                self.advantage(data)
            flat = data.reshape(-1)
            n = flat.shape[0]
            mb = min(cfg.minibatch_size, n)
            sums: dict[str, float] = {}
            count = 0
            for _ in range(cfg.ppo_epochs):
                perm = torch.randperm(n)
                for start in range(0, n - mb + 1, mb):
                    batch = flat[perm[start : start + mb]]
                    out = self.loss(batch)
                    loss = out["loss_objective"] + out["loss_critic"]
                    if "loss_entropy" in out.keys():
                        loss = loss + out["loss_entropy"]
                    self.optim.zero_grad(set_to_none=True)
                    loss.backward()
                    nn.utils.clip_grad_norm_(self.loss.parameters(), cfg.max_grad_norm)
                    self.optim.step()
                    for k in ("loss_objective", "loss_critic", "loss_entropy", "kl_approx"):
                        if k in out.keys():
                            sums[k] = sums.get(k, 0.0) + float(out[k].detach())
                    count += 1
                kl = sums.get("kl_approx", 0.0) / max(count, 1)
                self._adapt_lr(kl)
        return {k: v / max(count, 1) for k, v in sums.items()}

    def _adapt_lr(self, kl: float) -> None:
        cfg = self.cfg
        if cfg.lr_schedule != "adaptive":
            return
        if kl > 2.0 * cfg.kl_threshold:
            self.lr = max(self.lr / 1.5, cfg.min_lr)
        elif kl < 0.5 * cfg.kl_threshold:
            self.lr = min(self.lr * 1.5, cfg.max_lr)
        for g in self.optim.param_groups:
            g["lr"] = self.lr

    def learn(
        self, epochs: int, callback: Callable[[EpochRecord], None] | None = None
    ) -> list[EpochRecord]:
        """Train ``epochs`` epochs; one :class:`EpochRecord` each.

        Raises:
            TrainingFailed: the reward raised or turned non-finite (the reason names it and the
                term); the records of the epochs completed before are attached, and the trainer
                is marked failed.
        """
        if self.failed:
            raise TrainingFailed(f"trainer already failed: {self.failed}", [])
        records: list[EpochRecord] = []
        for _ in range(int(epochs)):
            t0 = time.perf_counter()
            try:
                data = self.collect()
            except RewardFailure as err:
                self.failed = str(err)
                raise TrainingFailed(self.failed, records) from err
            t1 = time.perf_counter()
            lr = self.lr
            raw_reward = float(data.get(("next", "reward")).mean())
            losses = self.update(data)
            t2 = time.perf_counter()
            self.frames += data.numel()
            rec = self._record(data, losses, lr, t1 - t0, t2 - t1, raw_reward)
            self.epoch += 1
            records.append(rec)
            if self.logger is not None:
                for k, v in rec.scalars().items():
                    self.logger.log_scalar(self.log_prefix + k, v, step=self.frames)
            if callback is not None:
                callback(rec)
        return records

    def _record(
        self,
        data: TensorDictBase,
        losses: dict[str, float],
        lr: float,
        tc: float,
        tu: float,
        reward: float,
    ) -> EpochRecord:
        nxt = data.get("next")
        done = nxt.get("done").squeeze(-1)
        lengths = nxt.get("step_count").squeeze(-1)[done].float()
        terms = nxt.get("reward_terms")
        return EpochRecord(
            epoch=self.epoch,
            frames=self.frames,
            task_score=float(nxt.get("task_score").mean()),
            episode_length=float(lengths.mean()) if lengths.numel() else float("nan"),
            reward=reward,
            terms={k: float(terms.get(k).mean()) for k in terms.keys()},
            losses=losses,
            lr=lr,
            collect_s=tc,
            update_s=tu,
            wall_s=tc + tu,
        )

    # -- evaluation --------------------------------------------------------------------------
    @torch.no_grad()
    def evaluate(self, steps: int, deterministic: bool = True) -> float:
        """Mean task score over ``steps`` steps of all copies, without learning.

        Runs on the training env (episodes continue afterwards); the observation statistics
        are frozen meanwhile.
        """
        norm = obs_norm_transform(self.env)
        was = norm.frozen if norm is not None else False
        if norm is not None:
            norm.frozen = True
        kind = ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM
        try:
            with torch_threads(1), set_exploration_type(kind):
                td = self.env.rollout(steps, self.actor, break_when_any_done=False)
        finally:
            if norm is not None:
                norm.frozen = was
        return float(td.get(("next", "task_score")).mean())

    # -- state -------------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Actor, critic, observation statistics, optimiser and counters."""
        norm = obs_norm_transform(self.env)
        return {
            "actor": {k: v.clone() for k, v in self.actor.state_dict().items()},
            "critic": {k: v.clone() for k, v in self.critic.state_dict().items()},
            "obs_norm": {k: v.clone() for k, v in norm.state_dict().items()} if norm else {},
            "reward_norm": (
                {k: v.clone() for k, v in self.reward_norm.state_dict().items()}
                if self.reward_norm is not None
                else {}
            ),
            "optim": self.optim.state_dict(),
            "epoch": self.epoch,
            "frames": self.frames,
            "lr": self.lr,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Load a :meth:`state_dict`; without ``"optim"`` the optimiser starts afresh."""
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        norm = obs_norm_transform(self.env)
        if norm is not None and state.get("obs_norm"):
            norm.load_state_dict(state["obs_norm"])
        if self.reward_norm is not None and state.get("reward_norm"):
            self.reward_norm.load_state_dict(state["reward_norm"])
        self.lr = float(state.get("lr", self.cfg.lr)) if "optim" in state else float(self.cfg.lr)
        self.optim = torch.optim.Adam(self.loss.parameters(), lr=self.lr)
        if "optim" in state:
            self.optim.load_state_dict(state["optim"])
        self.epoch = int(state.get("epoch", 0))
        self.frames = int(state.get("frames", 0))

    def save(self, path: str | os.PathLike) -> None:
        """Write the state to ``path`` (atomically: a killed run never leaves half a file)."""
        path = os.fspath(path)
        tmp = path + ".tmp"
        torch.save(self.state_dict(), tmp)
        os.replace(tmp, path)

    def load(self, path: str | os.PathLike) -> None:
        self.load_state_dict(torch.load(os.fspath(path), weights_only=False))

    def close(self) -> None:
        self.collector.shutdown()
