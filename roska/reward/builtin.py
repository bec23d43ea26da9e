"""Built-in rewards: the task's human-designed reward and the sparse task score."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch

from roska.envs.base import BatchedTask


class HumanReward:
    """The task's port of the IsaacGymEnvs human reward, as a reward function of the state."""

    name = "human"

    def __init__(self, task: BatchedTask) -> None:
        self._task = task

    def __call__(self, state: Mapping[str, Any]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        return self._task.human_reward(state)


class SparseReward:
    """The task score itself (the paper's sparse fitness ``F``), one term ``task_score``."""

    name = "sparse"

    def __call__(self, state: Mapping[str, Any]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        score = state["task_score"]
        return score, {"task_score": score}


def builtin_reward(name: str, task: BatchedTask) -> HumanReward | SparseReward:
    """``"human"`` or ``"sparse"``; anything else is a clear error."""
    if name == "human":
        return HumanReward(task)
    if name == "sparse":
        return SparseReward()
    raise ValueError(f"unknown built-in reward {name!r}; expected 'human' or 'sparse'")
