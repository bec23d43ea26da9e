"""Task registry: names -> classes (or factories), and their Gymnasium registration.

roska's own tasks are registered here; your own task joins with :func:`register_task` (from
Python), with ``task.module`` in a task config (a module that calls it, imported by
``python -m roska.main`` and by every training worker before the task is built), or with an
entry point of the group ``roska.tasks`` in your package's metadata::

    [project.entry-points."roska.tasks"]
    point_mass = "mypkg.task:PointMassTask"

Every lookup (:func:`task_class`, :func:`make_task`, the task-name checks of ``roska.main`` and
``python -m roska.reward check --task``) reads the live registry.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
from collections.abc import Callable
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import gymnasium

from roska.envs.base import BatchedTask
from roska.envs.franka import FrankaCabinetTask
from roska.envs.gym_api import BatchedVectorEnv, SingleTaskEnv
from roska.envs.hands import AllegroHandTask, ShadowHandTask, ShadowHandUpsideDownTask
from roska.envs.locomotion import AntTask, HumanoidTask

#: a task class, or a factory ``(num_envs=..., **kwargs) -> BatchedTask``
TaskFactory = type[BatchedTask] | Callable[..., BatchedTask]
#: the entry-point group an installed package may register its tasks under
ENTRY_POINT_GROUP = "roska.tasks"

TASKS: dict[str, TaskFactory] = {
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
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def _gym_id(name: str) -> str:
    return "roska/" + "".join(p[:1].upper() + p[1:] for p in name.split("_")) + "-v0"


def register_task(
    name: str, cls_or_factory: TaskFactory, *, overwrite: bool = False, gym_id: str | None = None
) -> TaskFactory:
    """Register a task under ``name`` (and with Gymnasium as ``gym_id``).

    Args:
        name: the task's name (``task.name`` of a config, ``--task`` of ``roska.reward
            check``): a letter, then letters, digits and ``_``.
        cls_or_factory: a :class:`BatchedTask` subclass, or a callable taking
            ``num_envs=`` and the task's keyword arguments and returning one.
        overwrite: replace a task already registered under ``name`` (else a ``ValueError``;
            registering the same class again, even from a re-imported module, is allowed).
        gym_id: its Gymnasium id (default ``roska/<CamelName>-v0``, e.g. ``roska/PointMass-v0``).

    Returns:
        ``cls_or_factory``, so it can be used as a class decorator's body.
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"task name {name!r}: use a letter, then letters, digits and '_'")
    if not callable(cls_or_factory):
        raise TypeError(f"task {name!r}: {cls_or_factory!r} is neither a task class nor a factory")
    old = TASKS.get(name)
    if old is not None and _describe(old) == _describe(cls_or_factory):
        overwrite = True  # the same class again (its module imported afresh)
    if old is not None and old is not cls_or_factory and not overwrite:
        raise ValueError(
            f"task {name!r} is registered already ({_describe(old)}); pass overwrite=True to "
            "replace it"
        )
    TASKS[name] = cls_or_factory
    env_id = gym_id or GYM_IDS.get(name) or _gym_id(name)
    GYM_IDS[name] = env_id
    _register_gym(name, env_id, replace=old is not None and old is not cls_or_factory)
    return cls_or_factory


def _describe(obj: Any) -> str:
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"


def import_task_module(module: str) -> None:
    """Import ``module`` (a dotted name, or the path of a ``.py`` file) that registers tasks.

    A dotted name is imported from ``sys.path`` (the current directory is on it for ``python
    -m``; a name that is not found there is also tried from the current directory). A path is
    loaded once, under a module name derived from its resolved path.
    """
    module = str(module).strip()
    if not module:
        return
    if module.endswith(".py") or "/" in module:
        path = Path(module).expanduser().resolve()
        if not path.is_file():
            raise ModuleNotFoundError(f"task.module: no such file {path}")
        mod_name = "roska_user_task_" + re.sub(r"\W", "_", str(path.with_suffix("")))
        if mod_name in sys.modules:
            return
        spec = importlib.util.spec_from_file_location(mod_name, path)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = mod
        try:
            spec.loader.exec_module(mod)
        except BaseException:
            del sys.modules[mod_name]
            raise
        return
    try:
        importlib.import_module(module)
    except ModuleNotFoundError as err:
        cwd = str(Path.cwd())
        if err.name is None or not module.startswith(err.name) or cwd in sys.path:
            raise
        sys.path.append(cwd)  # e.g. a console script run from the project's directory
        importlib.import_module(module)


def _from_entry_points(name: str) -> TaskFactory | None:
    """The task ``name`` of an installed package's ``roska.tasks`` entry points, registered."""
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == name:
            return register_task(name, ep.load(), overwrite=True)
    return None


def task_names() -> list[str]:
    """Every registered task's name, installed packages' entry points included, sorted."""
    return sorted(set(TASKS) | {ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)})


def task_class(name: str, module: str = "") -> TaskFactory:
    """The task class (or factory) registered under ``name``; a clear error lists the known ones.

    Args:
        name: the task's name.
        module: a module to import first when ``name`` is not registered yet (``task.module``:
            a dotted name or a ``.py`` path that calls :func:`register_task`).
    """
    if name not in TASKS and module:
        import_task_module(module)
    found = TASKS.get(name) or _from_entry_points(name)
    if found is None:
        hint = "" if module else " (your own task: set task.module or call register_task)"
        raise KeyError(f"unknown task {name!r}; known tasks: {task_names()}{hint}")
    return found


def make_task(name: str, num_envs: int = 64, **kwargs: Any) -> BatchedTask:
    """Build the batched task ``name`` with ``num_envs`` copies and its constructor ``kwargs``."""
    return task_class(name)(num_envs=num_envs, **kwargs)


def make_single(task: str, **kwargs: Any) -> gymnasium.Env:
    """Gymnasium ``entry_point``: one copy of ``task`` (renders with ``render_mode="rgb_array"``)."""
    return SingleTaskEnv(task_class(task), **kwargs)


def make_vector(task: str, num_envs: int, **kwargs: Any) -> gymnasium.vector.VectorEnv:
    """Gymnasium ``vector_entry_point``: ``num_envs`` natively batched copies of ``task``."""
    return BatchedVectorEnv(task_class(task), num_envs=num_envs, **kwargs)


def _register_gym(name: str, env_id: str, replace: bool = False) -> None:
    if env_id in gymnasium.registry:
        if not replace:
            return
        del gymnasium.registry[env_id]
    gymnasium.register(
        id=env_id,
        entry_point="roska.envs.registry:make_single",
        vector_entry_point="roska.envs.registry:make_vector",
        kwargs={"task": name},
        disable_env_checker=True,
    )


def register_envs() -> None:
    """Register every task with Gymnasium (idempotent)."""
    for name, env_id in GYM_IDS.items():
        _register_gym(name, env_id)
