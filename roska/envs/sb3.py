"""stable-baselines3 face of a :class:`~roska.envs.base.BatchedTask` (needs ``roska[sb3]``).

:class:`BatchedVecEnv` is an SB3 ``VecEnv`` over the task's N copies, stepped natively in one
batch, with SB3's auto-reset: a finished copy is reset in the step that finished it, its last
observation in ``infos[i]["terminal_observation"]`` and ``infos[i]["TimeLimit.truncated"]``
telling a time-out from a termination. Each copy's info also has the task score
(``"task_score"``) and the human reward's terms (``"reward_terms/<term>"``), as in the Gymnasium
face. ``seed(s)`` seeds copy ``i`` at the next ``reset()`` as ``gymnasium.make(id)`` seeded
``s + i`` (SB3's convention), so it matches a ``DummyVecEnv`` of single roska envs.

    >>> from stable_baselines3 import PPO
    >>> from roska.envs import make_task
    >>> from roska.envs.sb3 import BatchedVecEnv
    >>> venv = BatchedVecEnv(make_task("ant", num_envs=64))
    >>> PPO("MlpPolicy", venv).learn(100_000)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import torch

from roska.envs.base import BatchedTask
from roska.envs.gym_api import TERM_PREFIX, _check_reward, _spaces, seed_copies

try:
    from stable_baselines3.common.vec_env import VecEnv
except ImportError as err:  # pragma: no cover - exercised without the extra installed
    raise ImportError(
        "roska.envs.sb3 needs stable-baselines3: pip install 'roska[sb3]'"
    ) from err

Indices = None | int | Iterable[int]


class BatchedVecEnv(VecEnv):
    """A batched task as a stable-baselines3 ``VecEnv`` (one copy per SB3 sub-env).

    The copies share one task object, so ``get_attr``/``set_attr``/``env_method`` act on the
    task itself: ``get_attr`` returns its attribute once per requested index, ``set_attr`` and
    ``env_method`` apply to all copies only (the method runs once; its result is repeated).

    Args:
        task: the batched task (owned by this env from now on: ``close`` closes it).
        reward: ``"human"`` (the ported reward) or ``"task_score"`` (the per-step score).
    """

    render_mode = None

    def __init__(self, task: BatchedTask, reward: str = "human") -> None:
        self.task = task
        self.reward = _check_reward(reward)
        obs_space, act_space = _spaces(task)
        super().__init__(task.num_envs, obs_space, act_space)
        self.metadata: dict[str, Any] = {"render_modes": []}
        self._actions: torch.Tensor | None = None
        #: the per-copy seeds applied by the last seeded ``reset`` (``None``: the task's own)
        self.seed_used: list[int] | None = None

    # -- VecEnv API --------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        if any(s is not None for s in self._seeds):
            seeds = [int(s) for s in self._seeds]  # VecEnv.seed fills all of them
            seed_copies(self.task, np.arange(self.num_envs), seeds)
            self.seed_used = seeds
        self._reset_seeds()
        self._reset_options()
        return self.task.reset().numpy().copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = torch.as_tensor(np.asarray(actions), dtype=torch.float32)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        out = self.task.step(self._actions)
        self._actions = None
        reward = out.human_reward if self.reward == "human" else out.step_score
        term = out.terminated.numpy()
        trunc = out.truncated.numpy()
        dones = term | trunc
        obs = out.observation.numpy().copy()
        scores = out.task_score.tolist()
        terms = {TERM_PREFIX + k: v.tolist() for k, v in out.human_terms.items()}
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            info = {"task_score": scores[i], **{k: v[i] for k, v in terms.items()}}
            info["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            infos.append(info)
        ids = np.flatnonzero(dones)
        if ids.size:
            for j in ids:
                infos[j]["terminal_observation"] = obs[j].copy()
            obs = self.task.reset(ids).numpy().copy()
        return obs, reward.numpy().astype(np.float32), dones.copy(), infos

    def close(self) -> None:
        self.task.close()

    def _indices(self, indices: Indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]

    def _all(self, indices: Indices, what: str) -> None:
        if sorted(set(self._indices(indices))) != list(range(self.num_envs)):
            raise NotImplementedError(
                f"{what}: the copies share one task, so it applies to all of them only"
            )

    def get_attr(self, attr_name: str, indices: Indices = None) -> list[Any]:
        if attr_name == "render_mode":
            value = self.render_mode
        else:
            value = getattr(self.task, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Indices = None) -> None:
        self._all(indices, f"set_attr({attr_name!r})")
        setattr(self.task, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: Indices = None, **method_kwargs: Any
    ) -> list[Any]:
        self._all(indices, f"env_method({method_name!r})")
        result = getattr(self.task, method_name)(*method_args, **method_kwargs)
        return [result for _ in range(self.num_envs)]

    def env_is_wrapped(self, wrapper_class: type, indices: Indices = None) -> list[bool]:
        # the copies are no gymnasium.Env, so no gymnasium wrapper (e.g. Monitor) wraps them
        return [False for _ in self._indices(indices)]
