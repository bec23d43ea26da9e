"""Gymnasium faces of a :class:`~roska.envs.base.BatchedTask`.

* :class:`BatchedVectorEnv`: ``gymnasium.make_vec(id, num_envs=N)``; the N copies step natively
  in one ``mujoco.batch.Batch``. Its ``autoreset_mode`` (a constructor keyword,
  ``make_vec(id, num_envs=N, autoreset_mode="next_step")``) is one of Gymnasium's three
  :class:`~gymnasium.vector.AutoresetMode` s, named in ``metadata["autoreset_mode"]`` and in
  the ``autoreset_mode`` attribute:

  - ``SAME_STEP`` (the default): a finished copy is reset in the step that finished it; that
    step's observation and info are in ``infos["final_obs"]`` / ``infos["final_info"]``
    (Gymnasium's layout, with ``_final_obs`` / ``_final_info`` masks). torchrl's
    ``GymWrapper`` takes this mode (or ``DISABLED``).
  - ``NEXT_STEP`` (Gymnasium's own default): the step after an episode's end returns the reset
    observation, reward 0 and no termination, and ignores that copy's action. Gymnasium's
    observation wrappers (``gymnasium.wrappers.vector.NormalizeObservation``) need this mode.
  - ``DISABLED``: no auto-reset; reset finished copies with
    ``reset(options={"reset_mask": mask})`` before stepping them again.

* :class:`SingleTaskEnv`: ``gymnasium.make(id, render_mode="rgb_array")``, one copy that renders.

Both return the human reward as ``reward`` (``reward="task_score"`` for the sparse fitness, the
per-step ``step_score``) and put, per copy, the task score (``infos["task_score"]``) and the
human reward's terms (flat keys ``infos["reward_terms/<term>"]``) in ``infos``; the vector env
adds Gymnasium's ``_<key>`` masks (``True`` where the info belongs to the returned observation's
step: ``False`` for a copy auto-reset in this step, whose step info is in ``final_info``).

Seeding: ``reset(seed=s)`` with an int seeds copy ``i`` with child ``i`` of
``numpy.random.SeedSequence(s)`` (:meth:`BatchedTask.seed`); ``reset(seed=[s_0, ..., s_{N-1}])``
seeds copy ``i`` as ``gymnasium.make(id).reset(seed=s_i)`` seeds its one copy (``None`` entries
draw a fresh seed). Unseeded envs draw a random seed at construction; the seed in force is
``env.unwrapped.seed_used`` (an int or a list), so ``reset(seed=env.unwrapped.seed_used)``
replays a run.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from types import FrameType
from typing import Any, TypeGuard

import gymnasium
import mujoco
import numpy as np
import torch
from gymnasium.vector import AutoresetMode

from roska.envs.base import BatchedTask

REWARDS = ("human", "task_score")
#: prefix of the flat reward-term keys in ``infos``
TERM_PREFIX = "reward_terms/"

Seed = int | Sequence[int | None] | None


def _spaces(task: BatchedTask) -> tuple[gymnasium.spaces.Box, gymnasium.spaces.Box]:
    obs = gymnasium.spaces.Box(-np.inf, np.inf, (task.observation_dim,), np.float32)
    act = gymnasium.spaces.Box(-1.0, 1.0, (task.action_dim,), np.float32)
    return obs, act


def _check_reward(reward: str) -> str:
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
    return reward


def autoreset_mode_of(mode: AutoresetMode | str) -> AutoresetMode:
    """``mode`` as an :class:`AutoresetMode`: the enum, its value (``"SameStep"``) or its name in
    any case, with or without underscores (``"same_step"``, ``"NEXT_STEP"``, ``"disabled"``)."""
    if isinstance(mode, AutoresetMode):
        return mode
    if isinstance(mode, str):
        key = mode.replace("_", "").replace("-", "").lower()
        for m in AutoresetMode:
            if key == m.value.lower():
                return m
    raise ValueError(
        f"autoreset_mode must be one of {[m.name for m in AutoresetMode]} "
        f"(gymnasium.vector.AutoresetMode or its name), got {mode!r}"
    )


def draw_seed() -> int:
    """A fresh random seed (63 bits, from the OS's entropy) for an unseeded env."""
    return int(np.random.default_rng().integers(2**63))


def seed_copies(task: BatchedTask, ids: np.ndarray, seeds: Sequence[int]) -> None:
    """Seed copy ``ids[k]`` with ``seeds[k]`` as a one-copy task seeded ``seeds[k]`` is seeded
    (child 0 of ``SeedSequence(seeds[k])``), leaving the other copies' generators alone."""
    for i, s in zip(ids, seeds, strict=True):
        task._rngs[int(i)] = np.random.default_rng(np.random.SeedSequence(int(s)).spawn(1)[0])


def _is_int(x: object) -> TypeGuard[int | np.integer]:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool)


