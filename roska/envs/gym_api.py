"""Gymnasium faces of a :class:`~roska.envs.base.BatchedTask`.

* :class:`BatchedVectorEnv`: ``gymnasium.make_vec(id, num_envs=N)``; the N copies step natively
  in one ``mujoco.batch.Batch``, auto-resetting finished copies in the same step
  (``AutoresetMode.SAME_STEP``: the final observation is in ``infos["final_obs"]``).
* :class:`SingleTaskEnv`: ``gymnasium.make(id, render_mode="rgb_array")``, one copy that renders.

Both return the human reward as ``reward`` (``reward="task_score"`` for the sparse fitness, the per-step ``step_score``) and
put the task score, the reward terms and the reward-input state in ``infos``.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import mujoco
import numpy as np
import torch
from gymnasium.vector import AutoresetMode

from roska.envs.base import BatchedTask

REWARDS = ("human", "task_score")


def _spaces(task: BatchedTask) -> tuple[gymnasium.spaces.Box, gymnasium.spaces.Box]:
    obs = gymnasium.spaces.Box(-np.inf, np.inf, (task.observation_dim,), np.float32)
    act = gymnasium.spaces.Box(-1.0, 1.0, (task.action_dim,), np.float32)
    return obs, act


def _check_reward(reward: str) -> str:
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
    return reward


class BatchedVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of a task as a Gymnasium ``VectorEnv`` (no per-copy wrapper).

    Args:
        task_cls: the :class:`BatchedTask` subclass.
        num_envs: number of copies.
        reward: ``"human"`` or ``"task_score"``, what ``step`` returns as reward.
        with_reward_state: also return the reward-input state in ``infos["reward_state"]``.
        **task_kwargs: the task's constructor arguments (its configuration).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        task_cls: type[BatchedTask],
        num_envs: int,
        reward: str = "human",
        with_reward_state: bool = False,
        **task_kwargs: Any,
    ) -> None:
        self.reward = _check_reward(reward)
        self.with_reward_state = with_reward_state
        self.task = task_cls(num_envs=num_envs, **task_kwargs)
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(self.task)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        obs = self.task.reset(seed=seed)
        return obs.numpy().copy(), {}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        out = self.task.step(torch.as_tensor(np.asarray(actions), dtype=torch.float32))
        reward = out.human_reward if self.reward == "human" else out.step_score
        infos: dict[str, Any] = {
            "task_score": out.task_score.numpy().copy(),
            "reward_terms": {k: v.numpy().copy() for k, v in out.human_terms.items()},
        }
        if self.with_reward_state:
            infos["reward_state"] = {
                k: (v.numpy().copy() if isinstance(v, torch.Tensor) else v)
                for k, v in self.task.reward_state.items()
            }
        obs = out.observation.numpy().copy()
        done = out.terminated | out.truncated
        if done.any():
            infos["final_obs"] = obs.copy()
            infos["_final_obs"] = done.numpy().copy()
            obs = self.task.reset(done).numpy().copy()
        return obs, reward.numpy().copy(), out.terminated.numpy(), out.truncated.numpy(), infos

    def close_extras(self, **kwargs: Any) -> None:
        self.task.close()


class SingleTaskEnv(gymnasium.Env):
    """One copy of a task, for rendering and Gymnasium tooling.

    Args:
        task_cls: the :class:`BatchedTask` subclass.
        render_mode: ``None`` or ``"rgb_array"``.
        width, height: render size in pixels.
        reward: ``"human"`` or ``"task_score"``.
        camera: a camera name of the model, or ``None``: the task's ``render_camera`` if it
            names one, else a free camera tracking the root body.
        **task_kwargs: the task's constructor arguments.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        task_cls: type[BatchedTask],
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        reward: str = "human",
        camera: str | None = None,
        **task_kwargs: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.reward = _check_reward(reward)
        task_kwargs.setdefault("nthread", 1)
        self.task = task_cls(num_envs=1, **task_kwargs)
        self.observation_space, self.action_space = _spaces(self.task)
        self.render_mode = render_mode
        if camera is None:
            camera = getattr(self.task, "render_camera", None)
        self.width, self.height, self.camera = width, height, camera
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.task.dt))}
        self._renderer: mujoco.Renderer | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        return self.task.reset(seed=seed)[0].numpy().copy(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        out = self.task.step(torch.as_tensor(np.asarray(action), dtype=torch.float32)[None])
        reward = out.human_reward if self.reward == "human" else out.step_score
        info = {
            "task_score": float(out.task_score[0]),
            "reward_terms": {k: float(v[0]) for k, v in out.human_terms.items()},
        }
        return (
            out.observation[0].numpy().copy(),
            float(reward[0]),
            bool(out.terminated[0]),
            bool(out.truncated[0]),
            info,
        )

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.task.model, self.height, self.width)
        data = self.task.get_data(0)
        if self.camera is not None:
            self._renderer.update_scene(data, camera=self.camera)
        else:
            cam = mujoco.MjvCamera()
            mujoco.mjv_defaultFreeCamera(self.task.model, cam)
            cam.lookat[:] = data.xpos[1] if self.task.model.nbody > 1 else cam.lookat
            cam.distance = getattr(self.task, "render_distance", 4.0)
            cam.elevation = -20.0
            cam.azimuth = 135.0
            self._renderer.update_scene(data, camera=cam)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.task.close()
