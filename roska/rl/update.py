"""The PPO update: the clipped PPO loss on plain tensors, its batches and its forward pass.

torchrl's ``ClipPPOLoss`` on a minibatch TensorDict spends about half of the update's time
outside the arithmetic (indexing every key of the epoch's TensorDict, rebuilding TensorDicts,
dispatching through the actor and critic modules, and running a shared trunk twice). This module
computes the same loss without that:

* :class:`UpdateBatch` takes the few tensors the loss reads out of the epoch's data once;
  each mini-epoch gathers them in its permuted order once, and minibatches are contiguous views;
* :class:`ActorCriticForward` runs the policy mean, its scale and the value in one pass, the
  trunk once where the actor and critic share it (its matrix products in bfloat16 with
  ``ppo.update_precision=bfloat16``);
* :func:`clip_ppo_loss` is the trainer's loss: ``ClipPPOLoss``'s terms (clipped objective,
  per-minibatch advantage standardisation, l2 critic loss with optional value clipping,
  optional entropy bonus) plus rl_games' :func:`bounds_loss`, as :class:`~roska.config.PPOConfig`
  sets them.

Tests hold :func:`clip_ppo_loss`'s terms and gradients equal to torchrl's ``ClipPPOLoss`` on
the same batch (to float tolerance), and its terms to hand-computed values; in bfloat16, the
terms within 2 % of float32's on the same batch, the gradient's cosine with float32's above
0.999 and its norm within 2 %.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
from collections.abc import Iterator
from pathlib import Path

import torch
from tensordict import TensorDictBase
from torch import Tensor, nn

from roska.config import UPDATE_PRECISIONS, PPOConfig
from roska.rl.actor_critic import LOG_PROB_KEY, GaussianPolicyNet, normal_entropy, normal_log_prob

#: ``ClipPPOLoss``'s advantage standardisation floor (torchrl: float32 resolution).
ADV_EPS = float(torch.finfo(torch.float).resolution)
#: rl_games' soft bound on the action mean (actions are clipped to [-1, 1]).
SOFT_BOUND = 1.1


@dataclasses.dataclass
class UpdateBatch:
    """The tensors the PPO loss reads, flat over an epoch's frames.

    Attributes:
        observation: ``[B, obs]`` (normalised, as the policy saw it).
        action: ``[B, A]`` the sampled actions.
        log_prob: ``[B]`` their log-probability under the collecting policy.
        advantage: ``[B, 1]`` GAE advantages.
        value_target: ``[B, 1]`` value targets (normalised with ``normalize_value``).
        state_value: ``[B, 1]`` the collecting critic's values (same scale as the targets).
    """

    observation: Tensor
    action: Tensor
    log_prob: Tensor
    advantage: Tensor
    value_target: Tensor
    state_value: Tensor

    @classmethod
    def from_data(cls, data: TensorDictBase, log_prob_key: str = LOG_PROB_KEY) -> UpdateBatch:
        """Read the loss's inputs out of prepared epoch data ``[N, T]`` (after GAE)."""
        n = data.numel()

        def get(key: str, width: int | None) -> Tensor:
            x = data.get(key).detach()
            return x.reshape(n) if width is None else x.reshape(n, width)

        obs = data.get("observation")
        act = data.get("action")
        return cls(
            observation=get("observation", obs.shape[-1]),
            action=get("action", act.shape[-1]),
            log_prob=get(log_prob_key, None),
            advantage=get("advantage", 1),
            value_target=get("value_target", 1),
            state_value=get("state_value", 1),
        )

    def __len__(self) -> int:
        return self.observation.shape[0]

    def fields(self) -> tuple[Tensor, ...]:
        """The tensors themselves, in field order (``dataclasses.astuple`` would deep-copy
        each of them: a clone of the epoch's data per call)."""
        return (self.observation, self.action, self.log_prob, self.advantage,
                self.value_target, self.state_value)

    def permuted(self, perm: Tensor) -> UpdateBatch:
        """All fields gathered in the order ``perm [B]`` (one gather per field)."""
        return UpdateBatch(*(x.index_select(0, perm) for x in self.fields()))

    def minibatches(self, size: int) -> Iterator[UpdateBatch]:
        """Consecutive views of ``size`` rows (a last partial minibatch is dropped)."""
        fields = self.fields()
        for start in range(0, len(self) - size + 1, size):
            yield UpdateBatch(*(x[start : start + size] for x in fields))


