"""torchrl transforms of roska's env stack (the hot-swappable reward slot, observation norm) and
the running normalisers of rewards and values."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Transform
from torchrl.modules import ValueNorm

from roska.envs.base import BatchedTask


class RewardFunction(Protocol):
    """A reward over the reward-input state.

    Called with ``{name: tensor [N, ...] or float}`` (the task's reward-input state, plus
    ``task_score [N]``), returns ``(total [N], {term: [N]})``.
    """

    name: str

    def __call__(
        self, state: Mapping[str, Any]
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]: ...


class RewardFailure(RuntimeError):
    """A reward failed during training (raised, or returned something unusable)."""


class NonFiniteRewardError(RewardFailure):
    """A reward produced NaN or inf during training; the message says which part and how often."""


class RewardTransform(Transform):
    """Computes ``reward`` and ``("reward_terms", name)`` from ``("reward_state", name)``.

    The reward function can be swapped between epochs with :meth:`set_reward`, without rebuilding
    env or collector. Non-finite values raise :class:`NonFiniteRewardError` naming the term.

    Args:
        reward: the initial reward function.
        task: the task whose unbatched constants (joint limits, ``dt``...) complete the state.
    """

    def __init__(self, reward: RewardFunction, task: BatchedTask) -> None:
        super().__init__(in_keys=[], out_keys=["reward"])
        state = task.reward_state
        self._constants = {
            k: state[k]
            for k, s in task.reward_state_spec.items()
            if s.kind == "float" or not s.batched
        }
        self._num_envs = task.num_envs
        self._task = task
        self.reward = reward
        self.term_names = self._probe_terms(reward)

    def _probe_terms(self, reward: RewardFunction) -> list[str]:
        state = dict(self._task.reward_state)
        state["task_score"] = torch.zeros(self._num_envs)
        state["step_score"] = torch.zeros(self._num_envs)
        _, terms = reward(state)
        return list(terms)

    def set_reward(self, reward: RewardFunction) -> None:
        """Swap in ``reward`` (takes effect at the next env step)."""
        names = self._probe_terms(reward)
        self.reward = reward
        if names != self.term_names:
            self.term_names = names
            if self.parent is not None:
                self.parent.empty_cache()

    def state_of(self, next_td: TensorDictBase) -> dict[str, Any]:
        """The reward function's input mapping for a (next-step) tensordict."""
        state: dict[str, Any] = dict(next_td.get("reward_state").items())
        state.update(self._constants)
        state["task_score"] = next_td.get("task_score").reshape(next_td.batch_size)
        state["step_score"] = next_td.get("step_score").reshape(next_td.batch_size)
        return state

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        try:
            total, terms = self.reward(self.state_of(next_tensordict))
        except Exception as err:
            raise RewardFailure(
                f"reward {self.reward.name!r} raised {type(err).__name__}: {err}"
            ) from err
        finite = bool(torch.isfinite(total).all()) and all(
            bool(torch.isfinite(v).all()) for v in terms.values()
        )
        if not finite:
            bad = {k: int((~torch.isfinite(v)).sum()) for k, v in terms.items()}
            bad = {k: v for k, v in bad.items() if v}
            raise NonFiniteRewardError(
                f"reward {self.reward.name!r} is non-finite in "
                f"{int((~torch.isfinite(total)).sum())} of {total.numel()} copies"
                + (f"; non-finite terms: {bad}" if bad else "")
            )
        bs = next_tensordict.batch_size
        next_tensordict.set("reward", total.reshape(*bs, 1).to(torch.float32))
        next_tensordict.set(
            "reward_terms",
            TensorDict(
                {k: v.reshape(bs).to(torch.float32) for k, v in terms.items()}, batch_size=bs
            ),
        )
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        bs = tensordict_reset.batch_size
        tensordict_reset.set(
            "reward_terms",
            TensorDict({k: torch.zeros(bs) for k in self.term_names}, batch_size=bs),
        )
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        n = observation_spec.shape
        observation_spec["reward_terms"] = Composite(
            {k: Unbounded(shape=n, dtype=torch.float32) for k in self.term_names}, shape=n
        )
        return observation_spec


class RunningObsNorm(Transform):
    """Normalises ``observation`` with running mean and variance, clipped to ``+-clip``.

    The statistics are buffers (``loc``, ``var``, ``count``, float64), part of the policy's state:
    they are saved, loaded and carried through fusion with it. They are updated from the raw
    observations of every step unless :attr:`frozen` (torchrl keeps transforms in eval mode, so
    the module's ``training`` flag is not used).

    Args:
        dim: observation size.
        clip: bound on the normalised values.
        eps: variance floor.
    """

    def __init__(self, dim: int, clip: float = 5.0, eps: float = 1e-8) -> None:
        super().__init__(in_keys=["observation"], out_keys=["observation"])
        self.clip, self.eps = float(clip), float(eps)
        self.register_buffer("loc", torch.zeros(dim, dtype=torch.float64))
        self.register_buffer("var", torch.ones(dim, dtype=torch.float64))
        self.register_buffer("count", torch.tensor(0.0, dtype=torch.float64))
        self.frozen = False

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        """Merge a batch ``x [B, dim]`` into the statistics (Chan et al.'s parallel update)."""
        x = x.reshape(-1, self.loc.numel()).double()
        b = x.shape[0]
        if b == 0:
            return
        mean = x.mean(0)
        var = x.var(0, unbiased=False)
        total = self.count + b
        delta = mean - self.loc
        self.loc += delta * (b / total)
        m2 = self.var * self.count + var * b + delta**2 * (self.count * b / total)
        self.var.copy_(m2 / total)
        self.count.fill_(total)

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        """``(x - loc) / sqrt(var + eps)``, clipped; the input's dtype is kept."""
        y = (x.double() - self.loc) / torch.sqrt(self.var + self.eps)
        return y.clamp(-self.clip, self.clip).to(x.dtype)

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        obs = next_tensordict.get("observation")
        if not self.frozen:
            self.update(obs)
        next_tensordict.set("observation", self.normalize(obs))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        obs = tensordict_reset.get("observation")
        tensordict_reset.set("observation", self.normalize(obs))
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        return observation_spec

    def extra_repr(self) -> str:
        return f"dim={self.loc.numel()}, clip={self.clip}, count={int(self.count)}"


