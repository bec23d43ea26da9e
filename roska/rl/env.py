"""torchrl face of a batched task, and the transform stack roska trains on.

Data path (each hop a TensorDict key)::

    BatchedTask --TaskEnv--> "observation", "task_score", "step_score", "unstable", done flags
      --StepCounter--> "step_count"
      --RewardTransform--> "reward", "reward_terms" [N, K] (from copies of the task's
                                                            reward-input state)
      --RunningObsNorm--> "observation" (normalised; statistics belong to the policy's state)
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase, StepCounter, TransformedEnv

from roska.envs.base import BatchedTask
from roska.rl.transforms import RewardFunction, RewardTransform, RunningObsNorm


class TaskEnv(EnvBase):
    """A :class:`~roska.envs.base.BatchedTask` as a torchrl env of batch size ``[N]``.

    Partial resets follow torchrl's ``"_reset"`` mask, so the collector resets only finished
    copies. The raw ``reward`` it writes is the task score; :class:`RewardTransform` replaces it,
    reading the task's reward-input state itself (copies of it, right after the step): the
    state's dozens of tensors never enter the TensorDicts, so no step copies, stacks or moves
    them.

    Args:
        task: the batched task (owned by this env from now on).
    """

    def __init__(self, task: BatchedTask) -> None:
        n = task.num_envs
        super().__init__(batch_size=torch.Size([n]), device=None)
        self.task = task
        self.observation_spec = Composite(
            observation=Unbounded(shape=(n, task.observation_dim), dtype=torch.float32),
            task_score=Unbounded(shape=(n, 1), dtype=torch.float32),
            step_score=Unbounded(shape=(n, 1), dtype=torch.float32),
            unstable=Categorical(2, shape=(n, 1), dtype=torch.bool),
            shape=(n,),
        )
        self.action_spec = Bounded(-1.0, 1.0, shape=(n, task.action_dim), dtype=torch.float32)
        self.reward_spec = Unbounded(shape=(n, 1), dtype=torch.float32)
        self.done_spec = Composite(
            done=Categorical(2, shape=(n, 1), dtype=torch.bool),
            terminated=Categorical(2, shape=(n, 1), dtype=torch.bool),
            truncated=Categorical(2, shape=(n, 1), dtype=torch.bool),
            shape=(n,),
        )

    def reset_entries(self, mask: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
        """Reset copies ``mask [N]`` (bool; all when ``None``); the entries of every copy.

        ``observation [N, O]`` is the whole batch's (the copies not reset keep theirs), the
        scores ``[N, 1]`` are zeros and the done flags ``[N, 1]`` false.
        """
        obs = self.task.reset(mask)
        n = self.batch_size
        false = torch.zeros(*n, 1, dtype=torch.bool)
        return {
            "observation": obs,
            "task_score": torch.zeros(*n, 1),
            "step_score": torch.zeros(*n, 1),
            "unstable": false.clone(),
            "done": false,
            "terminated": false.clone(),
            "truncated": false.clone(),
        }

    def step_entries(self, action: torch.Tensor) -> dict[str, torch.Tensor]:
        """One env step under ``action [N, A]``; the ``next`` entries, each ``[N, ...]``.

        ``observation [N, O]`` (raw), ``task_score``, ``step_score``, ``reward`` (the task score,
        which :class:`RewardTransform` replaces) ``[N, 1]``, ``unstable``, ``done``,
        ``terminated``, ``truncated`` ``[N, 1]``; every one a fresh tensor.
        """
        out = self.task.step(action, human_reward=False)
        score = out.task_score.unsqueeze(-1)
        term = out.terminated.unsqueeze(-1)
        trunc = out.truncated.unsqueeze(-1)
        return {
            "observation": out.observation,
            "task_score": score,
            "step_score": out.step_score.unsqueeze(-1),
            "unstable": out.unstable.unsqueeze(-1),
            "reward": score.clone(),
            "done": term | trunc,
            "terminated": term,
            "truncated": trunc,
        }

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict.get("_reset").reshape(-1)
        return TensorDict(self.reset_entries(mask), batch_size=self.batch_size)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        # every entry is a fresh tensor of batch [N] built here: no per-entry validation
        # (TensorDict's checks cost more than the rest of this method on a step of 32 copies)
        return TensorDict._new_unsafe(
            self.step_entries(tensordict.get("action")), batch_size=self.batch_size
        )

    def _set_seed(self, seed: int | None) -> None:
        self.task.seed(seed)


def make_env(
    task: BatchedTask,
    reward: RewardFunction,
    obs_norm: bool = True,
    reward_max_step_ms: float = 0.0,
) -> TransformedEnv:
    """The env roska trains on: ``TaskEnv`` + step counter + reward slot + observation norm.

    Args:
        task: the batched task.
        reward: the reward function to start with (``human``, ``sparse`` or a compiled one);
            swap it later with ``env.transform[1].set_reward(...)`` or :func:`reward_transform`.
        obs_norm: normalise observations with running statistics.
        reward_max_step_ms: the reward's time limit per env step (0: none).
    """
    base = TaskEnv(task)
    env = TransformedEnv(base, StepCounter())
    env.append_transform(RewardTransform(reward, task, max_step_ms=reward_max_step_ms))
    if obs_norm:
        env.append_transform(RunningObsNorm(task.observation_dim))
    return env


def reward_transform(env: TransformedEnv) -> RewardTransform:
    """The :class:`RewardTransform` of an env built by :func:`make_env`."""
    for t in env.transform:
        if isinstance(t, RewardTransform):
            return t
    raise LookupError("this env has no RewardTransform")


def obs_norm_transform(env: TransformedEnv) -> RunningObsNorm | None:
    """The :class:`RunningObsNorm` of an env built by :func:`make_env`, if any."""
    for t in env.transform:
        if isinstance(t, RunningObsNorm):
            return t
    return None
