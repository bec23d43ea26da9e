"""The policy and value networks, the Gaussian actor that samples actions, and the one way to
rebuild a policy from a saved state.

* :class:`GaussianPolicyNet`: ``obs [B, O] -> (loc [B, A], scale [B, A])``, an MLP mean and a
  state-independent standard deviation ``exp(clamp(log_std, LOG_STD_MIN, LOG_STD_MAX))``
  (:meth:`GaussianPolicyNet.scale`, the only place the clamp is written).
* :class:`GaussianActor`: the actor the collector and the trainer's own rollouts act with; its
  :meth:`~GaussianActor.sample` is roska's only action sampler (one ``torch.normal`` draw, the
  same draw and log-density as torchrl's ``ProbabilisticActor`` over ``IndependentNormal``,
  which a test holds it to).
* :func:`build_actor_critic`: the actor and the critic as :class:`~roska.config.PPOConfig`
  shapes them (separate MLPs, or a shared trunk).
* :func:`policy_from_state` and :class:`DeterministicPolicy`: a trainer state's actor and
  observation normaliser rebuilt, the policy acting by its mean; used by the held-out evaluation
  (:mod:`roska.rl.evaluate`) and by policy files (:mod:`roska.rl.checkpoint`) alike.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, cast

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import Tensor, nn
from torchrl.envs.utils import ExplorationType, exploration_type
from torchrl.modules import ValueOperator

from roska.config import PPOConfig
from roska.rl.transforms import RunningObsNorm

ACTIVATIONS: dict[str, type[nn.Module]] = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh}
#: bounds of the policy's log standard deviation (clamped before ``exp``)
LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0
#: the TensorDict key of the collecting policy's log-probability of its action
LOG_PROB_KEY = "action_log_prob"
#: exploration types under which the actor acts by its mean (torchrl's deterministic sample)
_DETERMINISTIC = (ExplorationType.DETERMINISTIC, ExplorationType.MODE, ExplorationType.MEAN)
_HALF_LOG_2PI = math.log(math.sqrt(2 * math.pi))


def normal_log_prob(x: Tensor, loc: Tensor, scale: Tensor) -> Tensor:
    """Log-density of a diagonal Gaussian, summed over the action dimension.

    ``sum_a [-(x_a - loc_a)^2 / (2 scale_a^2) - log scale_a - log sqrt(2 pi)]``, written as
    ``torch.distributions.Normal.log_prob`` writes it (inside torchrl's ``IndependentNormal``),
    so the values are the same to the bit.

    Args:
        x: points ``[..., A]``.
        loc: means ``[..., A]``.
        scale: standard deviations ``[..., A]``.

    Returns:
        ``[...]``.
    """
    return (-((x - loc) ** 2) / (2 * scale**2) - scale.log() - _HALF_LOG_2PI).sum(-1)


def normal_entropy(scale: Tensor) -> Tensor:
    """Entropy of a diagonal Gaussian, ``sum_a (1/2 + log sqrt(2 pi) + log scale_a)``.

    Args:
        scale: standard deviations ``[..., A]``.

    Returns:
        ``[...]``.
    """
    return (0.5 + _HALF_LOG_2PI + scale.log()).sum(-1)


class GaussianPolicyNet(nn.Module):
    """MLP mean and a state-independent log standard deviation.

    Args:
        mlp: ``obs [B, O] -> loc [B, A]``.
        action_dim: ``A``.
        init_log_std: the initial ``log_std`` of every action dimension.

    Attributes:
        mlp: the mean network.
        log_std: ``[A]``, clamped to ``[LOG_STD_MIN, LOG_STD_MAX]`` where used.
    """

    def __init__(self, mlp: nn.Module, action_dim: int, init_log_std: float) -> None:
        super().__init__()
        self.mlp = mlp
        self.log_std = nn.Parameter(torch.full((action_dim,), float(init_log_std)))

    def scale(self, loc: Tensor) -> Tensor:
        """``exp(clamp(log_std, LOG_STD_MIN, LOG_STD_MAX))`` expanded to ``loc``'s shape
        ``[..., A]`` (the one rule for the policy's standard deviation)."""
        return self.log_std.clamp(LOG_STD_MIN, LOG_STD_MAX).exp().expand_as(loc)

    def forward(self, obs: Tensor) -> tuple[Tensor, Tensor]:
        """``obs [B, O] -> (loc [B, A], scale [B, A])``."""
        loc = self.mlp(obs)
        return loc, self.scale(loc)


class _Slot(nn.Module):
    """Holds ``module``: keeps the policy's parameters at the state-dict path
    ``module.0.module.*`` that torchrl's ``ProbabilisticActor`` gave them, so that checkpoints
    written with it load (and fuse with fresh initialisations) unchanged."""

    def __init__(self, module: nn.Module) -> None:
        super().__init__()
        self.module = module


class GaussianActor(TensorDictModuleBase):
    """The policy as a torchrl actor: ``observation -> action, action_log_prob``.

    Under torchrl's ``RANDOM`` exploration (and when none is set) the action is one draw of
    :meth:`sample`; under ``DETERMINISTIC``, ``MODE`` or ``MEAN`` it is the mean. The entries are
    written into the input TensorDict in place (a ``TensorDictModule`` spends more time on its key
    handling than the network on a step of 32 copies). Its state dict is
    ``module.0.module.{log_std, mlp...}``, as the trainer's checkpoints have always held it.

    Args:
        net: the policy network.
    """

    def __init__(self, net: GaussianPolicyNet) -> None:
        super().__init__()
        self.module = nn.ModuleList([_Slot(net)])
        self.in_keys = ["observation"]
        self.out_keys = ["action", LOG_PROB_KEY]

    @property
    def net(self) -> GaussianPolicyNet:
        """The policy network (``obs -> (loc, scale)``)."""
        return cast(GaussianPolicyNet, self.module[0].module)

    def sample(self, obs: Tensor) -> tuple[Tensor, Tensor]:
        """One action from the policy's Gaussian and its log-density (roska's only sampler).

        ``action = torch.normal(loc, scale)``, the draw ``IndependentNormal(loc, scale).sample()``
        makes under the same random state.

        Args:
            obs: observations ``[B, O]``.

        Returns:
            ``(action [B, A], log_prob [B])``.
        """
        loc, scale = self.net(obs)
        action = torch.normal(loc, scale)
        return action, normal_log_prob(action, loc, scale)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = tensordict.get("observation")
        if exploration_type() in _DETERMINISTIC:
            loc, scale = self.net(obs)
            action, log_prob = loc, normal_log_prob(loc, loc, scale)
        else:
            action, log_prob = self.sample(obs)
        tensordict.set("action", action)
        tensordict.set(LOG_PROB_KEY, log_prob)
        return tensordict


def _linear(in_dim: int, out_dim: int, gain: float) -> nn.Linear:
    lin = nn.Linear(in_dim, out_dim)
    nn.init.orthogonal_(lin.weight, gain)
    nn.init.zeros_(lin.bias)
    return lin


def _hidden_layers(in_dim: int, hidden: list[int], activation: str) -> list[nn.Module]:
    if activation not in ACTIVATIONS:
        raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}, got {activation!r}")
    dims = [in_dim, *hidden]
    layers: list[nn.Module] = []
    for d, h in zip(dims[:-1], dims[1:], strict=True):
        layers += [_linear(d, h, math.sqrt(2)), ACTIVATIONS[activation]()]
    return layers


def mlp(in_dim: int, hidden: list[int], out_dim: int, activation: str, out_gain: float) -> nn.Sequential:
    """Orthogonally initialised MLP ``in_dim -> hidden... -> out_dim``."""
    layers = _hidden_layers(in_dim, hidden, activation)
    return nn.Sequential(*layers, _linear(hidden[-1] if hidden else in_dim, out_dim, out_gain))


def _bodies(obs_dim: int, action_dim: int, cfg: PPOConfig) -> tuple[nn.Module, nn.Module]:
    """Networks ``obs [B, obs_dim] -> mean [B, action_dim]`` and ``obs -> value [B, 1]``.

    With ``cfg.shared_trunk`` both are ``Sequential(trunk, head)`` over the same trunk module
    (rl_games' ``separate: False``); otherwise two MLPs (``actor_hidden``, ``critic_hidden``).
    """
    if not cfg.shared_trunk:
        policy = mlp(obs_dim, list(cfg.actor_hidden), action_dim, cfg.activation, 0.01)
        value = mlp(obs_dim, list(cfg.critic_hidden), 1, cfg.activation, 1.0)
        return policy, value
    trunk = nn.Sequential(*_hidden_layers(obs_dim, list(cfg.actor_hidden), cfg.activation))
    width = cfg.actor_hidden[-1]
    return (
        nn.Sequential(trunk, _linear(width, action_dim, 0.01)),
        nn.Sequential(trunk, _linear(width, 1, 1.0)),
    )


def build_actor_critic(
    obs_dim: int, action_dim: int, cfg: PPOConfig
) -> tuple[GaussianActor, ValueOperator]:
    """Gaussian actor (``observation -> action, action_log_prob``) and critic
    (``observation -> state_value [B, 1]``).

    With ``cfg.shared_trunk`` the two share their trunk's parameters: each one's
    ``state_dict`` holds the trunk (fusing both alike keeps them equal).
    """
    policy, value = _bodies(obs_dim, action_dim, cfg)
    actor = GaussianActor(GaussianPolicyNet(policy, action_dim, cfg.init_log_std))
    critic = ValueOperator(value, in_keys=["observation"])
    return actor, critic


def actor_critic_parameters(actor: GaussianActor, critic: ValueOperator) -> list[nn.Parameter]:
    """The parameters PPO updates: the actor's, then those of the critic that are its own (a
    shared trunk once), each in its module's order (the optimiser's order)."""
    params = list(actor.parameters())
    seen = {id(p) for p in params}
    return params + [p for p in critic.parameters() if id(p) not in seen]


def policy_from_state(
    state: Mapping[str, Any],
    obs_dim: int,
    action_dim: int,
    ppo: PPOConfig,
    obs_norm: Mapping[str, float] | None = None,
) -> tuple[GaussianActor, RunningObsNorm | None]:
    """Rebuild a trainer state's actor and observation normaliser (the one policy loader).

    Args:
        state: a trainer state (:meth:`~roska.rl.trainer.PPOTrainer.state_dict`) or a policy
            file's entries: ``actor`` and, where trained with it, ``obs_norm`` (``{}``: none).
        obs_dim, action_dim: the task's sizes.
        ppo: the PPO config it was trained with (its network shapes).
        obs_norm: :class:`~roska.rl.transforms.RunningObsNorm`'s settings (``clip``, ``eps``:
            a policy file's ``meta["obs_norm"]``); ``None``: its defaults, which the trainer
            uses.

    Returns:
        ``(actor, norm)``: the actor with its weights, in eval mode, and the normaliser with
        its statistics (``None`` where the state has none).

    Raises:
        KeyError, RuntimeError, TypeError, ValueError: the state does not fit ``ppo``'s
            networks or the sizes (missing or mis-shaped entries, unknown settings).
    """
    actor, _ = build_actor_critic(obs_dim, action_dim, ppo)
    actor.load_state_dict(state["actor"])
    actor.eval()
    norm = None
    if state.get("obs_norm"):
        norm = RunningObsNorm(obs_dim, **dict(obs_norm or {}))
        norm.load_state_dict(state["obs_norm"])
    return actor, norm


class DeterministicPolicy:
    """A saved policy as ``obs [N, O] -> action [N, A]``: normalise, the mean, clip to
    ``[-1, 1]``.

    The mean comes straight from the network (the deterministic action, equal to torchrl's
    ``DETERMINISTIC`` sample, without the distribution modules' per-call cost).

    Args:
        state, obs_dim, action_dim, ppo, obs_norm: as for :func:`policy_from_state`.

    Attributes:
        actor: the rebuilt actor.
        net: its policy network.
        norm: the observation normaliser (``None``: trained without).
    """

    def __init__(
        self,
        state: Mapping[str, Any],
        obs_dim: int,
        action_dim: int,
        ppo: PPOConfig,
        obs_norm: Mapping[str, float] | None = None,
    ) -> None:
        self.actor, self.norm = policy_from_state(state, obs_dim, action_dim, ppo, obs_norm)
        self.net = self.actor.net

    @torch.no_grad()
    def __call__(self, obs: Tensor) -> Tensor:
        x = self.norm.normalize(obs) if self.norm is not None else obs
        loc, _ = self.net(x)
        return loc.clamp(-1.0, 1.0)
