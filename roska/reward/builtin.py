"""Built-in rewards: the task's human-designed reward and the sparse task score."""

from __future__ import annotations

from collections.abc import Callable, Mapping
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
    """The sparse fitness ``F`` as a per-step reward, one term ``task_score``.

    It is the step's own score (``step_score``: the speed towards the target, the drawer being
    open, the goals reached so far), not the episode statistic some tasks report as their task
    score (a held success rate is no signal for the step that earned it).
    """

    name = "sparse"
    #: the inputs it reads: no field of the task's state, so none is copied for it
    arg_names = ("task_score", "step_score")

    def __call__(self, state: Mapping[str, Any]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        score = state["step_score"] if "step_score" in state else state["task_score"]
        return score, {"task_score": score}


#: The built-in rewards by name, each built from the task it rewards.
BUILTIN_REWARDS: dict[str, Callable[[BatchedTask], HumanReward | SparseReward]] = {
    "human": HumanReward,
    "sparse": lambda task: SparseReward(),
}


def builtin_reward(name: str, task: BatchedTask) -> HumanReward | SparseReward:
    """The built-in reward ``name`` (:data:`BUILTIN_REWARDS`); anything else is a clear error."""
    if name not in BUILTIN_REWARDS:
        raise ValueError(
            f"unknown built-in reward {name!r}; expected one of {sorted(BUILTIN_REWARDS)}"
        )
    return BUILTIN_REWARDS[name](task)
