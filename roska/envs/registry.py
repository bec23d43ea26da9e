"""Task registry: names -> classes, and their Gymnasium registration (``roska/<Name>-v0``)."""

from __future__ import annotations

from typing import Any

import gymnasium

from roska.envs.base import BatchedTask
from roska.envs.franka import FrankaCabinetTask
from roska.envs.hands import AllegroHandTask, ShadowHandTask, ShadowHandUpsideDownTask
from roska.envs.locomotion import AntTask, HumanoidTask

TASKS: dict[str, type[BatchedTask]] = {
    "ant": AntTask,
    "humanoid": HumanoidTask,
    "shadow_hand": ShadowHandTask,
    "allegro_hand": AllegroHandTask,
    "shadow_hand_upside_down": ShadowHandUpsideDownTask,
    "franka_cabinet": FrankaCabinetTask,
}
GYM_IDS: dict[str, str] = {
    "ant": "roska/Ant-v0",
    "humanoid": "roska/Humanoid-v0",
    "shadow_hand": "roska/ShadowHand-v0",
    "allegro_hand": "roska/AllegroHand-v0",
    "shadow_hand_upside_down": "roska/ShadowHandUpsideDown-v0",
    "franka_cabinet": "roska/FrankaCabinet-v0",
}


def task_class(name: str) -> type[BatchedTask]:
    """The task class registered under ``name``; a clear error lists the known ones."""
    try:
        return TASKS[name]
    except KeyError:
        raise KeyError(f"unknown task {name!r}; known tasks: {sorted(TASKS)}") from None


def make_task(name: str, num_envs: int = 64, **kwargs: Any) -> BatchedTask:
    """Build the batched task ``name`` with ``num_envs`` copies and its constructor ``kwargs``."""
    return task_class(name)(num_envs=num_envs, **kwargs)


def make_single(task: str, **kwargs: Any) -> gymnasium.Env:
    """Gymnasium ``entry_point``: one copy of ``task`` (renders with ``render_mode="rgb_array"``)."""
    from roska.envs.gym_api import SingleTaskEnv

    return SingleTaskEnv(task_class(task), **kwargs)


def make_vector(task: str, num_envs: int, **kwargs: Any) -> gymnasium.vector.VectorEnv:
    """Gymnasium ``vector_entry_point``: ``num_envs`` natively batched copies of ``task``."""
    from roska.envs.gym_api import BatchedVectorEnv

    return BatchedVectorEnv(task_class(task), num_envs=num_envs, **kwargs)


def register_envs() -> None:
    """Register every task with Gymnasium (idempotent)."""
    for name, env_id in GYM_IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="roska.envs.registry:make_single",
            vector_entry_point="roska.envs.registry:make_vector",
            kwargs={"task": name},
            disable_env_checker=True,
        )
