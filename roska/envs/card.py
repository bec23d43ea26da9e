"""A task card: what the designer, the reward checks and the jobs need to know about a task.

Built once per run from one small task (one copy, one thread) and then passed around as plain
data, so nothing else builds a task (or a trainer) just to learn its sizes or its spec.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from roska.envs.base import FieldSpec
from roska.envs.registry import make_task


@dataclasses.dataclass(frozen=True)
class TaskCard:
    """A task as data.

    Attributes:
        name: the registered task name.
        description: the instruction the designer receives (``task.description`` of the config,
            else the task class's).
        reward_state_spec: the reward-input fields and their layouts.
        source: the environment source text given to the designer.
        observation_dim: ``O``, the policy's input size.
        action_dim: ``A``, the policy's output size.
        kwargs: the task's constructor kwargs the card was built with.
    """

    name: str
    description: str
    reward_state_spec: Mapping[str, FieldSpec]
    source: str
    observation_dim: int
    action_dim: int
    kwargs: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def source_text(self) -> str:
        """The environment source text (the same call as on a task)."""
        return self.source


def task_card(name: str, kwargs: Mapping[str, Any] | None = None, description: str = "") -> TaskCard:
    """The card of task ``name`` built with constructor ``kwargs``.

    Args:
        name: a registered task.
        kwargs: its constructor kwargs (the run's ``task.kwargs``).
        description: the instruction; empty: the task class's description.
    """
    kwargs = dict(kwargs or {})
    task = make_task(name, num_envs=1, nthread=1, **kwargs)
    try:
        return TaskCard(
            name=name,
            description=description or str(task.description),
            reward_state_spec=dict(task.reward_state_spec),
            source=task.source_text(),
            observation_dim=int(task.observation_dim),
            action_dim=int(task.action_dim),
            kwargs=kwargs,
        )
    finally:
        task.close()
