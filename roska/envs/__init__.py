"""Natively batched MuJoCo tasks, registered with Gymnasium as ``roska/<Name>-v0``."""

from roska.envs.base import BatchedTask, Field, FieldSpec, StepOutput
from roska.envs.card import TaskCard, task_card
from roska.envs.registry import GYM_IDS, TASKS, make_task, register_envs, task_class

register_envs()

__all__ = [
    "BatchedTask",
    "Field",
    "FieldSpec",
    "GYM_IDS",
    "StepOutput",
    "TASKS",
    "TaskCard",
    "make_task",
    "register_envs",
    "task_card",
    "task_class",
]
