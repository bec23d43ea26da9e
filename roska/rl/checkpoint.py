"""Self-describing policy checkpoints: what acting needs, and what it takes to rebuild it.

A policy file (:func:`save_policy`) is a ``torch.save`` of plain data and tensors, loadable with
``torch.load(path, weights_only=True)``::

    {"format": 1,
     "meta": {"format": 1, "roska_version": "0.1.0", "task": "ant", "task_kwargs": {...},
              "description": "...", "observation_dim": 60, "action_dim": 8,
              "ppo": {...PPOConfig as a dict...},
              "obs_norm": {"clip": 5.0, "eps": 1e-8}},
     "actor": {...}, "critic": {...}, "obs_norm": {...}, "value_norm": {...}}

``actor``, ``critic``, ``obs_norm`` and ``value_norm`` are the trainer state's entries
(:meth:`~roska.rl.trainer.PPOTrainer.state_dict`; ``{}`` where disabled). The optimiser, the
counters and the per-copy return normaliser are left out, so the file does not depend on how
many copies trained it. :func:`~roska.rl.evaluate.evaluate_policy` takes it as it takes a
trainer state.

:func:`load_policy` reads such a file, a run directory (its ``best/policy.pt``), or a plain
trainer state inside a run directory (what runs write today: the description then comes from
the run's ``config.yaml``).
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import os
import pickle
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf

from roska.config import PPOConfig
from roska.envs.base import BatchedTask
from roska.envs.registry import import_task_module, make_task
from roska.rl.actor_critic import DeterministicPolicy, GaussianActor
from roska.rl.transforms import RunningObsNorm
from roska.rundir import RunLayout

#: version of the policy-file layout
POLICY_FORMAT = 1
#: the trainer-state entries a policy file keeps
POLICY_KEYS = ("actor", "critic", "obs_norm", "value_norm")


class PolicyLoadError(RuntimeError):
    """A policy could not be loaded: missing file, not a roska run, or a damaged checkpoint."""


def _roska_version() -> str:
    try:
        return importlib.metadata.version("roska")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def policy_meta(
    task_name: str,
    task_kwargs: Mapping[str, Any],
    ppo_cfg: PPOConfig,
    observation_dim: int,
    action_dim: int,
    description: str = "",
) -> dict[str, Any]:
    """The description a policy file carries (plain data: str, numbers, lists, dicts)."""
    probe = RunningObsNorm(1)
    return {
        "format": POLICY_FORMAT,
        "roska_version": _roska_version(),
        "task": str(task_name),
        "task_kwargs": dict(task_kwargs),
        "description": str(description),
        "observation_dim": int(observation_dim),
        "action_dim": int(action_dim),
        "ppo": dataclasses.asdict(ppo_cfg),
        # RunningObsNorm's constructor settings (not part of its state dict)
        "obs_norm": {"clip": probe.clip, "eps": probe.eps},
    }


#: the self-describing policy file a run writes into ``best/`` (beside the trainer state
#: ``policy.pt``, whose hash the run's records verify)
ACTOR_FILE = "actor.pt"


def save_policy(path: str | os.PathLike, trainer_state: Mapping[str, Any],
                meta: Mapping[str, Any]) -> None:
    """Write a policy file from a trainer state and :func:`policy_meta` (atomically)."""
    path = os.fspath(path)
    obj = {"format": POLICY_FORMAT, "meta": dict(meta)}
    for key in POLICY_KEYS:
        obj[key] = {k: v.detach().clone() for k, v in (trainer_state.get(key) or {}).items()}
    tmp = path + ".tmp"
    torch.save(obj, tmp)
    os.replace(tmp, path)


@dataclasses.dataclass
class LoadedPolicy:
    """A policy loaded by :func:`load_policy`.

    Attributes:
        path: the file it was read from.
        meta: its description (:func:`policy_meta`).
        state: ``actor``, ``critic``, ``obs_norm``, ``value_norm`` (a state
            :class:`~roska.rl.actor_critic.DeterministicPolicy` and
            :func:`~roska.rl.evaluate.evaluate_policy` take, with :attr:`obs_norm_settings`).
        actor: the Gaussian actor with its weights (``actor.net`` is the network
            ``obs -> (mean, std)``).
        obs_norm: the observation normaliser with its statistics (``None``: trained without).
        ppo: the PPO config it was trained with.
    """

    path: Path
    meta: dict[str, Any]
    state: dict[str, Any]
    actor: GaussianActor
    obs_norm: RunningObsNorm | None
    ppo: PPOConfig

    @property
    def task_name(self) -> str:
        return self.meta["task"]

    @property
    def task_kwargs(self) -> dict[str, Any]:
        return dict(self.meta["task_kwargs"])

    @property
    def observation_dim(self) -> int:
        return int(self.meta["observation_dim"])

    @property
    def action_dim(self) -> int:
        return int(self.meta["action_dim"])

    @property
    def obs_norm_settings(self) -> dict[str, float] | None:
        """The observation normaliser's settings (``clip``, ``eps``) the file records, for
        :func:`~roska.rl.actor_critic.policy_from_state` (``None``: the defaults)."""
        opts = self.meta.get("obs_norm")
        return dict(opts) if opts else None

    def make_task(self, num_envs: int, **overrides: Any) -> BatchedTask:
        """The policy's task with ``num_envs`` copies (its kwargs, updated by ``overrides``)."""
        task = make_task(self.task_name, num_envs=num_envs, **{**self.task_kwargs, **overrides})
        if (task.observation_dim, task.action_dim) != (self.observation_dim, self.action_dim):
            task.close()
            raise PolicyLoadError(
                f"{self.path}: the policy expects observations of {self.observation_dim} and "
                f"actions of {self.action_dim}, the task {self.task_name!r} has "
                f"{task.observation_dim} and {task.action_dim}"
            )
        return task

    def deterministic(self) -> DeterministicPolicy:
        """Its :class:`~roska.rl.actor_critic.DeterministicPolicy` (``obs [N, O] -> action
        [N, A]``), rebuilt from :attr:`state` with the file's observation-normaliser settings."""
        return DeterministicPolicy(
            self.state, self.observation_dim, self.action_dim, self.ppo, self.obs_norm_settings
        )