#: the CPU flags (Linux ``/proc/cpuinfo``) of native bfloat16 matrix products
BF16_FLAGS = ("avx512_bf16", "amx_bf16")


def native_bfloat16(cpuinfo: str | Path = "/proc/cpuinfo") -> bool | None:
    """Whether this CPU multiplies bfloat16 matrices natively (``None``: cannot tell).

    oneDNN, which runs torch's bfloat16 matrix products on CPU, uses AVX512_BF16 or AMX where
    the CPU has them and converts to float32 and back where it has not (then bfloat16 is
    slower than float32).

    Args:
        cpuinfo: the file listing the CPU's ``flags`` (not there, as off Linux: ``None``).
    """
    try:
        text = Path(cpuinfo).read_text(errors="replace")
    except OSError:
        return None
    flags = {f for line in text.splitlines() if line.startswith("flags") for f in line.split()}
    if not flags:
        return None
    return any(f in flags for f in BF16_FLAGS)


class ActorCriticForward:
    """``obs -> (loc, scale, value)`` in one pass over the trainer's networks.

    Args:
        policy_net: the actor's network (``mlp`` and ``log_std``).
        value_net: the critic's network (``obs -> [B, 1]``).
        precision: ``float32``, or ``bfloat16``: the pass (and so its backward) runs under
            ``torch.autocast("cpu", torch.bfloat16)``, which computes the matrix products in
            bfloat16 from float32 parameters; ``loc`` and ``value`` are returned as float32,
            so everything after them (the loss, Adam) is float32.

    With a shared trunk (``policy_net.mlp`` and ``value_net`` both ``Sequential(trunk,
    head)`` over the same trunk module), the trunk runs once for both heads.
    """

    def __init__(
        self, policy_net: GaussianPolicyNet, value_net: nn.Module, precision: str = "float32"
    ) -> None:
        if precision not in UPDATE_PRECISIONS:
            raise ValueError(f"precision must be one of {UPDATE_PRECISIONS}, got {precision!r}")
        self.bf16 = precision == "bfloat16"
        self.policy_net = policy_net
        mlp = policy_net.mlp
        self.trunk: nn.Module = nn.Identity()
        self.heads: tuple[nn.Module, nn.Module] = (mlp, value_net)
        self.shared = (
            isinstance(mlp, nn.Sequential)
            and isinstance(value_net, nn.Sequential)
            and len(mlp) == 2
            and len(value_net) == 2
            and mlp[0] is value_net[0]
        )
        if self.shared:
            assert isinstance(mlp, nn.Sequential) and isinstance(value_net, nn.Sequential)
            self.trunk, self.heads = mlp[0], (mlp[1], value_net[1])

    def __call__(self, obs: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        """``obs [B, O] -> (loc [B, A], scale [B, A], value [B, 1])``, all float32."""
        cast = (
            torch.autocast("cpu", dtype=torch.bfloat16) if self.bf16 else contextlib.nullcontext()
        )
        with cast:
            h = self.trunk(obs)
            loc = self.heads[0](h)
            value = self.heads[1](h)
        if self.bf16:
            loc, value = loc.float(), value.float()
        return loc, self.policy_net.scale(loc), value


@functools.lru_cache(maxsize=8)
def _clip_bounds(clip_epsilon: float) -> tuple[float, float, float]:
    """``(log(1 - eps), log(1 + eps), eps)`` with ``eps`` rounded to float32, as
    ``ClipPPOLoss`` computes them from its float32 buffer (once per value, not per minibatch)."""
    eps = torch.tensor(clip_epsilon)
    return float((-eps).log1p()), float(eps.log1p()), float(eps)


def bounds_loss(loc: Tensor, bound: float = SOFT_BOUND) -> Tensor:
    """rl_games' bounds loss on the action mean.

    ``mean_B sum_A (relu(loc - b)^2 + relu(-b - loc)^2)``, computed as
    ``mean_B sum_A relu(|loc| - b)^2`` (the same value: at most one side is positive).

    Args:
        loc: action means ``[B, A]``.
        bound: the soft bound ``b``.

    Returns:
        A scalar.
    """
    return (loc.abs() - bound).clamp(min=0.0).pow(2).sum(-1).mean()


def clip_ppo_loss(
    loc: Tensor, scale: Tensor, value: Tensor, batch: UpdateBatch, cfg: PPOConfig
) -> dict[str, Tensor]:
    """The PPO loss of one minibatch, term by term (their sum is what the update descends).

    With ``r = exp(log pi(a|s) - log pi_old(a|s))``, advantages standardised over the minibatch
    ``A = (adv - mean adv) / max(std adv, ADV_EPS)`` (unbiased std; left as they are for a
    single row) and ``eps = cfg.clip_epsilon``:

    * ``loss_objective = -mean(min(r A, clip(r, 1 - eps, 1 + eps) A))``;
    * ``loss_critic = cfg.critic_coeff * mean((V_target - V)^2)``; with ``cfg.clip_value`` the
      larger of that error and ``(V_target - (V_old + clip(V - V_old, -eps, eps)))^2``;
    * ``loss_entropy = -cfg.entropy_coeff * mean(H[pi(.|s)])`` where ``entropy_coeff > 0``;
    * ``loss_bounds = cfg.bounds_loss_coef *`` :func:`bounds_loss` ``(loc)`` where
      ``bounds_loss_coef > 0``.

    These are torchrl's ``ClipPPOLoss`` terms (l2 critic loss, ``normalize_advantage=True``,
    the clip bounds in float32) plus rl_games' bounds loss.

    Args:
        loc, scale: the current policy's mean and standard deviation ``[B, A]``.
        value: the current critic's prediction ``[B, 1]``.
        batch: the minibatch (``B`` rows).
        cfg: the PPO settings (``clip_epsilon``, ``critic_coeff``, ``clip_value``,
            ``entropy_coeff``, ``bounds_loss_coef``).

    Returns:
        ``loss_objective``, ``loss_critic`` and, where enabled, ``loss_entropy`` and
        ``loss_bounds`` (scalars with gradients); ``kl_approx`` (``mean(log pi_old - log pi)``),
        ``clip_fraction`` and, with ``clip_value``, ``value_clip_fraction`` (detached scalars).
    """
    adv = batch.advantage
    if adv.numel() > 1:
        adv = (adv - adv.mean()) / adv.std().clamp_min(ADV_EPS)
    log_prob = normal_log_prob(batch.action, loc, scale)
    log_weight = (log_prob - batch.log_prob).unsqueeze(-1)
    low, high, c = _clip_bounds(cfg.clip_epsilon)
    log_weight_clip = log_weight.clamp(low, high)
    gain = torch.minimum(log_weight.exp() * adv, log_weight_clip.exp() * adv)
    out = {"loss_objective": -gain.mean()}
    with torch.no_grad():
        out["kl_approx"] = (batch.log_prob - log_prob).mean()
        out["clip_fraction"] = (log_weight_clip != log_weight).float().mean()
    if cfg.entropy_coeff > 0:
        out["loss_entropy"] = -cfg.entropy_coeff * normal_entropy(scale).mean()
    error = (batch.value_target - value) ** 2
    if cfg.clip_value:
        delta = value - batch.state_value
        clipped = delta.clamp(-c, c)
        with torch.no_grad():
            out["value_clip_fraction"] = (delta != clipped).float().mean()
        error = torch.maximum(error, (batch.value_target - (batch.state_value + clipped)) ** 2)
    out["loss_critic"] = cfg.critic_coeff * error.mean()
    if cfg.bounds_loss_coef > 0:
        out["loss_bounds"] = cfg.bounds_loss_coef * bounds_loss(loc)
    return out
