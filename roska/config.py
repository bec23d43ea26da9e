"""Typed configuration: the dataclass schemas behind Hydra's ``conf/`` groups.

Every group (``task/ method/ llm/ ppo/ scale/``) is validated against these schemas when Hydra
composes the config, so a misspelt key or a wrong type fails at start-up. Values derived from
the config (frames per epoch, TTS) are computed in code, never written back.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore

METHODS = ("human", "sparse", "eureka", "roska", "roska_u", "roska_fixed")


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key."""


def _check(cond: bool, key: str, msg: str) -> None:
    if not cond:
        raise ConfigError(f"{key}: {msg}")


@dataclass
class TaskConfig:
    """A task: its registered name, a plain-words description, and constructor kwargs."""

    name: str = "ant"
    description: str = ""
    kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class PPOConfig:
    """PPO hyper-parameters (rl_games-like defaults of IsaacGymEnvs' locomotion tasks)."""

    horizon: int = 32
    ppo_epochs: int = 5
    minibatch_size: int = 512
    lr: float = 3e-4
    lr_schedule: str = "adaptive"
    kl_threshold: float = 0.008
    min_lr: float = 1e-6
    max_lr: float = 1e-2
    gamma: float = 0.99
    lmbda: float = 0.95
    clip_epsilon: float = 0.2
    entropy_coeff: float = 0.0
    critic_coeff: float = 1.0
    max_grad_norm: float = 1.0
    actor_hidden: list[int] = field(default_factory=lambda: [256, 128, 64])
    critic_hidden: list[int] = field(default_factory=lambda: [256, 128, 64])
    activation: str = "elu"
    init_log_std: float = 0.0
    obs_norm: bool = True
    normalize_reward: bool = True
    update_threads: int = 1

    def validate(self) -> None:
        _check(self.horizon >= 1, "ppo.horizon", f"must be >= 1, got {self.horizon}")
        _check(self.ppo_epochs >= 1, "ppo.ppo_epochs", f"must be >= 1, got {self.ppo_epochs}")
        _check(self.minibatch_size >= 1, "ppo.minibatch_size", "must be >= 1")
        _check(self.lr > 0, "ppo.lr", f"must be > 0, got {self.lr}")
        _check(
            self.lr_schedule in ("adaptive", "constant"),
            "ppo.lr_schedule",
            f"must be 'adaptive' or 'constant', got {self.lr_schedule!r}",
        )
        _check(0 < self.gamma <= 1, "ppo.gamma", f"must be in (0, 1], got {self.gamma}")
        _check(0 <= self.lmbda <= 1, "ppo.lmbda", f"must be in [0, 1], got {self.lmbda}")
        _check(self.clip_epsilon > 0, "ppo.clip_epsilon", "must be > 0")
        _check(self.entropy_coeff >= 0, "ppo.entropy_coeff", "must be >= 0")
        _check(self.max_grad_norm > 0, "ppo.max_grad_norm", "must be > 0")
        _check(
            self.activation in ("elu", "relu", "tanh"),
            "ppo.activation",
            f"must be elu, relu or tanh, got {self.activation!r}",
        )
        _check(len(self.actor_hidden) > 0, "ppo.actor_hidden", "needs at least one layer")
        _check(len(self.critic_hidden) > 0, "ppo.critic_hidden", "needs at least one layer")


@dataclass
class ScaleConfig:
    """Budgets, in epochs (one epoch = ``num_envs x ppo.horizon`` frames + one PPO update).

    ``epochs_eureka`` is one from-scratch candidate's budget (Eureka's, and the ``human`` /
    ``sparse`` baselines'); the other ``epochs_*`` are the co-evolution phases of Algorithm 1:
    ``epochs_init`` (T_init, batch 0 from scratch), ``epochs_best_first`` (the first best's extra
    training; 0: same as ``epochs_best``), ``epochs_bo`` (T_BO per alpha evaluation),
    ``epochs_post`` (T_post after the search), ``epochs_best`` (T_best, a batch winner's extra
    training), ``epochs_uniform`` (ROSKA-U's epochs per alpha). ``rounds`` is N (LLM batches in
    all, dynamic-population batches included) and ``samples`` is K.
    """

    name: str = "small"
    num_envs: int = 64
    epochs_eureka: int = 300
    epochs_init: int = 50
    epochs_best: int = 250
    epochs_best_first: int = 0
    epochs_bo: int = 20
    epochs_post: int = 30
    epochs_uniform: int = 300
    rounds: int = 5
    samples: int = 6

    def validate(self) -> None:
        _check(self.num_envs >= 1, "scale.num_envs", f"must be >= 1, got {self.num_envs}")
        for f in dataclasses.fields(self):
            if f.name.startswith("epochs_"):
                v = getattr(self, f.name)
                low = 0 if f.name in ("epochs_best_first", "epochs_post", "epochs_best") else 1
                _check(v >= low, f"scale.{f.name}", f"must be >= {low}, got {v}")
        _check(self.rounds >= 1, "scale.rounds", "must be >= 1")
        _check(self.samples >= 1, "scale.samples", "must be >= 1")


