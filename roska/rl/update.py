"""The PPO update's fast path: torchrl's ``ClipPPOLoss`` arithmetic on plain tensors.

``ClipPPOLoss`` on a minibatch TensorDict spends about half of the update's time outside the
arithmetic (indexing every key of the epoch's TensorDict, rebuilding TensorDicts, dispatching
through the actor and critic modules, and running a shared trunk twice). This module does the
same computation without that:

* :class:`UpdateBatch` takes the few tensors the loss reads out of the epoch's data once;
  each mini-epoch gathers them in its permuted order once, and minibatches are contiguous views;
* :class:`ActorCriticForward` runs the policy mean, its scale and the value in one pass, the
  trunk once where the actor and critic share it;
* :func:`clip_ppo_loss` is ``ClipPPOLoss``'s loss (as :func:`roska.rl.trainer.make_loss`
  configures it: clipped objective, per-minibatch advantage standardisation, l2 critic loss with
  optional value clipping, optional entropy bonus, rl_games' bounds loss) on those tensors.

A test holds :func:`clip_ppo_loss`'s terms and gradients equal to ``ClipPPOLoss``'s on the same
batch, to float tolerance.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Iterator

import torch
from tensordict import TensorDictBase
from torch import Tensor, nn

#: ``ClipPPOLoss``'s advantage standardisation floor (torchrl: float32 resolution).
ADV_EPS = float(torch.finfo(torch.float).resolution)
_HALF_LOG_2PI = math.log(math.sqrt(2 * math.pi))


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
    def from_data(cls, data: TensorDictBase, log_prob_key: str = "action_log_prob") -> UpdateBatch:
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

    def permuted(self, perm: Tensor) -> UpdateBatch:
        """All fields gathered in the order ``perm [B]`` (one gather per field)."""
        return UpdateBatch(*(x.index_select(0, perm) for x in dataclasses.astuple(self)))

    def minibatches(self, size: int) -> Iterator[UpdateBatch]:
        """Consecutive views of ``size`` rows (a last partial minibatch is dropped)."""
        fields = dataclasses.astuple(self)
        for start in range(0, len(self) - size + 1, size):
            yield UpdateBatch(*(x[start : start + size] for x in fields))


class ActorCriticForward:
    """``obs -> (loc, scale, value)`` in one pass over the trainer's networks.

    Args:
        policy_net: the actor's ``_GaussianPolicyNet`` (``mlp`` and ``log_std``).
        value_net: the critic's network (``obs -> [B, 1]``).

    With a shared trunk (``policy_net.mlp`` and ``value_net`` both ``Sequential(trunk,
    head)`` over the same trunk module), the trunk runs once for both heads.
    """

    def __init__(self, policy_net: nn.Module, value_net: nn.Module) -> None:
        self.log_std = policy_net.log_std
        mlp = policy_net.mlp
        shared = (
            isinstance(mlp, nn.Sequential)
            and isinstance(value_net, nn.Sequential)
            and len(mlp) == 2
            and len(value_net) == 2
            and mlp[0] is value_net[0]
        )
        self.shared = shared
        if shared:
            self.trunk, self.heads = mlp[0], (mlp[1], value_net[1])
        else:
            self.trunk, self.heads = nn.Identity(), (mlp, value_net)

    def __call__(self, obs: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        h = self.trunk(obs)
        loc = self.heads[0](h)
        value = self.heads[1](h)
        scale = self.log_std.clamp(-5.0, 2.0).exp().expand_as(loc)
        return loc, scale, value


@functools.lru_cache(maxsize=8)
def _clip_bounds(clip_epsilon: float) -> tuple[float, float, float]:
    """``(log(1 - eps), log(1 + eps), eps)`` with ``eps`` rounded to float32, as
    ``ClipPPOLoss`` computes them from its float32 buffer (once per value, not per minibatch)."""
    eps = torch.tensor(clip_epsilon)
    return float((-eps).log1p()), float(eps.log1p()), float(eps)


def normal_log_prob(x: Tensor, loc: Tensor, scale: Tensor) -> Tensor:
    """``log N(x; loc, scale)`` summed over the last dimension ``[..., A] -> [...]`` (as
    ``torch.distributions.Normal`` computes it, inside torchrl's ``IndependentNormal``)."""
    return (-((x - loc) ** 2) / (2 * scale**2) - scale.log() - _HALF_LOG_2PI).sum(-1)


def clip_ppo_loss(
    loc: Tensor,
    scale: Tensor,
    value: Tensor,
    batch: UpdateBatch,
    *,
    clip_epsilon: float,
    critic_coeff: float,
    clip_value: bool = False,
    entropy_coeff: float = 0.0,
    bounds_coef: float = 0.0,
    bound: float = 1.1,
) -> dict[str, Tensor]:
    """``ClipPPOLoss``'s terms for one minibatch.

    Args:
        loc, scale: the current policy's mean and standard deviation ``[B, A]``.
        value: the current critic's prediction ``[B, 1]``.
        batch: the minibatch.
        clip_epsilon: the ratio clip (and value clip, with ``clip_value``).
        critic_coeff: weight of the l2 value error.
        clip_value: clip the value prediction to ``state_value +- clip_epsilon``.
        entropy_coeff: weight of the entropy bonus (0: none).
        bounds_coef: weight of the bounds loss on ``loc`` (0: none).
        bound: the bounds loss's soft bound.

    Returns:
        ``loss_objective``, ``loss_critic`` and, where enabled, ``loss_entropy`` and
        ``loss_bounds`` (scalars with gradients); ``kl_approx``, ``clip_fraction`` and, with
        ``clip_value``, ``value_clip_fraction`` (detached scalars).
    """
    adv = batch.advantage
    if adv.numel() > 1:
        adv = (adv - adv.mean()) / adv.std().clamp_min(ADV_EPS)
    log_prob = normal_log_prob(batch.action, loc, scale)
    log_weight = (log_prob - batch.log_prob).unsqueeze(-1)
    low, high, c = _clip_bounds(clip_epsilon)
    log_weight_clip = log_weight.clamp(low, high)
    gain = torch.minimum(log_weight.exp() * adv, log_weight_clip.exp() * adv)
    out = {"loss_objective": -gain.mean()}
    with torch.no_grad():
        out["kl_approx"] = (batch.log_prob - log_prob).mean()
        out["clip_fraction"] = (log_weight_clip != log_weight).float().mean()
    if entropy_coeff > 0:
        entropy = (0.5 + _HALF_LOG_2PI + scale.log()).sum(-1)
        out["loss_entropy"] = -entropy_coeff * entropy.mean()
    error = (batch.value_target - value) ** 2
    if clip_value:
        delta = value - batch.state_value
        clipped = delta.clamp(-c, c)
        with torch.no_grad():
            out["value_clip_fraction"] = (delta != clipped).float().mean()
        error = torch.maximum(error, (batch.value_target - (batch.state_value + clipped)) ** 2)
    out["loss_critic"] = critic_coeff * error.mean()
    if bounds_coef > 0:
        out["loss_bounds"] = bounds_coef * (loc.abs() - bound).clamp(min=0.0).pow(2).sum(-1).mean()
    return out
