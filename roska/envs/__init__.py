"""Natively batched MuJoCo tasks, registered with Gymnasium as ``roska/<Name>-v0``.

Your own task joins with :func:`register_task` (see :mod:`roska.envs.registry`).

``BatchedVecEnv`` (the stable-baselines3 face, :mod:`roska.envs.sb3`) is imported on first use,
so roska works without stable-baselines3.
"""

from typing import Any

from roska.envs.base import BatchedTask, Field, FieldSpec, StepOutput
from roska.envs.card import TaskCard, task_card
from roska.envs.gym_api import BatchedVectorEnv, SingleTaskEnv
from roska.envs.registry import (
    GYM_IDS,
    TASKS,
    import_task_module,
    make_task,
    register_envs,
    register_task,
    task_class,
    task_names,
)

register_envs()

__all__ = [
    "BatchedTask",
    "BatchedVecEnv",
    "BatchedVectorEnv",
    "Field",
    "FieldSpec",
    "GYM_IDS",
    "SingleTaskEnv",
    "StepOutput",
    "TASKS",
    "TaskCard",
    "import_task_module",
    "make_task",
    "register_envs",
    "register_task",
    "task_card",
    "task_class",
    "task_names",
]


def __getattr__(name: str) -> Any:
    if name == "BatchedVecEnv":
        from roska.envs.sb3 import BatchedVecEnv

        return BatchedVecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
