"""torchrl transforms of roska's env stack (the hot-swappable reward slot, observation norm) and
the running normalisers of rewards and values."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any, Protocol

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Transform
from torchrl.modules import ValueNorm

from roska.envs.base import BatchedTask
from roska.torch_state import RewardStateGuard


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


def _last_line(err: BaseException) -> str:
    """The message of ``err``; of a TorchScript error, its last line (the error itself, after
    the interpreter's serialized traceback)."""
    text = str(err).strip()
    if "TorchScript interpreter" in text:
        lines = [ln for ln in text.splitlines() if ln.strip()]
        return lines[-1].strip() if lines else text
    return text


class RewardTooSlowError(RewardFailure):
    """A reward took longer than its time limit per step, several steps in a row."""


#: consecutive steps over ``max_step_ms`` that fail a reward
SLOW_STEPS = 3


class RewardTransform(Transform):
    """Computes ``reward [N, 1]`` and ``reward_terms [N, K]`` from the task's reward inputs.

    ``reward_terms`` holds the reward's K named terms in the order of :attr:`term_names`
    (:meth:`terms_of` names them): one tensor per step rather than a TensorDict of K, so the
    collector stores, stacks and moves one entry. The inputs are copies of the task's state
    (:meth:`inputs`). The reward function can be swapped between epochs with
    :meth:`set_reward`, without rebuilding env or collector. Non-finite values (after the cast
    to float32) raise :class:`NonFiniteRewardError` naming the term.

    A reward that takes longer than ``max_step_ms`` per step (timed around each call) on
    :data:`SLOW_STEPS` steps in a row raises :class:`RewardTooSlowError`: one slow step may be
    the machine's hiccup, a run of them is the reward (a loop that grows with the episode...).

    Args:
        reward: the initial reward function.
        task: the task whose reward-input state the reward reads.
        max_step_ms: the time limit per step (0: none).
    """

    def __init__(self, reward: RewardFunction, task: BatchedTask, max_step_ms: float = 0.0) -> None:
        super().__init__(in_keys=[], out_keys=["reward"])
        self.max_step_ms = float(max_step_ms)
        self._slow = 0
        self._num_envs = task.num_envs
        self._task = task
        self.reward = reward
        self._fields = self._fields_of(reward)
        self.term_names = self._probe_terms(reward)

    def _fields_of(self, reward: RewardFunction) -> tuple[str, ...]:
        """The reward-input fields ``reward`` is given: the ones it declares it reads
        (``arg_names``, as a compiled reward's parameters), else all of them."""
        spec = tuple(self._task.reward_state_spec)
        names = getattr(reward, "arg_names", None)
        return spec if names is None else tuple(k for k in spec if k in set(names))

    def _probe_terms(self, reward: RewardFunction) -> list[str]:
        state = self.inputs(self._fields_of(reward))
        state["task_score"] = torch.zeros(self._num_envs)
        state["step_score"] = torch.zeros(self._num_envs)
        _, terms = self._call(reward, state)
        return list(terms)

    @staticmethod
    def _call(
        reward: RewardFunction, state: Mapping[str, Any]
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """``reward(state)``, failing the reward (with its name) if it changed grad mode or the
        default dtype: the change is undone, so it cannot fail the training or a later
        candidate instead."""
        guard = RewardStateGuard()
        try:
            out = reward(state)
        finally:
            changed = guard.changed()
        if changed:
            raise RewardFailure(
                f"reward {getattr(reward, 'name', 'reward')!r} changed torch's global state: "
                f"{changed}; a reward must not change global state"
            )
        return out

    def set_reward(self, reward: RewardFunction) -> None:
        """Swap in ``reward`` (takes effect at the next env step)."""
        names = self._probe_terms(reward)
        self.reward = reward
        self._fields = self._fields_of(reward)
        if names != self.term_names:
            self.term_names = names
            if self.parent is not None:
                self.parent.empty_cache()

    def inputs(self, fields: tuple[str, ...] | None = None) -> dict[str, Any]:
        """Copies of the task's current reward-input state (``{name: tensor or float}``).

        Copies, so that a reward writing into its inputs changes neither the task's buffers
        nor its constants (joint limits, ``dt``...) for later steps or candidates.

        Args:
            fields: the fields to copy (default: those the current reward reads: the
                parameters of a compiled reward, every field for one that does not say).
        """
        task = self._task
        return {
            k: v.clone() if isinstance(v, torch.Tensor) else v
            for k in (self._fields if fields is None else fields)
            for v in (getattr(task, k),)
        }

    def _state(self, task_score: torch.Tensor, step_score: torch.Tensor) -> dict[str, Any]:
        """The reward function's input mapping after a step: :meth:`inputs` plus the step's
        ``task_score`` and ``step_score`` as ``[N]``."""
        state = self.inputs()
        state["task_score"] = task_score.reshape(self._num_envs)
        state["step_score"] = step_score.reshape(self._num_envs)
        return state

    def reward_of(
        self, task_score: torch.Tensor, step_score: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The reward after a step, from the task's reward inputs and the step's scores.

        Args:
            task_score, step_score: the step's scores ``[N, 1]``.

        Returns:
            ``(reward [N, 1], reward_terms [N, K])``, float32.

        Raises:
            RewardFailure: the reward raised, changed torch's global state or its terms, or
                took too long (:class:`RewardTooSlowError`).
            NonFiniteRewardError: a value is NaN or inf as float32.
        """
        state = self._state(task_score, step_score)
        t0 = time.perf_counter()
        try:
            total, terms = self._call(self.reward, state)
        except RewardFailure:
            raise
        except Exception as err:
            raise RewardFailure(
                f"reward {self.reward.name!r} raised {type(err).__name__}: {_last_line(err)}"
            ) from err
        if self.max_step_ms > 0:
            self._check_time((time.perf_counter() - t0) * 1e3)
        bs = torch.Size([self._num_envs])
        if list(terms) != self.term_names:
            raise RewardFailure(
                f"reward {self.reward.name!r} returned the terms {list(terms)}, but "
                f"{self.term_names} before: its terms must not change between steps"
            )
        # one [N, K] tensor (K = len(term_names)); checked after the cast to float32: a
        # float64 1e300 is finite but becomes inf
        total = total.reshape(*bs, 1).to(torch.float32)
        stacked = self._stack(terms, bs)
        if not (bool(torch.isfinite(total).all()) and bool(torch.isfinite(stacked).all())):
            counts = (~torch.isfinite(stacked)).sum(0).tolist()
            bad = {k: int(v) for k, v in zip(self.term_names, counts, strict=True) if v}
            raise NonFiniteRewardError(
                f"reward {self.reward.name!r} is non-finite (as float32) in "
                f"{int((~torch.isfinite(total)).sum())} of {total.numel()} copies"
                + (f"; non-finite terms: {bad}" if bad else "")
            )
        return total, stacked

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        total, stacked = self.reward_of(
            next_tensordict.get("task_score"), next_tensordict.get("step_score")
        )
        next_tensordict.set("reward", total)
        next_tensordict.set("reward_terms", stacked)
        return next_tensordict

    def _check_time(self, ms: float) -> None:
        self._slow = self._slow + 1 if ms > self.max_step_ms else 0
        if self._slow >= SLOW_STEPS:
            raise RewardTooSlowError(
                f"reward {self.reward.name!r} took {ms:.0f} ms per step ({self._slow} steps in a "
                f"row over the limit), limit {self.max_step_ms:g} ms (reward.max_step_ms)"
            )

    def _stack(self, terms: Mapping[str, torch.Tensor], bs: torch.Size) -> torch.Tensor:
        if not terms:
            return torch.zeros(*bs, 0)
        return torch.stack([v.reshape(bs).to(torch.float32) for v in terms.values()], dim=-1)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        bs = tensordict_reset.batch_size
        tensordict_reset.set("reward_terms", torch.zeros(*bs, len(self.term_names)))
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        n = observation_spec.shape
        observation_spec["reward_terms"] = Unbounded(
            shape=(*n, len(self.term_names)), dtype=torch.float32
        )
        return observation_spec

    def terms_of(self, reward_terms: torch.Tensor) -> dict[str, torch.Tensor]:
        """``{name: [...]}`` views of a ``reward_terms [..., K]`` tensor this transform wrote."""
        return {k: reward_terms[..., i] for i, k in enumerate(self.term_names)}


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

    loc: torch.Tensor
    var: torch.Tensor
    count: torch.Tensor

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

    def observe(self, obs: torch.Tensor) -> torch.Tensor:
        """A step's observations ``[B, dim]``: merged into the statistics (unless
        :attr:`frozen`), then returned normalised with them."""
        if not self.frozen:
            self.update(obs)
        return self.normalize(obs)

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        next_tensordict.set("observation", self.observe(next_tensordict.get("observation")))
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

    Attributes:
        ret: ``[N]`` each copy's running discounted return.
        mean, var: ``[]`` the statistics of the returns.
        count: ``[]`` how many returns they hold.
    """

    ret: torch.Tensor
    mean: torch.Tensor
    var: torch.Tensor
    count: torch.Tensor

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

    mean: torch.Tensor
    var: torch.Tensor
    count: torch.Tensor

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