def _ppo_from(d: Mapping[str, Any]) -> PPOConfig:
    """A :class:`PPOConfig` from a dict (keys it does not know are ignored)."""
    known = {f.name for f in dataclasses.fields(PPOConfig)}
    return PPOConfig(**{k: v for k, v in d.items() if k in known})


def _read(path: Path) -> Any:
    if not path.is_file():
        raise PolicyLoadError(f"{path}: no such checkpoint file")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, EOFError, OSError, pickle.UnpicklingError, zipfile.BadZipFile,
            ValueError) as err:
        raise PolicyLoadError(
            f"{path}: not a readable roska checkpoint (truncated or damaged?): "
            f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"
        ) from err


def _run_dir_of(path: Path) -> Path | None:
    """The run directory holding ``path`` (the nearest parent with a ``config.yaml``)."""
    for parent in path.resolve().parents:
        if RunLayout(parent).config_file.is_file():
            return parent
    return None


def _import_task_module_of(path: Path) -> None:
    """Import the ``task.module`` of the run holding ``path`` (a task of your own registers
    there), so the policy's task can be built; nothing for roska's tasks or outside a run."""
    run = _run_dir_of(path)
    if run is None:
        return
    try:
        cfg = OmegaConf.load(RunLayout(run).config_file)
        task = cfg.get("task") if isinstance(cfg, DictConfig) else None
        module = str((task.get("module") if isinstance(task, DictConfig) else None) or "")
    except Exception:  # an unreadable config is meta_from_run's to report
        return
    try:
        import_task_module(module)
    except ImportError as err:
        raise PolicyLoadError(
            f"{run}: the run's task.module {module!r} does not import ({err}); run from the "
            "directory the run was started in"
        ) from err


