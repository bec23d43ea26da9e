"""torchrl transforms of roska's env stack (the hot-swappable reward slot, observation norm) and
the running normalisers of rewards and values."""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Transform
from torchrl.modules import ValueNorm

from roska.envs.base import BatchedTask
from roska.torch_state import RewardStateGuard

log = logging.getLogger(__name__)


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

    Two ways to compute it: :meth:`reward_of` after each step (the torchrl face: ``env.step``,
    ``env.rollout``), and :meth:`rewards_of`, one call over an epoch's steps, ``N x T`` rows,
    which the collector uses (a reward's cost is mostly per call, not per copy). The two agree
    for a reward whose value for a copy depends on that copy's inputs alone; the first epoch of
    every reward checks that on two of its steps, and a reward that couples the copies (a mean
    over the batch...) is computed step by step from then on (see :meth:`rewards_of`).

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
        self._set_fields(reward)
        self.term_names = self._probe_terms(reward)
        #: whether the current reward's rows are independent (None: not checked yet)
        self._rowwise: bool | None = None

    def _fields_of(self, reward: RewardFunction) -> tuple[str, ...]:
        """The reward-input fields ``reward`` is given: the ones it declares it reads
        (``arg_names``, as a compiled reward's parameters), else all of them."""
        spec = tuple(self._task.reward_state_spec)
        names = getattr(reward, "arg_names", None)
        return spec if names is None else tuple(k for k in spec if k in set(names))

    def _set_fields(self, reward: RewardFunction) -> None:
        """The fields ``reward`` gets, and which of them are batched tensors (copied per step
        for :meth:`rewards_of`) and which constants."""
        self._fields = self._fields_of(reward)
        spec = self._task.reward_state_spec
        batched = {k for k in self._fields if spec[k].kind == "tensor" and spec[k].batched}
        self._per_step = tuple(k for k in self._fields if k in batched)
        self._constants = tuple(k for k in self._fields if k not in batched)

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
        self._set_fields(reward)
        self._rowwise = None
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

    def _state(
        self, task_score: torch.Tensor, step_score: torch.Tensor,
        copies: Mapping[str, torch.Tensor] | None = None,
    ) -> dict[str, Any]:
        """The reward function's input mapping after a step: the copies of its batched fields
        (``copies``, default :meth:`step_inputs` now), of the constants, and the step's
        ``task_score`` and ``step_score`` as ``[N]``, in :meth:`inputs`' order."""
        return self._assemble(self.step_inputs() if copies is None else copies, task_score,
                              step_score)

    def _assemble(
        self, batched: Mapping[str, torch.Tensor], task_score: torch.Tensor,
        step_score: torch.Tensor,
    ) -> dict[str, Any]:
        """The reward's input from its batched fields ``[rows, ...]``: copies of the constants
        added, in :meth:`inputs`' order, then the scores as ``[rows]``."""
        state = self.inputs(self._constants)
        state.update(batched)
        state = {k: state[k] for k in self._fields}
        rows = task_score.numel()
        state["task_score"] = task_score.reshape(rows)
        state["step_score"] = step_score.reshape(rows)
        return state

    def step_inputs(self) -> dict[str, torch.Tensor]:
        """Copies of the batched fields the current reward reads (each ``[N, ...]``), taken
        right after a step: that step's share of :meth:`rewards_of`'s input."""
        task = self._task
        return {k: getattr(task, k).clone() for k in self._per_step}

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
        t0 = time.perf_counter()
        out = self._evaluate(self._state(task_score, step_score), self._num_envs)
        if self.max_step_ms > 0:
            self._check_time((time.perf_counter() - t0) * 1e3)
        return out

    def rewards_of(
        self,
        steps: Sequence[Mapping[str, torch.Tensor]],
        task_score: torch.Tensor,
        step_score: torch.Tensor,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The rewards of an epoch's ``T`` steps in one call over ``N x T`` rows.

        The batched fields of the steps are stacked copy-major (row ``i T + t`` is copy ``i``
        after step ``t``), the constants copied once, and the reward called once; for a reward
        whose value for a row depends on that row's inputs alone this is :meth:`reward_of` of
        each step, at a fraction of the calls. The first epoch of each reward checks that: it
        also calls the reward step by step on the first and the last step, and compares
        (``allclose``, rtol 1e-4, atol 1e-6) first a call on those two steps' ``2 N`` rows
        together, then the epoch's call. A reward that fails the check couples the copies (a
        mean or maximum over the batch, a pairwise term...): its epochs are computed step by
        step, with the steps' own inputs (what :meth:`reward_of` gives it), and a warning says
        so once. The ``2 N``-row call comes first so that such a reward is found before it is
        given ``N x T`` rows (a pairwise term would need their square in memory).

        Args:
            steps: the :meth:`step_inputs` of each step, in order (``T`` of them).
            task_score, step_score: the steps' scores ``[N, T, 1]``.

        Returns:
            ``(reward [N, T, 1], reward_terms [N, T, K])``, float32.

        Raises:
            RewardFailure, NonFiniteRewardError: as :meth:`reward_of`. The time limit applies
                to the call's time per step, counted as ``T`` steps.
        """
        n, t = self._num_envs, len(steps)
        if self._rowwise is False:
            return self._step_by_step(steps, task_score, step_score, {})
        # stacked now: copies, before the probes hand the steps' own inputs to the reward (a
        # reward may write into its inputs; each is used once)
        state = self._batched(steps, task_score, step_score)
        probes: dict[int, tuple[torch.Tensor, torch.Tensor]] = {}
        if self._rowwise is None:
            # first on the two probed steps' rows together: a reward that couples the copies is
            # found before it is given the epoch's N x T rows (a pairwise term over the batch
            # would grow with their square)
            ends = sorted({0, t - 1})
            pair = self._batched([steps[i] for i in ends], task_score[:, ends],
                                 step_score[:, ends])
            pair_out = self._evaluate(pair, n * len(ends))
            probes = {i: self._evaluate(
                self._state(task_score[:, i], step_score[:, i], steps[i]), n) for i in ends}
            if not self._agrees(pair_out, n, dict(enumerate(probes.values()))):
                self._found_coupled()
                return self._step_by_step(steps, task_score, step_score, probes)
        t0 = time.perf_counter()
        out = self._evaluate(state, n * t)
        if self.max_step_ms > 0:
            self._check_time((time.perf_counter() - t0) * 1e3 / t, steps=t)
        if self._rowwise is None:
            if not self._agrees(out, n, probes):
                self._found_coupled()
                return self._step_by_step(steps, task_score, step_score, probes)
            self._rowwise = True
        return out[0].reshape(n, t, 1), out[1].reshape(n, t, -1)

    def _batched(
        self,
        steps: Sequence[Mapping[str, torch.Tensor]],
        task_score: torch.Tensor,
        step_score: torch.Tensor,
    ) -> dict[str, Any]:
        """The reward's input for the rows of ``steps`` in one batch, copy-major (row ``i T + t``
        is copy ``i`` after step ``t``): the per-step fields stacked (copies), the constants
        copied once; ``task_score``, ``step_score`` ``[N, T, 1]``."""
        rows = self._num_envs * len(steps)
        stacked = {}
        for k in self._per_step:
            x = torch.stack([s[k] for s in steps], dim=1)
            stacked[k] = x.reshape(rows, *x.shape[2:])
        return self._assemble(stacked, task_score, step_score)

    @staticmethod
    def _agrees(
        batch: tuple[torch.Tensor, torch.Tensor],
        n: int,
        probes: Mapping[int, tuple[torch.Tensor, torch.Tensor]],
    ) -> bool:
        """Whether a batched call's rows (copy-major, ``n`` copies) of the steps ``probes``
        names match the step-by-step calls (``allclose``, rtol 1e-4, atol 1e-6)."""
        total, terms = batch[0].reshape(n, -1, 1), batch[1].reshape(n, -1, batch[1].shape[-1])
        return all(
            torch.allclose(total[:, i], tot, rtol=1e-4, atol=1e-6)
            and torch.allclose(terms[:, i], trm, rtol=1e-4, atol=1e-6)
            for i, (tot, trm) in probes.items()
        )

    def _found_coupled(self) -> None:
        self._rowwise = False
        log.warning(
            "reward %r couples the copies (its value for one depends on the others in the "
            "batch): computed step by step from now on",
            getattr(self.reward, "name", "reward"),
        )

    def _step_by_step(
        self,
        steps: Sequence[Mapping[str, torch.Tensor]],
        task_score: torch.Tensor,
        step_score: torch.Tensor,
        done: Mapping[int, tuple[torch.Tensor, torch.Tensor]],
    ) -> tuple[torch.Tensor, torch.Tensor]:
        outs = []
        for i, inputs in enumerate(steps):
            if i in done:
                outs.append(done[i])
                continue
            t0 = time.perf_counter()
            outs.append(self._evaluate(
                self._state(task_score[:, i], step_score[:, i], inputs), self._num_envs))
            if self.max_step_ms > 0:
                self._check_time((time.perf_counter() - t0) * 1e3)
        return torch.stack([o[0] for o in outs], 1), torch.stack([o[1] for o in outs], 1)

    def _evaluate(self, state: Mapping[str, Any], rows: int) -> tuple[torch.Tensor, torch.Tensor]:
        """``reward(state)`` for ``rows`` rows, checked: ``(total [rows, 1], terms [rows, K])``."""
        try:
            total, terms = self._call(self.reward, state)
        except RewardFailure:
            raise
        except Exception as err:
            raise RewardFailure(
                f"reward {self.reward.name!r} raised {type(err).__name__}: {_last_line(err)}"
            ) from err
        bs = torch.Size([rows])
        if list(terms) != self.term_names:
            raise RewardFailure(
                f"reward {self.reward.name!r} returned the terms {list(terms)}, but "
                f"{self.term_names} before: its terms must not change between steps"
            )
        # one [rows, K] tensor (K = len(term_names)); checked after the cast to float32: a
        # float64 1e300 is finite but becomes inf
        total = total.reshape(*bs, 1).to(torch.float32)
        stacked = self._stack(terms, bs)
        if not (bool(torch.isfinite(total).all()) and bool(torch.isfinite(stacked).all())):
            counts = (~torch.isfinite(stacked)).sum(0).tolist()
            bad = {k: int(v) for k, v in zip(self.term_names, counts, strict=True) if v}
            n = self._num_envs
            of = "copies" if rows == n else f"copy-steps ({n} copies x {rows // n} steps)"
            raise NonFiniteRewardError(
                f"reward {self.reward.name!r} is non-finite (as float32) in "
                f"{int((~torch.isfinite(total)).sum())} of {total.numel()} {of}"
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

    def _check_time(self, ms: float, steps: int = 1) -> None:
        """Count ``steps`` steps of ``ms`` each; raise after :data:`SLOW_STEPS` in a row."""
        self._slow = self._slow + steps if ms > self.max_step_ms else 0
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
        self._merge(x.reshape(-1, self.loc.numel()).double())

    def _merge(self, x: torch.Tensor) -> None:
        """:meth:`update` of float64 rows ``x [B, dim]``.

        With ``n`` rows so far, ``b`` new ones, their mean ``m`` and variance ``v``, ``t = n +
        b`` and ``d = m - loc``: ``loc += d b / t``, ``var = (var n + v b + d^2 n b / t) / t``.
        The scalars are Python floats (the same float64 arithmetic as 0-d tensors, without a
        tensor operation each: this runs at every env step).
        """
        b = x.shape[0]
        if b == 0:
            return
        mean = x.mean(0)
        var = x.var(0, unbiased=False)
        count = float(self.count)
        total = count + b
        delta = mean - self.loc
        self.loc += delta * (b / total)
        m2 = self.var * count + var * b + delta**2 * (count * b / total)
        torch.div(m2, total, out=self.var)
        self.count.fill_(total)

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        """``(x - loc) / sqrt(var + eps)``, clipped; the input's dtype is kept."""
        return self._normalized(x.double(), x.dtype)

    def _normalized(self, x: torch.Tensor, dtype: torch.dtype) -> torch.Tensor:
        y = (x - self.loc) / torch.sqrt(self.var + self.eps)
        return y.clamp(-self.clip, self.clip).to(dtype)

    def observe(self, obs: torch.Tensor) -> torch.Tensor:
        """A step's observations ``[B, dim]``: merged into the statistics (unless
        :attr:`frozen`), then returned normalised with them (one float64 copy for both)."""
        x = obs.double()
        if not self.frozen:
            self._merge(x.reshape(-1, self.loc.numel()))
        return self._normalized(x, obs.dtype)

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