class ReturnNormalizer(torch.nn.Module):
    """Scales rewards by the running standard deviation of the discounted return.

    Keeps the critic's targets near unit scale whatever the reward's scale (LLM rewards differ
    by orders of magnitude). Statistics are buffers, part of the policy's state.

    Args:
        num_envs: number of env copies (one running return each).
        gamma: discount of the running return.
        eps: variance floor.
    """

    def __init__(self, num_envs: int, gamma: float, eps: float = 1e-8) -> None:
        super().__init__()
        self.gamma, self.eps = float(gamma), float(eps)
        self.register_buffer("ret", torch.zeros(num_envs, dtype=torch.float64))
        self.register_buffer("var", torch.ones((), dtype=torch.float64))
        self.register_buffer("mean", torch.zeros((), dtype=torch.float64))
        self.register_buffer("count", torch.tensor(0.0, dtype=torch.float64))

    @torch.no_grad()
    def __call__(self, reward: torch.Tensor, done: torch.Tensor) -> torch.Tensor:
        """Update with ``reward, done [N, T]`` (time last) and return the scaled rewards."""
        rets = []
        ret = self.ret
        for t in range(reward.shape[1]):
            ret = ret * self.gamma + reward[:, t].double()
            rets.append(ret)
            ret = ret * (~done[:, t]).double()
        self.ret.copy_(ret)
        x = torch.stack(rets).reshape(-1)
        b = x.numel()
        total = self.count + b
        delta = x.mean() - self.mean
        m2 = self.var * self.count + x.var(unbiased=False) * b + delta**2 * self.count * b / total
        self.mean += delta * b / total
        self.var.copy_(m2 / total)
        self.count.fill_(total)
        return (reward / torch.sqrt(self.var + self.eps)).to(reward.dtype)


class ValueNormalizer(ValueNorm):
    """rl_games' ``normalize_value``: running mean and variance of the critic's targets.

    The critic predicts normalised values; :meth:`denormalize` turns its outputs back into
    returns for GAE, and the trainer normalises the old values and the value targets before
    the critic loss, so value clipping acts on the normalised scale, as in rl_games. Like
    rl_games' ``RunningMeanStd``: no decay (Chan et al.'s parallel merge of every batch), and
    normalised values are clipped to ``+-clip`` both ways. A torchrl
    :class:`~torchrl.modules.ValueNorm`; the statistics are float64 buffers (``mean [1]``,
    ``var [1]``, ``count []``), part of the policy's state.

    Args:
        clip: bound on normalised values (rl_games: 5).
        eps: added to the variance (rl_games: 1e-5).
    """

    def __init__(self, clip: float = 5.0, eps: float = 1e-5) -> None:
        super().__init__(shape=1, epsilon=eps)
        self.clip = float(clip)
        self.register_buffer("mean", torch.zeros(1, dtype=torch.float64))
        self.register_buffer("var", torch.ones(1, dtype=torch.float64))
        self.register_buffer("count", torch.tensor(0.0, dtype=torch.float64))

    @torch.no_grad()
    def update(self, value_target: torch.Tensor) -> None:
        """Merge a batch of values ``[..., 1]`` into the statistics."""
        x = value_target.detach().reshape(-1).double()
        b = x.numel()
        if b == 0:
            return
        total = self.count + b
        delta = x.mean() - self.mean
        m2 = self.var * self.count + x.var(unbiased=False) * b + delta**2 * (self.count * b / total)
        self.mean += delta * (b / total)
        self.var.copy_(m2 / total)
        self.count.fill_(total)

    def scale(self) -> torch.Tensor:
        """``sqrt(var + eps)`` ``[1]`` (float64)."""
        return torch.sqrt(self.var + self.epsilon)

    def normalize(self, value_target: torch.Tensor) -> torch.Tensor:
        """``(x - mean) / scale``, clipped; same shape and dtype as ``x``."""
        y = (value_target.double() - self.mean) / self.scale()
        return y.clamp(-self.clip, self.clip).to(value_target.dtype)

    def denormalize(self, normalised_value: torch.Tensor) -> torch.Tensor:
        """``clip(y) * scale + mean``; same shape and dtype as ``y``."""
        y = normalised_value.double().clamp(-self.clip, self.clip)
        return (y * self.scale() + self.mean).to(normalised_value.dtype)
