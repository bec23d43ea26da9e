"""PPO on a batched task with torchrl: Collector -> GAE -> the clipped PPO loss -> Adam.

An **epoch** is one collection of ``num_envs x horizon`` frames plus its PPO update (the rl_games
convention the paper counts its budgets in). The rl_games options of :class:`PPOConfig` (shared
trunk, value clipping, bounds loss, value normalisation, reward scale) are off by default.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import time
from collections.abc import Callable
from typing import Any

import torch
from tensordict import TensorDictBase
from torch import Tensor, nn
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import ValueOperator
from torchrl.objectives.value import GAE

from roska.config import PPOConfig
from roska.envs.base import BatchedTask
from roska.rl.actor_critic import LOG_PROB_KEY, actor_critic_parameters
from roska.rl.actor_critic import (  # re-exported: callers build the trainer's networks from here
    build_actor_critic as build_actor_critic,
)
from roska.rl.collector import RolloutCollector
from roska.rl.env import make_env, obs_norm_transform, reward_transform
from roska.rl.transforms import ReturnNormalizer, RewardFailure, RewardFunction, ValueNormalizer
from roska.rl.update import ActorCriticForward, UpdateBatch, clip_ppo_loss
from roska.torch_state import torch_threads

#: The loss terms summed into the update's loss, in this order, when the loss has them.
LOSS_TERMS = ("loss_objective", "loss_critic", "loss_entropy", "loss_bounds")
#: The loss's outputs averaged into :attr:`EpochRecord.losses`.
LOGGED = (*LOSS_TERMS, "kl_approx", "value_clip_fraction")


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
        losses: mean PPO losses (``loss_objective``, ``loss_critic``, and ``loss_entropy``,
            ``loss_bounds`` where enabled), ``kl_approx`` and, with value clipping,
            ``value_clip_fraction``.
        lr: learning rate used in the update.
        collect_s, update_s, wall_s: seconds spent collecting, updating, in all.
        unstable: copy-steps of the epoch whose simulation diverged (each reset, scored 0:
            :attr:`~roska.envs.base.StepOutput.unstable`).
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
    unstable: int = 0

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
            "unstable": float(self.unstable),
        }
        out.update({f"terms/{k}": v for k, v in self.terms.items()})
        out.update({f"losses/{k}": v for k, v in self.losses.items()})
        return out


class DivergedError(RuntimeError):
    """The PPO update turned non-finite (a loss, or the networks' parameters)."""


class TrainingFailed(RuntimeError):
    """Training stopped (e.g. a non-finite reward); ``records`` holds the epochs completed."""

    def __init__(self, reason: str, records: list[EpochRecord]) -> None:
        super().__init__(reason)
        self.reason = reason
        self.records = records


@torch.no_grad()
def normalize_values(data: TensorDictBase, norm: ValueNormalizer) -> None:
    """rl_games' ``prepare_dataset`` for ``normalize_value``, in place on ``data``.

    The statistics first take in the old values ``state_value`` and the targets
    ``value_target`` (both ``[..., 1]``, in return units, from GAE), then both are normalised
    with the updated statistics: the critic loss and its clipping work on that scale.
    """
    keys = ("state_value", "value_target")
    for k in keys:
        norm.update(data.get(k))
    for k in keys:
        data.set(k, norm.normalize(data.get(k)))


class _Denormalized(nn.Module):
    """``obs -> value`` in return units from a critic that predicts normalised values."""

    def __init__(self, value: nn.Module, norm: ValueNormalizer) -> None:
        super().__init__()
        self.value = value
        self.norm = norm

    def forward(self, obs: Tensor) -> Tensor:
        return self.norm.denormalize(self.value(obs))


class PPOTrainer:
    """PPO on one batched task under a swappable reward.

    The trainer owns the torchrl env stack (:func:`roska.rl.env.make_env`), a
    :class:`~roska.rl.collector.RolloutCollector` (torchrl's ``Collector``'s data, bit for bit) that
    keeps episodes running across epochs and acts with :attr:`actor` (a
    :class:`~roska.rl.actor_critic.GaussianActor`), ``GAE``, the PPO loss
    (:func:`roska.rl.update.clip_ppo_loss`: ``ClipPPOLoss``'s terms and rl_games' bounds loss)
    and Adam over :func:`~roska.rl.actor_critic.actor_critic_parameters`. With
    ``cfg.normalize_value`` the critic predicts normalised values: GAE sees them denormalised,
    the critic loss compares normalised predictions, old values and targets.

    Args:
        task: the batched task (its ``num_envs`` copies are the PPO batch's width).
        reward: the reward function to train on.
        cfg: PPO hyper-parameters.
        seed: seeds network init, the env copies and action sampling.
        logger: optional torchrl ``Logger``; every epoch's scalars are logged at ``frames``.
        log_prefix: prefix of the logged names (e.g. ``"round1/cand2/"``).
        on_epoch: called with every epoch's record (e.g. a worker's heartbeat).
        reward_max_step_ms: the reward's time limit per env step (0: none; see
            :class:`~roska.rl.transforms.RewardTransform`).
    """

    def __init__(
        self,
        task: BatchedTask,
        reward: RewardFunction,
        cfg: PPOConfig,
        seed: int = 0,
        logger: Any = None,
        log_prefix: str = "",
        on_epoch: Callable[[EpochRecord], None] | None = None,
        reward_max_step_ms: float = 0.0,
    ) -> None:
        cfg.validate()
        self.on_epoch = on_epoch
        self.cfg = cfg
        self.task = task
        self.seed = int(seed)
        self.logger = logger
        self.log_prefix = log_prefix
        torch.manual_seed(self.seed)
        task.seed(self.seed)
        self.env = make_env(
            task, reward, obs_norm=cfg.obs_norm, reward_max_step_ms=reward_max_step_ms
        )
        self.actor, self.critic = build_actor_critic(task.observation_dim, task.action_dim, cfg)
        self.value_norm = ValueNormalizer() if cfg.normalize_value else None
        value_net = (
            self.critic
            if self.value_norm is None
            else ValueOperator(_Denormalized(self.critic.module, self.value_norm), ["observation"])
        )
        self.advantage = GAE(
            gamma=cfg.gamma, lmbda=cfg.lmbda, value_network=value_net, average_gae=False
        )
        self.forward = ActorCriticForward(
            self.actor.net, self.critic.module, cfg.update_precision
        )
        self._params = actor_critic_parameters(self.actor, self.critic)
        self.lr = float(cfg.lr)
        self.optim = self._make_optim()
        self.frames_per_epoch = task.num_envs * cfg.horizon
        self.reward_norm = (
            ReturnNormalizer(task.num_envs, cfg.gamma) if cfg.normalize_reward else None
        )
        self.collector = RolloutCollector(self.env, self.actor, cfg.horizon)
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
        with torch_threads(1), torch.no_grad():
            return self.collector.rollout()

    def minibatch_size(self, frames: int) -> int:
        """Minibatch size for an epoch of ``frames`` frames (``num_minibatches`` or fixed)."""
        k = self.cfg.num_minibatches
        return max(1, frames // k) if k else min(self.cfg.minibatch_size, frames)

    @torch.no_grad()
    def prepare(self, data: TensorDictBase) -> None:
        """Rewards scaled and normalised, GAE, then (``normalize_value``) values normalised.

        Adds ``advantage``, ``value_target`` and ``state_value`` (the old values) to ``data
        [N, T]`` (see :func:`normalize_values`).
        """
        key = ("next", "reward")
        data.set(key, data.get(key) * self.cfg.reward_scale)
        if self.reward_norm is not None:
            r = data.get(key).squeeze(-1)
            done = data.get(("next", "done")).squeeze(-1)
            data.set(key, self.reward_norm(r, done).unsqueeze(-1))
        self.advantage(data)
        if self.value_norm is not None:
            normalize_values(data, self.value_norm)

    def update(self, data: TensorDictBase) -> dict[str, float]:
        """GAE and ``ppo_epochs`` passes of minibatch PPO over ``data``; mean losses.

        The loss is :func:`roska.rl.update.clip_ppo_loss` (``ClipPPOLoss``'s terms and the
        bounds loss, on the few tensors they read, with one actor-critic pass per minibatch);
        each mini-epoch visits the frames in the order of one ``torch.randperm``.
        """
        cfg = self.cfg
        with torch_threads(cfg.update_threads):
            self.prepare(data)
            full = UpdateBatch.from_data(data, LOG_PROB_KEY)
            n = len(full)
            mb = self.minibatch_size(n)
            sums: list[dict[str, Tensor]] = []
            clip = math.isfinite(cfg.max_grad_norm)
            for _ in range(cfg.ppo_epochs):
                for batch in full.permuted(torch.randperm(n)).minibatches(mb):
                    loc, scale, value = self.forward(batch.observation)
                    out = clip_ppo_loss(loc, scale, value, batch, cfg)
                    terms = [out[k] for k in LOSS_TERMS if k in out]
                    loss = sum(terms[1:], terms[0])
                    if not bool(torch.isfinite(loss)):  # before it reaches the parameters
                        bad = {k: float(out[k].detach()) for k in LOSS_TERMS if k in out}
                        raise DivergedError(
                            f"the PPO loss is non-finite ({', '.join(f'{k} = {v:.3g}' for k, v in bad.items())}):"
                            " the reward's values are too large or not finite for training"
                        )
                    self.optim.zero_grad(set_to_none=True)
                    loss.backward()
                    if clip:
                        nn.utils.clip_grad_norm_(self._params, cfg.max_grad_norm, foreach=True)
                    self.optim.step()
                    sums.append({k: out[k].detach() for k in LOGGED if k in out})
                # the mean KL of every minibatch so far in this update (not rl_games'
                # per-mini-epoch mean): the schedule roska's results were measured with
                kls = [s["kl_approx"] for s in sums]
                self._adapt_lr(float(torch.stack(kls).mean()) if kls else 0.0)
            if not all(bool(torch.isfinite(p).all()) for p in self._params):
                raise DivergedError("the policy's parameters became non-finite in the update")
        if not sums:
            return {}
        return {k: float(torch.stack([s[k] for s in sums]).mean()) for k in sums[0]}

    def _make_optim(self) -> torch.optim.Adam:
        # fused: one kernel for every parameter's Adam step (same update, ~2x faster on CPU)
        return torch.optim.Adam(self._params, lr=self.lr, fused=True)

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
                term), or the update diverged (a non-finite loss, checked before it reaches the
                parameters, or non-finite parameters); the records of the epochs completed
                before are attached, and the trainer is marked failed.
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
            try:
                losses = self.update(data)
            except DivergedError as err:
                self.failed = f"training diverged in epoch {self.epoch}: {err}"
                raise TrainingFailed(self.failed, records) from err
            t2 = time.perf_counter()
            self.frames += data.numel()
            rec = self._record(data, losses, lr, t1 - t0, t2 - t1, raw_reward)
            self.epoch += 1
            records.append(rec)
            if self.logger is not None:
                for k, v in rec.scalars().items():
                    self.logger.log_scalar(self.log_prefix + k, v, step=self.frames)
            if self.on_epoch is not None:
                self.on_epoch(rec)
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
        terms = reward_transform(self.env).terms_of(nxt.get("reward_terms"))
        return EpochRecord(
            epoch=self.epoch,
            frames=self.frames,
            task_score=float(nxt.get("task_score").mean()),
            episode_length=float(lengths.mean()) if lengths.numel() else float("nan"),
            reward=reward,
            terms={k: float(v.mean()) for k, v in terms.items()},
            losses=losses,
            lr=lr,
            collect_s=tc,
            update_s=tu,
            wall_s=tc + tu,
            unstable=int(nxt.get("unstable").sum()),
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
        """Actor, critic, observation/return/value statistics, optimiser and counters.

        ``actor`` and ``critic`` are the networks' state dicts (with a shared trunk, both hold
        it); ``obs_norm``, ``reward_norm`` and ``value_norm`` are ``{}`` where disabled.
        """

        def copy(module: nn.Module | None) -> dict[str, Tensor]:
            if module is None:
                return {}
            return {k: v.clone() for k, v in module.state_dict().items()}

        return {
            "actor": copy(self.actor),
            "critic": copy(self.critic),
            "obs_norm": copy(obs_norm_transform(self.env)),
            "reward_norm": copy(self.reward_norm),
            "value_norm": copy(self.value_norm),
            "optim": self.optim.state_dict(),
            "epoch": self.epoch,
            "frames": self.frames,
            "lr": self.lr,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Load a :meth:`state_dict`; without ``"optim"`` the optimiser starts afresh.

        Statistics missing from ``state`` (e.g. ``value_norm`` of a state without it) keep
        this trainer's.

        Raises:
            ValueError: ``state`` has value statistics but this trainer does not normalise
                values (its critic's outputs would be misread), or, with a shared trunk,
                ``actor`` and ``critic`` hold different trunks.
        """
        if state.get("value_norm") and self.value_norm is None:
            raise ValueError("state has value statistics but ppo.normalize_value is off")
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        actor = self.actor.state_dict()
        if any(not torch.equal(actor[k], v) for k, v in state["actor"].items()):
            raise ValueError("the shared trunk differs between the state's actor and critic")
        for module, key in (
            (obs_norm_transform(self.env), "obs_norm"),
            (self.reward_norm, "reward_norm"),
            (self.value_norm, "value_norm"),
        ):
            if module is not None and state.get(key):
                module.load_state_dict(state[key])
        self.lr = float(state.get("lr", self.cfg.lr)) if "optim" in state else float(self.cfg.lr)
        self.optim = self._make_optim()
        if "optim" in state:
            self.optim.load_state_dict(state["optim"])
        self.epoch = int(state.get("epoch", 0))
        self.frames = int(state.get("frames", 0))

    def resume_state(self) -> dict[str, Any]:
        """:meth:`state_dict` plus what the next epoch depends on: a checkpoint to resume from.

        Besides the policy, statistics, optimiser and counters: the task's state
        (:meth:`~roska.envs.base.BatchedTask.state_dict`: every copy's physics, episode
        counters and reset generators), the collector's carried step (the observation the next
        action is drawn from, step counts, trajectory ids) and torch's random state (action
        noise, minibatch order). A trainer built as this one was (same task, reward and
        config), loaded with it by :meth:`load_resume_state`, trains the next epochs exactly
        as this one would: the same records, bit for bit, bar the timings.
        """
        trainer = self.state_dict()
        trainer["optim"] = copy.deepcopy(trainer["optim"])  # a snapshot, not Adam's live moments
        return {
            "trainer": trainer,
            "task": self.task.state_dict(),
            **self.collector.state_dict(),  # carrier, carrier_batch, traj_pool
            "torch_rng": torch.get_rng_state(),
        }

    def load_resume_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`resume_state` (of a trainer built with the same arguments).

        Raises:
            ValueError: the state is another task's or configuration's (see
                :meth:`~roska.envs.base.BatchedTask.load_state_dict`), or its carried step does
                not fit this env.
        """
        collector = {k: state[k] for k in ("carrier", "carrier_batch", "traj_pool")}
        self.collector.check_state(collector)
        self.task.load_state_dict(state["task"])
        self.load_state_dict(state["trainer"])
        self.collector.load_state_dict(collector)
        torch.set_rng_state(state["torch_rng"])

    def save(self, path: str | os.PathLike) -> None:
        """Write the state to ``path`` (atomically: a killed run never leaves half a file)."""
        path = os.fspath(path)
        tmp = path + ".tmp"
        torch.save(self.state_dict(), tmp)
        os.replace(tmp, path)

    def load(self, path: str | os.PathLike) -> None:
        self.load_state_dict(torch.load(os.fspath(path), weights_only=False))

    def close(self) -> None:
        """Release the trainer's resources (nothing is held open today; kept for callers)."""