def _resolve_seeds(seed: Sequence[int | None], n: int) -> list[int]:
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(
            f"a list of seeds must have one per copy: num_envs={n}, got {len(seeds)} seeds"
        )
    for s in seeds:
        if s is not None and not (_is_int(s) and s >= 0):
            raise ValueError(f"seeds must be non-negative ints or None, got {s!r}")
    return [draw_seed() if s is None else int(s) for s in seeds]


class BatchedVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of a task as a Gymnasium ``VectorEnv`` (no per-copy wrapper).

    Args:
        task_cls: the :class:`BatchedTask` subclass, or a factory ``(num_envs=..., **kwargs)``.
        num_envs: number of copies.
        reward: ``"human"`` or ``"task_score"``, what ``step`` returns as reward.
        with_reward_state: also return the reward-input state in ``infos["reward_state"]``
            (the whole batch, without masks; in ``SAME_STEP`` mode the state of the step, before
            the auto-reset).
        autoreset_mode: ``SAME_STEP`` (default), ``NEXT_STEP`` or ``DISABLED`` (an
            :class:`AutoresetMode` or its name); see the module docstring.
        **task_kwargs: the task's constructor arguments (its configuration). Without a
            ``seed`` a random one is drawn (``seed_used``).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(
        self,
        task_cls: Callable[..., BatchedTask],
        num_envs: int,
        reward: str = "human",
        with_reward_state: bool = False,
        autoreset_mode: AutoresetMode | str = AutoresetMode.SAME_STEP,
        **task_kwargs: Any,
    ) -> None:
        self.reward = _check_reward(reward)
        self.with_reward_state = with_reward_state
        self.autoreset_mode = autoreset_mode_of(autoreset_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        seed = task_kwargs.pop("seed", None)
        #: the seed in force: the constructor's (drawn when none was given) or the last
        #: ``reset`` that seeded every copy (an int, or a list of one seed per copy)
        self.seed_used: int | list[int] = draw_seed() if seed is None else seed
        self.task = task_cls(num_envs=num_envs, seed=self.seed_used, **task_kwargs)
        # the task's constructor resets (drawing from its generators): seed afresh, so that the
        # first reset() is reset(seed=seed_used)
        self.task.seed(self.seed_used)
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _spaces(self.task)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)
        # copies whose episode ended on the last step (NEXT_STEP: reset on the next step;
        # DISABLED: to be reset by the caller)
        self._ended = np.zeros(num_envs, dtype=np.bool_)

    # -- reset -----------------------------------------------------------------------------
    def _reset_mask(self, options: dict[str, Any]) -> np.ndarray | None:
        mask = options.pop("reset_mask", None)
        if mask is None:
            return None
        if not isinstance(mask, np.ndarray):
            raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
        if mask.shape != (self.num_envs,):
            raise ValueError(
                f"`options['reset_mask']` must have shape `({self.num_envs},)`, got {mask.shape}"
            )
        if mask.dtype != np.bool_:
            raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
        if not mask.any():
            raise ValueError("`options['reset_mask']` must contain at least one True value")
        return mask

    def reset(
        self, *, seed: Seed = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every copy, or those of ``options["reset_mask"]`` (a bool array ``[N]``).

        Args:
            seed: ``None`` (the generators go on), an int (copy ``i`` gets child ``i`` of
                ``SeedSequence(seed)``) or one seed per copy (``None`` entries drawn afresh);
                with a ``reset_mask``, only the masked copies are seeded.
            options: ``{"reset_mask": mask}`` for a partial reset; nothing else is read.
        """
        options = dict(options or {})
        mask = self._reset_mask(options)
        n = self.num_envs
        ids = np.arange(n) if mask is None else np.flatnonzero(mask)
        if seed is not None:
            if _is_int(seed):
                if seed < 0:
                    raise ValueError(f"seed must be a non-negative int, got {seed}")
                super().reset(seed=int(seed))
                if mask is None:
                    self.task.seed(int(seed))
                    self.seed_used = int(seed)
                else:
                    children = np.random.SeedSequence(int(seed)).spawn(n)
                    for i in ids:
                        self.task._rngs[int(i)] = np.random.default_rng(children[int(i)])
            elif isinstance(seed, (Sequence, np.ndarray)) and not isinstance(seed, str):
                seeds = _resolve_seeds(seed, n)
                seed_copies(self.task, ids, [seeds[int(i)] for i in ids])
                if mask is None:
                    self.seed_used = seeds
            else:
                raise TypeError(f"seed must be None, an int or a list of ints, got {type(seed)}")
        obs = self.task.reset(None if mask is None else ids)
        self._ended[ids] = False
        return obs.numpy().copy(), {}

    # -- step ------------------------------------------------------------------------------
    def _infos(self, out: Any, valid: np.ndarray) -> dict[str, Any]:
        infos: dict[str, Any] = {
            "task_score": out.task_score.numpy().copy(),
            "_task_score": valid.copy(),
        }
        for k, v in out.human_terms.items():
            infos[TERM_PREFIX + k] = v.numpy().copy()
            infos["_" + TERM_PREFIX + k] = valid.copy()
        return infos

    def _step_next(self, actions: torch.Tensor, ended: np.ndarray) -> Any:
        """One step where copies ``ended`` start afresh (NEXT_STEP), their actions ignored.

        The batch steps every copy, so the ended ones take a placeholder step (zero action)
        whose results are dropped: their episode ends are kept out of the task's per-episode
        score, their generators are put back, and then they are reset, to the state the
        same-step mode would have reset them to.
        """
        ids = np.flatnonzero(ended)
        task = self.task
        states = [task._rngs[int(i)].bit_generator.state for i in ids]
        actions = actions.clone()
        actions[torch.from_numpy(ids)] = 0.0
        keep = torch.from_numpy(~ended)
        episode_score = task._episode_score
        task._episode_score = lambda step_score, done: episode_score(step_score, done & keep)  # type: ignore[method-assign]
        try:
            out = task.step(actions)
        finally:
            del task._episode_score
        for i, state in zip(ids, states, strict=True):
            task._rngs[int(i)].bit_generator.state = state
        out.observation = task.reset(ids)
        gone = torch.from_numpy(ended)
        # their entries are Gymnasium's reset step: reward 0, not done, infos masked out (0)
        out.human_reward = torch.where(gone, 0.0, out.human_reward)
        out.step_score = torch.where(gone, 0.0, out.step_score)
        out.task_score = torch.where(gone, 0.0, out.task_score)
        out.human_terms = {k: torch.where(gone, 0.0, v) for k, v in out.human_terms.items()}
        out.terminated = out.terminated & ~gone
        out.truncated = out.truncated & ~gone
        return out

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        acts = torch.as_tensor(np.asarray(actions), dtype=torch.float32)
        mode = self.autoreset_mode
        ended = self._ended.copy()
        if mode == AutoresetMode.DISABLED and ended.any():
            raise RuntimeError(
                f"copies {np.flatnonzero(ended).tolist()} ended their episodes and "
                "autoreset_mode is DISABLED: reset them with "
                "reset(options={'reset_mask': mask}) before stepping them again"
            )
        if mode == AutoresetMode.NEXT_STEP and ended.any():
            out = self._step_next(acts, ended)
        else:
            ended[:] = False
            out = self.task.step(acts)
        reward = out.human_reward if self.reward == "human" else out.step_score
        term = out.terminated.numpy().copy()
        trunc = out.truncated.numpy().copy()
        done = term | trunc
        obs = out.observation.numpy().copy()
        same_step = mode == AutoresetMode.SAME_STEP and done.any()
        # an info belongs to the returned observation's step: not to a copy reset in this step
        infos = self._infos(out, ~(ended | done) if same_step else ~ended)
        if self.with_reward_state:
            infos["reward_state"] = {
                k: (v.numpy().copy() if isinstance(v, torch.Tensor) else v)
                for k, v in self.task.reward_state.items()
            }
        if same_step:
            ids = np.flatnonzero(done)
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in ids:
                final_obs[i] = obs[i].copy()
            final_info: dict[str, Any] = {}
            for k, v in infos.items():
                if k.startswith("_") or k == "reward_state":
                    continue
                final_info[k] = np.where(done, v, np.zeros_like(v))
                final_info["_" + k] = done.copy()
            infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
            infos["final_info"], infos["_final_info"] = final_info, done.copy()
            obs = self.task.reset(ids).numpy().copy()
        elif mode != AutoresetMode.SAME_STEP:
            self._ended = done.copy()
        return obs, reward.numpy().copy(), term, trunc, infos

    def close_extras(self, **kwargs: Any) -> None:
        self.task.close()


def _torchrl_gym_env_num_envs() -> int:
    """``num_envs`` of a torchrl ``GymEnv`` building this env, if one is (else 0).

    torchrl's ``GymEnv(id, num_envs=N)`` vectorises N single envs in a Gymnasium
    ``AsyncVectorEnv`` with Gymnasium's next-step auto-reset, whose episode ends torchrl 0.14
    misreads (the terminal observation comes out as zeros, the reset step as a transition), so
    roska refuses it with a pointer to the batched routes.
    """
    frame: FrameType | None = sys._getframe(1)
    while frame is not None:
        if frame.f_code.co_name == "_build_env" and str(
            frame.f_globals.get("__name__", "")
        ).startswith("torchrl.envs.libs.gym"):
            n = frame.f_locals.get("num_envs", 0)
            return int(n) if _is_int(n) else 0
        frame = frame.f_back
    return 0


class SingleTaskEnv(gymnasium.Env):
    """One copy of a task, for rendering and Gymnasium tooling.

    Args:
        task_cls: the :class:`BatchedTask` subclass, or a factory ``(num_envs=..., **kwargs)``.
        render_mode: ``None`` or ``"rgb_array"``.
        width, height: render size in pixels.
        reward: ``"human"`` or ``"task_score"``.
        camera: a camera name of the model, or ``None``: the task's ``render_camera`` if it
            names one, else a free camera tracking the root body.
        **task_kwargs: the task's constructor arguments. Without a ``seed`` a random one is
            drawn (``seed_used``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        task_cls: Callable[..., BatchedTask],
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        reward: str = "human",
        camera: str | None = None,
        **task_kwargs: Any,
    ) -> None:
        if "frameskip" in task_kwargs:
            # torchrl's GymEnv passes frameskip= and drops it on this exact TypeError
            n = _torchrl_gym_env_num_envs()
            if n > 0:
                raise ValueError(
                    f"torchrl GymEnv(..., num_envs={n}) runs {n} one-copy roska envs in "
                    "subprocesses under Gymnasium's next-step auto-reset, which torchrl 0.14 "
                    "misreads (terminal observations become zeros). Use roska's batched env "
                    "instead: torchrl.envs.GymWrapper(gymnasium.make_vec(id, num_envs=N)) or "
                    "roska.rl.env.TaskEnv(roska.envs.make_task(name, num_envs=N)); see README "
                    "'Interop'."
                )
            raise TypeError(
                "SingleTaskEnv.__init__() got an unexpected keyword argument 'frameskip' "
                "(roska's tasks take frame_skip=, the physics substeps per step)"
            )
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.reward = _check_reward(reward)
        task_kwargs.setdefault("nthread", 1)
        seed = task_kwargs.pop("seed", None)
        #: the seed in force: the constructor's (drawn when none was given) or the last reset's
        self.seed_used: int = draw_seed() if seed is None else seed
        self.task = task_cls(num_envs=1, seed=self.seed_used, **task_kwargs)
        self.task.seed(self.seed_used)  # the first reset() is reset(seed=seed_used)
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
        if seed is not None:
            self.seed_used = int(seed)
        return self.task.reset(seed=seed)[0].numpy().copy(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        out = self.task.step(torch.as_tensor(np.asarray(action), dtype=torch.float32)[None])
        reward = out.human_reward if self.reward == "human" else out.step_score
        info: dict[str, Any] = {"task_score": np.float32(out.task_score[0])}
        for k, v in out.human_terms.items():
            info[TERM_PREFIX + k] = np.float32(v[0])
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