@dataclass
class MethodConfig:
    """Which method runs: a baseline (``human``, ``sparse``), ``eureka`` or a ROSKA variant.

    Attributes:
        name: the method.
        search: policy evolution's alpha search: ``scbo`` (roska), ``uniform`` (roska_u),
            ``fixed`` (roska_fixed); ignored by the other methods.
        initial_points: SC-BO's initial alphas (paper: 0, 0.2, ..., 1).
        bo_evaluations: J, SC-BO's evaluations in all (paper: 12).
        uniform_points: ROSKA-U's evenly spaced alphas (paper: 11).
        alpha: roska_fixed's alpha (Table 2: 0, 0.5, 1).
        score_window: epochs averaged into s(alpha) (0: a quarter of T_BO).
    """

    name: str = "human"
    search: str = "scbo"
    initial_points: list[float] = field(default_factory=lambda: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    bo_evaluations: int = 12
    uniform_points: int = 11
    alpha: float = 0.5
    score_window: int = 0

    def validate(self) -> None:
        _check(self.name in METHODS, "method.name", f"must be one of {METHODS}, got {self.name!r}")
        _check(
            self.search in ("scbo", "uniform", "fixed"),
            "method.search",
            f"must be scbo, uniform or fixed, got {self.search!r}",
        )
        _check(
            all(0.0 <= a <= 1.0 for a in self.initial_points) and len(self.initial_points) > 0,
            "method.initial_points",
            f"must be alphas in [0, 1], got {list(self.initial_points)}",
        )
        _check(
            self.bo_evaluations >= len(self.initial_points),
            "method.bo_evaluations",
            f"J={self.bo_evaluations} must be >= the {len(self.initial_points)} initial points",
        )
        _check(self.uniform_points >= 2, "method.uniform_points", "must be >= 2")
        _check(0.0 <= self.alpha <= 1.0, "method.alpha", f"must be in [0, 1], got {self.alpha}")
        _check(self.score_window >= 0, "method.score_window", "must be >= 0")

    def make_search(self, seed: int):
        """The alpha search this method uses (:mod:`roska.evolution.search`)."""
        from roska.evolution.search import make_search

        if self.search == "scbo":
            return make_search(
                "scbo",
                initial_points=tuple(self.initial_points),
                num_evaluations=self.bo_evaluations,
                seed=seed,
            )
        if self.search == "uniform":
            return make_search("uniform", num_points=self.uniform_points)
        return make_search("fixed", alpha=self.alpha)


@dataclass
class LLMConfig:
    """The reward designer: ``offline`` (embedded, deterministic) or a litellm model string.

    ``cache`` records every litellm response under ``cache_dir`` (default: the run directory's
    ``llm_cache/``); ``replay`` answers from that cache only (no API call, no key; a request
    never recorded is an error). ``max_tokens`` caps each completion (``None``: the provider's
    default).
    """

    provider: str = "offline"
    model: str = "offline"
    temperature: float = 1.0
    timeout_s: float = 120.0
    max_retries: int = 4
    api_key_env: str | None = None
    api_base: str | None = None
    cache_dir: str | None = None
    cache: bool = True
    replay: bool = False
    max_tokens: int | None = None


@dataclass
class ExecutorConfig:
    """Where a round's K candidates train: ``inprocess``, ``pool`` (local processes) or ``ray``."""

    kind: str = "inprocess"
    workers: int = 2
    address: str | None = None

    def validate(self) -> None:
        _check(
            self.kind in ("inprocess", "pool", "ray"),
            "executor.kind",
            f"must be inprocess, pool or ray, got {self.kind!r}",
        )
        _check(self.workers >= 1, "executor.workers", f"must be >= 1, got {self.workers}")


@dataclass
class Config:
    """The whole run.

    ``resume``: a run directory of an interrupted run; its own ``config.yaml`` is used and the
    run continues there from its last completed candidate.
    """

    task: TaskConfig = field(default_factory=TaskConfig)
    method: MethodConfig = field(default_factory=MethodConfig)
    llm: LLMConfig = field(default_factory=LLMConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    scale: ScaleConfig = field(default_factory=ScaleConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    seed: int = 0
    resume: str | None = None
    logger: str = "csv"
    progress: bool = True
    mujoco_threads: int = 2

    def validate(self) -> None:
        self.ppo.validate()
        self.scale.validate()
        self.method.validate()
        self.executor.validate()
        _check(
            self.logger in ("csv", "tensorboard", "both", "none"),
            "logger",
            f"must be csv, tensorboard, both or none, got {self.logger!r}",
        )
        _check(self.mujoco_threads >= 0, "mujoco_threads", "must be >= 0")


def register_configs() -> None:
    """Put the schemas into Hydra's ConfigStore (``roska_schema`` heads ``conf/config.yaml``)."""
    cs = ConfigStore.instance()
    cs.store(name="roska_schema", node=Config)


def to_dataclass(cfg: Any) -> Config:
    """A composed OmegaConf config as a validated :class:`Config` object."""
    from omegaconf import OmegaConf

    obj = OmegaConf.to_object(cfg)
    if not isinstance(obj, Config):
        raise ConfigError("the config was not composed from roska_schema")
    obj.validate()
    return obj