def meta_from_run(run_dir: str | os.PathLike) -> dict[str, Any]:
    """:func:`policy_meta` of a run's policies, from its ``config.yaml`` (task, kwargs, PPO);
    the sizes from a one-copy instance of the task."""
    cfg_path = RunLayout(run_dir).config_file
    try:
        cfg = OmegaConf.to_container(OmegaConf.load(cfg_path), resolve=True)
        if not isinstance(cfg, dict):
            raise TypeError(f"a mapping expected, got {type(cfg).__name__}")
        task_cfg, ppo = cfg["task"], _ppo_from(cfg.get("ppo") or {})
        name, kwargs = str(task_cfg["name"]), dict(task_cfg.get("kwargs") or {})
        description = str(task_cfg.get("description", ""))
    except Exception as err:
        raise PolicyLoadError(
            f"{cfg_path}: not a roska run's config (task.name, task.kwargs, ppo): {err}"
        ) from err
    task = make_task(name, num_envs=1, **kwargs)
    try:
        dims = task.observation_dim, task.action_dim
    finally:
        task.close()
    return policy_meta(name, kwargs, ppo, *dims, description=description)


def load_policy(path_or_run_dir: str | os.PathLike) -> LoadedPolicy:
    """Load a policy: a :func:`save_policy` file, a run directory, or a run's trainer state.

    A run directory means its ``best/actor.pt`` (the self-describing file runs write beside
    the trainer state), else its ``best/policy.pt``. A plain trainer state (no ``"format"``, as
    runs write today) is described by the ``config.yaml`` of the run directory holding it.
    The result does not depend on the number of copies that trained it.

    Raises:
        PolicyLoadError: a missing file, a directory that is not a roska run, a damaged
            checkpoint or one that does not fit its description; the message names the file.
    """
    p = Path(path_or_run_dir)
    layout = RunLayout(p)
    if p.is_dir() and layout.best_actor.is_file():
        p = layout.best_actor
    if p.is_dir():
        f = layout.best_policy
        if not f.is_file():
            what = "a roska run directory" if layout.config_file.is_file() else "not a roska run"
            raise PolicyLoadError(
                f"{p}: {what} without a best policy ({f} is missing; a run writes it when "
                "its first candidate finishes)"
            )
        p = f
    elif not p.exists():
        raise PolicyLoadError(f"{p}: no such run directory or checkpoint file")
    _import_task_module_of(p)
    obj = _read(p)
    if not isinstance(obj, Mapping) or "actor" not in obj:
        raise PolicyLoadError(f"{p}: not a roska policy checkpoint (no 'actor' entry)")
    if "format" in obj:
        if obj["format"] != POLICY_FORMAT:
            raise PolicyLoadError(
                f"{p}: policy format {obj['format']!r}; this roska reads format {POLICY_FORMAT}"
            )
        meta = dict(obj["meta"])
    else:
        run = _run_dir_of(p)
        if run is None:
            raise PolicyLoadError(
                f"{p}: a trainer state without a description, and no run directory "
                "(config.yaml) above it to describe it"
            )
        meta = meta_from_run(run)
    state = {k: dict(obj.get(k) or {}) for k in POLICY_KEYS}
    try:
        ppo = _ppo_from(meta["ppo"])
        obs_dim, act_dim = int(meta["observation_dim"]), int(meta["action_dim"])
        policy = DeterministicPolicy(state, obs_dim, act_dim, ppo, meta.get("obs_norm") or None)
    except (KeyError, RuntimeError, TypeError, ValueError) as err:
        raise PolicyLoadError(
            f"{p}: the checkpoint does not fit its description "
            f"({type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''})"
        ) from err
    return LoadedPolicy(
        path=p, meta=meta, state=state, actor=policy.actor, obs_norm=policy.norm, ppo=ppo
    )
