"""Typed configuration: the dataclass schemas behind Hydra's ``conf/`` groups.

Every group (``task/ method/ llm/ ppo/ scale/``) is validated against these schemas when Hydra
composes the config, so a misspelt key or a wrong type fails at start-up. Values derived from
the config (frames per epoch, TTS) are computed in code, never written back.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import importlib.util
import typing
from dataclasses import dataclass, field
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from roska.resources import resource_dir

#: The scale budgets a method row may name (``scale.epochs_<name>``); ``best_first`` is
#: ``epochs_best_first``, or ``epochs_best`` when that is 0.
BUDGETS = ("eureka", "init", "best", "best_first", "bo", "post", "uniform")
SEARCHES = ("scbo", "uniform", "fixed", "none")
REWARD_SOURCES = ("designer", "human", "sparse")
FEEDBACK = ("best", "winner")
#: ``ppo.update_precision``: the dtype of the update's matrix products
UPDATE_PRECISIONS = ("float32", "bfloat16")
#: What a fixed-reward row's ``method.epochs`` may name (or a positive epoch count).
EPOCHS = ("t_eureka", "sequential", "tts")
#: The package's config directory (Hydra's ``config_path`` of :mod:`roska.main`).
CONF_DIR = resource_dir("conf")


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key."""


def _check(cond: bool, key: str, msg: str) -> None:
    if not cond:
        raise ConfigError(f"{key}: {msg}")


@dataclass
class TaskConfig:
    """A task: its registered name, the instruction the designer receives, constructor kwargs.

    ``description`` is the language instruction put into the designer's prompt; empty: the task
    class's own description. ``module``: your own task's module (a dotted name importable from
    the current directory, or the path of a ``.py`` file) that registers it with
    :func:`roska.envs.register_task`; imported at start-up and by every training worker before
    the task is built (empty: a task of roska's or of an installed ``roska.tasks`` entry point).
    """

    name: str = "ant"
    description: str = ""
    kwargs: dict[str, Any] = field(default_factory=dict)
    module: str = ""


@dataclass
class PPOConfig:
    """PPO hyper-parameters; each task's ``conf/ppo/<task>.yaml`` follows its rl_games config.

    The defaults (``ppo=default``) are roska's original settings: separate actor and critic,
    no value clipping, bounds loss or value normalisation. The rl_games options:

    Attributes:
        num_minibatches: k > 0 splits each epoch's ``num_envs x horizon`` frames into k
            minibatches (rl_games' batch / ``minibatch_size``, kept whatever ``num_envs``);
            0: minibatches of ``minibatch_size`` frames.
        critic_coeff: weight of the squared value error (rl_games' ``critic_coef`` is twice
            this: it multiplies ``0.5 * c_loss``).
        max_grad_norm: global gradient-norm clip (``.inf``: none, rl_games'
            ``truncate_grads: False``).
        shared_trunk: one trunk ``actor_hidden`` feeds the mean and value heads (rl_games'
            ``separate: False``; ``critic_hidden`` must then equal ``actor_hidden``).
        clip_value: clip the value prediction to ``old value +- clip_epsilon`` (rl_games'
            ``clip_value``; the loss is the larger of the clipped and unclipped errors).
        bounds_loss_coef: weight of rl_games' soft bound on the action mean,
            ``sum_a(relu(|mu| - 1.1)^2)`` averaged over the minibatch.
        normalize_value: the critic predicts values normalised by running statistics of the
            value targets (rl_games' ``normalize_value``).
        reward_scale: rewards are multiplied by this before anything else (rl_games'
            ``reward_shaper.scale_value``); ``normalize_reward`` then divides by the running
            return's standard deviation.
        update_precision: ``float32`` (the default) or ``bfloat16``: the update's forward and
            backward matrix products in bfloat16 (``torch.autocast``; parameters, Adam, the
            loss, the advantage pass and collection stay float32). Faster only on CPUs with
            bfloat16 instructions (AVX512_BF16, AMX), slower elsewhere, and other numbers:
            a run in one precision does not reproduce a run in the other.
    """

    horizon: int = 32
    ppo_epochs: int = 5
    minibatch_size: int = 512
    num_minibatches: int = 0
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
    reward_scale: float = 1.0
    shared_trunk: bool = False
    clip_value: bool = False
    bounds_loss_coef: float = 0.0
    normalize_value: bool = False
    update_threads: int = 1
    update_precision: str = "float32"

    def validate(self) -> None:
        _check(self.horizon >= 1, "ppo.horizon", f"must be >= 1, got {self.horizon}")
        _check(self.ppo_epochs >= 1, "ppo.ppo_epochs", f"must be >= 1, got {self.ppo_epochs}")
        _check(self.minibatch_size >= 1, "ppo.minibatch_size", "must be >= 1")
        _check(self.num_minibatches >= 0, "ppo.num_minibatches", "must be >= 0")
        _check(
            0 < self.reward_scale < float("inf"), "ppo.reward_scale",
            f"must be finite and > 0, got {self.reward_scale}",
        )
        _check(self.bounds_loss_coef >= 0, "ppo.bounds_loss_coef", "must be >= 0")
        _check(self.lr > 0, "ppo.lr", f"must be > 0, got {self.lr}")
        _check(self.min_lr > 0, "ppo.min_lr", f"must be > 0, got {self.min_lr}")
        _check(
            self.min_lr <= self.lr <= self.max_lr, "ppo.lr",
            f"must lie in [ppo.min_lr, ppo.max_lr] = [{self.min_lr}, {self.max_lr}], got "
            f"{self.lr} (the adaptive schedule keeps the rate inside them)",
        )
        _check(self.kl_threshold > 0, "ppo.kl_threshold", f"must be > 0, got {self.kl_threshold}")
        _check(self.critic_coeff > 0, "ppo.critic_coeff", f"must be > 0, got {self.critic_coeff}")
        _check(self.init_log_std == self.init_log_std, "ppo.init_log_std", "must be a number")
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
        _check(
            self.update_precision in UPDATE_PRECISIONS,
            "ppo.update_precision",
            f"must be float32 or bfloat16, got {self.update_precision!r}",
        )
        _check(len(self.actor_hidden) > 0, "ppo.actor_hidden", "needs at least one layer")
        _check(len(self.critic_hidden) > 0, "ppo.critic_hidden", "needs at least one layer")
        _check(
            not self.shared_trunk or list(self.critic_hidden) == list(self.actor_hidden),
            "ppo.critic_hidden",
            f"with shared_trunk the critic uses the actor's trunk: must equal actor_hidden "
            f"{list(self.actor_hidden)}, got {list(self.critic_hidden)}",
        )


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
    eval_episodes: int = 64

    def validate(self) -> None:
        _check(self.num_envs >= 1, "scale.num_envs", f"must be >= 1, got {self.num_envs}")
        for f in dataclasses.fields(self):
            if f.name.startswith("epochs_"):
                v = getattr(self, f.name)
                low = 0 if f.name in ("epochs_best_first", "epochs_post", "epochs_best") else 1
                _check(v >= low, f"scale.{f.name}", f"must be >= {low}, got {v}")
        _check(self.rounds >= 1, "scale.rounds", "must be >= 1")
        _check(self.samples >= 1, "scale.samples", "must be >= 1")
        _check(self.eval_episodes >= 0, "scale.eval_episodes", "must be >= 0")

    def budget(self, expr: str) -> int:
        """Epochs of a method row's budget expression at this scale.

        ``"none"`` or ``"0"``: 0; ``"<name>"``: ``epochs_<name>`` (:data:`BUDGETS`);
        ``"<name>*<factor>"``: that, times ``factor``, rounded; ``"<int>"``: that many epochs.
        """
        name, factor = parse_budget(expr)
        if name is None:
            return int(factor)
        if name == "best_first":
            base = self.epochs_best_first or self.epochs_best
        else:
            base = getattr(self, f"epochs_{name}")
        return int(round(base * factor))


def parse_budget(expr: Any) -> tuple[str | None, float]:
    """``(scale budget name or None, factor or epochs)`` of a budget expression.

    Raises:
        ConfigError: the expression names no budget of :data:`BUDGETS` and is no epoch count.
    """
    text = str(expr).strip()
    if text in ("none", "0"):
        return None, 0
    if text.isdigit():
        return None, int(text)
    name, _, factor = text.partition("*")
    name = name.strip()
    if name not in BUDGETS:
        raise ConfigError(
            f"budget {text!r}: expected none, an epoch count, or one of {BUDGETS} "
            "(optionally '*<factor>')"
        )
    try:
        f = float(factor) if factor else 1.0
    except ValueError:
        raise ConfigError(f"budget {text!r}: factor {factor!r} is not a number") from None
    if not (f >= 0 and f == f):
        raise ConfigError(f"budget {text!r}: factor must be >= 0")
    return name, f


@dataclass
class MethodConfig:
    """A method as a schedule: one row of data that says what each batch trains, and how long.

    The orchestrator runs any row; nothing in roska compares a method's name. Budgets are
    expressions over the scale (:meth:`ScaleConfig.budget`): ``"init"`` is ``scale.epochs_init``,
    ``"best*1.12"`` is 1.12 x ``scale.epochs_best``, ``"none"`` is 0.

    Attributes:
        name: the method's name (any; used for directories, records and reports).
        description: one line for reports.
        rewards: where batch 0's rewards come from: ``designer`` (asked for K rewards) or a
            built-in reward (``human``, ``sparse``).
        revise: later batches ask the designer for new rewards; ``False``: every later
            candidate trains on ``R_best`` again (a control isolating the reward revisions).
        rounds: batches in all (``None``: ``scale.rounds``).
        samples: candidates per batch, K (``None``: ``scale.samples``).
        first: a batch-0 candidate's budget, trained from scratch (``init``: T_init, ``eureka``:
            T_eureka).
        evolve: later batches start from ``theta_best`` (``False``: from scratch for ``first``).
        search: how an evolved candidate's fusion ratio is chosen: ``scbo``, ``uniform``,
            ``fixed`` (``alpha``) or ``none`` (no fusion: training continues from theta_best).
        search_epochs: the budget of each alpha evaluation (``bo``: T_BO, ``uniform``: T_U).
        post: an evolved candidate's training after its search (``post``: T_post).
        extend_first: extra training of batch 0's winner (``best_first``).
        extend: extra training of a later batch's winner (``best``: T_best).
        feedback: whose reward and records the next request carries: ``best`` (theta_best's,
            ROSKA) or ``winner`` (the last batch's winner, Eureka).
        dynamic_population: a batch that does not beat theta_best keeps the same ``theta_0``
            (another population of the same DP-round); ``False``: each batch draws its own.
        initial_points: SC-BO's initial alphas (paper: 0, 0.2, ..., 1).
        bo_evaluations: J, SC-BO's evaluations in all (paper: 12).
        uniform_points: the uniform search's evenly spaced alphas (paper: 11).
        alpha: the fixed search's alpha (Table 2: 0, 0.5, 1).
        score_window: epochs averaged into s(alpha) (0: a quarter of the evaluation budget).
        epochs: a fixed-reward baseline's budget, in place of ``first`` (empty: ``first``):
            ``t_eureka`` (``scale.epochs_eureka``, the paper's), ``sequential`` (as many epochs
            as ``compare``'s final policy trains in sequence,
            :func:`~roska.metrics.sequential_epochs`), ``tts`` (``compare``'s whole planned TTS
            as one policy, :func:`~roska.metrics.planned_tts`) or an epoch count. Computed from
            ``compare``'s schedule at the run's scale, never from a run. Only for one-policy
            rows with a built-in reward (``rounds: 1``, ``samples: 1``, ``extend_first: none``).
        compare: the method row (``conf/method/<compare>.yaml``, or one on Hydra's search
            path) whose schedule ``epochs: sequential|tts`` matches.
    """

    name: str = "roska"
    description: str = ""
    rewards: str = "designer"
    revise: bool = True
    rounds: int | None = None
    samples: int | None = None
    first: str = "init"
    evolve: bool = True
    search: str = "scbo"
    search_epochs: str = "bo"
    post: str = "post"
    extend_first: str = "best_first"
    extend: str = "best"
    feedback: str = "best"
    dynamic_population: bool = True
    initial_points: list[float] = field(default_factory=lambda: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    bo_evaluations: int = 12
    uniform_points: int = 11
    alpha: float = 0.5
    score_window: int = 0
    epochs: str = ""
    compare: str = "roska"

    def validate(self) -> None:
        _check(bool(self.name) and "/" not in self.name, "method.name", "must be a plain name")
        _check(
            self.rewards in REWARD_SOURCES,
            "method.rewards",
            f"must be one of {REWARD_SOURCES}, got {self.rewards!r}",
        )
        _check(
            self.search in SEARCHES,
            "method.search",
            f"must be scbo, uniform, fixed or none, got {self.search!r}",
        )
        _check(
            self.feedback in FEEDBACK, "method.feedback",
            f"must be best or winner, got {self.feedback!r}",
        )
        for key in ("first", "search_epochs", "post", "extend_first", "extend"):
            try:
                parse_budget(getattr(self, key))
            except ConfigError as err:
                raise ConfigError(f"method.{key}: {err}") from None
        _check(self.rounds is None or self.rounds >= 1, "method.rounds", "must be >= 1")
        _check(self.samples is None or self.samples >= 1, "method.samples", "must be >= 1")
        _check(
            self.rewards == "designer" or not self.revise or (self.rounds or 1) == 1,
            "method.revise",
            "a built-in reward cannot be revised: set revise=false or rounds=1",
        )
        _check(
            all(0.0 <= a <= 1.0 for a in self.initial_points) and len(self.initial_points) > 0,
            "method.initial_points",
            f"must be alphas in [0, 1], got {list(self.initial_points)}",
        )
        pts = sorted(self.initial_points)
        _check(
            all(b - a > 1e-3 for a, b in zip(pts, pts[1:], strict=False)),
            "method.initial_points",
            f"must be distinct (more than 0.001 apart), got {list(self.initial_points)}",
        )
        _check(
            self.bo_evaluations >= len(self.initial_points),
            "method.bo_evaluations",
            f"J={self.bo_evaluations} must be >= the {len(self.initial_points)} initial points",
        )
        _check(self.uniform_points >= 2, "method.uniform_points", "must be >= 2")
        _check(0.0 <= self.alpha <= 1.0, "method.alpha", f"must be in [0, 1], got {self.alpha}")
        _check(self.score_window >= 0, "method.score_window", "must be >= 0")
        self._validate_epochs()

    def _validate_epochs(self) -> None:
        e = str(self.epochs).strip()
        if not e:
            return
        _check(
            e in EPOCHS or (e.isdigit() and int(e) > 0), "method.epochs",
            f"must be one of t_eureka, sequential, tts or a positive epoch count, got "
            f"{self.epochs!r}",
        )
        _check(
            self.rewards != "designer", "method.epochs",
            f"only a row whose reward is fixed (method.rewards=human or sparse) takes one "
            f"policy's budget from it; a designer row's rewards change between batches, so its "
            f"budget is its schedule (method.first, ...), got method.epochs={e!r}",
        )
        _check(
            self.rounds == 1 and self.samples == 1, "method.epochs",
            f"is one policy's whole training: needs method.rounds=1 and method.samples=1 (no "
            f"later batches, no evolution), got rounds={self.rounds}, samples={self.samples}",
        )
        _check(
            parse_budget(self.extend_first) == (None, 0), "method.epochs",
            f"is one policy's whole training: needs method.extend_first=none, got "
            f"{self.extend_first!r}",
        )
        if e in ("sequential", "tts"):
            _check(bool(self.compare) and "/" not in self.compare, "method.compare",
                   f"must name a method row, got {self.compare!r}")
            row = method_row(self.compare)
            _check(
                str(row.epochs).strip() not in ("sequential", "tts"), "method.compare",
                f"row {self.compare!r} takes its own budget from another row "
                f"(epochs={row.epochs}): compare with a row that has a schedule",
            )

    def num_rounds(self, scale: ScaleConfig) -> int:
        """N, batches in all, at ``scale``."""
        return self.rounds if self.rounds is not None else scale.rounds

    def num_samples(self, scale: ScaleConfig) -> int:
        """K, candidates per batch, at ``scale``."""
        return self.samples if self.samples is not None else scale.samples

    @property
    def evaluations(self) -> int:
        """Alpha evaluations of one evolved candidate's search (J; 1 fixed; 0 none)."""
        return {"scbo": self.bo_evaluations, "uniform": self.uniform_points, "fixed": 1,
                "none": 0}[self.search]


def method_row(name: str) -> MethodConfig:
    """The method row ``name`` (``conf/method/<name>.yaml``) as Hydra composes it.

    Its ``defaults`` are merged as for ``method=<name>``; inside a running app (or an
    ``initialize_*`` context) through that app's search path, so rows under
    ``hydra.searchpath`` are found too; otherwise from the package's ``conf/``.

    Raises:
        ConfigError: no such row, or it does not compose (names ``method.compare``).
    """
    live = GlobalHydra.instance().is_initialized()
    search = tuple(HydraConfig.get().searchpath) if live and HydraConfig.initialized() else ()
    return copy.deepcopy(_compose_row(name, search, live))


@functools.lru_cache(maxsize=32)
def _compose_row(name: str, search: tuple[str, ...], live: bool) -> MethodConfig:
    register_configs()
    overrides = [f"method={name}"]
    if search:
        overrides.append("hydra.searchpath=[" + ",".join(repr(str(p)) for p in search) + "]")
    try:
        if live:
            cfg = compose(config_name="config", overrides=overrides)
        else:
            with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
                cfg = compose(config_name="config", overrides=overrides)
        row = OmegaConf.to_object(cfg.method)
    except Exception as err:  # Hydra's missing-config and composition errors
        raise ConfigError(
            f"method.compare: no method row {name!r} to compare with "
            f"({type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''})"
        ) from None
    assert isinstance(row, MethodConfig)
    return row


@dataclass
class PriceConfig:
    """``llm.price``: what a model's tokens cost, in US dollars per million tokens.

    Set either (the other is then 0) to override litellm's cost map: ``llm.price.prompt_per_1m=
    0.15 llm.price.completion_per_1m=0.6``. Both unset: litellm's price (0.0, with a note, for a
    model it does not know).
    """

    prompt_per_1m: float | None = None
    completion_per_1m: float | None = None

    @property
    def is_set(self) -> bool:
        return self.prompt_per_1m is not None or self.completion_per_1m is not None

    def validate(self) -> None:
        for key in ("prompt_per_1m", "completion_per_1m"):
            v = getattr(self, key)
            _check(v is None or 0 <= v < float("inf"), f"llm.price.{key}",
                   f"must be a finite price >= 0 (US dollars per million tokens), got {v}")


@dataclass
class LLMConfig:
    """The reward designer: ``offline`` (embedded, seeded) or a litellm model string.

    ``cache`` records every litellm response under ``cache_dir`` (default: the run directory's
    ``llm_cache/``); ``replay`` answers from that cache only (no API call, no key; a request
    never recorded is an error). ``max_tokens`` caps each completion (``None``: the provider's
    default). ``api_key_env`` names the variable holding the key (``None``: the provider's
    usual one; ``""``: no key, for a server that needs none); a model served at a local
    ``api_base`` (localhost, 127.0.0.1, ::1) needs no key unless ``api_key_env`` names one.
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
    # offline designer only: how far a revision moves from the best reward, in [0, 1]
    # (0 re-tunes a constant or two, 0.3 = GPT-4o's revisions, 1 rewrites from the library)
    drift: float = 0.3
    # files designer only (provider: files): the directory whose *.md replies and *.py reward
    # files are the replies, in name order, K per request, cycling
    path: str = ""
    # litellm only: US dollars per million tokens, in place of litellm's cost map (for models
    # it does not price: local servers, new models); unset (None): litellm's price, if any
    price: PriceConfig = field(default_factory=PriceConfig)

    def validate(self) -> None:
        self.price.validate()


@dataclass
class EvalConfig:
    """The held-out evaluation every run ends with (:mod:`roska.rl.evaluate`).

    Attributes:
        episodes: complete episodes the final policy runs with deterministic actions on env
            seeds no training job used (``None``: the scale's ``eval_episodes``, 64 at
            ``small`` and ``paper``; 0: no evaluation).
        num_envs: copies run side by side (each one episode per round).
        bootstrap: resamples of the 95% interval over episodes.
        retrain_seeds: S > 0 also retrains the final reward from scratch with S seeds for
            ``scale.epochs_eureka`` epochs (Eureka's protocol): ``retrain_mts`` mean and std.
    """

    episodes: int | None = None
    num_envs: int = 64
    bootstrap: int = 2000
    retrain_seeds: int = 0

    def validate(self) -> None:
        _check(self.episodes is None or self.episodes >= 0, "eval.episodes",
               f"must be >= 0, got {self.episodes}")
        _check(self.num_envs >= 1, "eval.num_envs", f"must be >= 1, got {self.num_envs}")
        _check(self.bootstrap >= 1, "eval.bootstrap", "must be >= 1")
        _check(self.retrain_seeds >= 0, "eval.retrain_seeds", "must be >= 0")


#: the fitness options (:mod:`roska.fitness`)
FITNESSES = ("mts", "smoothed", "validation")
#: which state a candidate keeps (``policy.keep``)
KEEPS = ("best", "last")


@dataclass
class FitnessConfig:
    """The fitness: the one number every decision of a run uses (:mod:`roska.fitness`).

    The batch winner, ``theta_best``, the value V the dynamic population must beat, SC-BO's
    objective ``s(alpha)`` and a baseline's choice of best reward all use it. ``mts`` is the
    paper's per-epoch maximum; ``smoothed`` the maximum of a trailing mean over ``window``
    epochs; ``validation`` the deterministic policy's mean score on ``episodes`` validation
    episodes every ``every`` epochs (seeds no training job and no held-out test uses; the same
    episodes for every candidate of a run), its env steps counted as ``validation_frames``.

    Attributes:
        name: one of :data:`FITNESSES`.
        window: W, epochs of ``smoothed``'s moving mean (>= 1; 1 is ``mts``).
        every: E, epochs between validation rounds of ``validation`` (>= 1); a phase's last
            epoch is always validated.
        episodes: validation episodes per round (>= 1).
        margin_se: k >= 0: a candidate replaces ``theta_best`` only if
            ``f_new - f_best > k * sqrt(se_new**2 + se_best**2)`` (0: any improvement, the
            paper's rule; an unknown standard error counts as 0).
    """

    name: str = "mts"
    window: int = 10
    every: int = 10
    episodes: int = 16
    margin_se: float = 0.0

    def validate(self) -> None:
        _check(self.name in FITNESSES, "fitness.name",
               f"must be one of {', '.join(FITNESSES)}, got {self.name!r}")
        _check(self.window >= 1, "fitness.window", f"must be >= 1, got {self.window}")
        _check(self.every >= 1, "fitness.every", f"must be >= 1, got {self.every}")
        _check(self.episodes >= 1, "fitness.episodes", f"must be >= 1, got {self.episodes}")
        _check(self.margin_se >= 0, "fitness.margin_se", f"must be >= 0, got {self.margin_se}")


@dataclass
class PolicyConfig:
    """Which state of a candidate's training is kept, fused, evaluated and exported.

    The schema's default is ``last`` (what a run directory written before this option meant);
    ``conf/config.yaml`` sets ``best``.

    Attributes:
        keep: ``best``: the state its fitness scored (rl_games' best checkpoint): for a
            task-score fitness the state that collected the picked epoch, for ``validation``
            the state validated; ``last``: the state at the end of its training.
    """

    keep: str = "last"

    def validate(self) -> None:
        _check(self.keep in KEEPS, "policy.keep",
               f"must be one of {', '.join(KEEPS)}, got {self.keep!r}")


#: run-level and job loggers (:func:`roska.rl.loggers.make_logger_for`)
LOGGERS = ("csv", "tensorboard", "both", "wandb", "none")
#: where candidates train (:func:`roska.evolution.executors.make_executor`)
EXECUTORS = ("isolated", "pool", "inprocess", "ray")


@dataclass
class ExecutorConfig:
    """Where a round's K candidates train.

    Attributes:
        kind: ``isolated`` (default: one worker process at a time, with the run's thread
            settings), ``pool`` (``workers`` worker processes at once, one torch and one MuJoCo
            thread each), ``inprocess`` (this process: for debugging; a reward that crashes
            the process takes the run with it) or ``ray``.
        workers: worker processes of ``pool``.
        address: Ray's address (``None`` or ``local``: a local instance; ``auto``,
            ``host:port`` or ``ray://host:port``: a running cluster).
        memory_gb: memory ceiling of each worker process in GiB (0: 80% of the machine's
            memory, split between the workers).
        stall_timeout_s: a job that finishes no epoch for this long is stopped (a hang) ...
        stall_factor: ... or for this many median epoch times, whichever is longer.
        checkpoint_s: a training job writes a checkpoint every this many seconds (0: none):
            in its alpha search after a trial, in its final phase after an epoch; a run
            resumed after a kill continues each unfinished job from its checkpoint, exactly
            as it would have trained on (the same trials and epochs, bit for bit), so a kill
            costs at most this long of one job's training (plus the alpha trial it was in).
    """

    kind: str = "isolated"
    workers: int = 2
    address: str | None = None
    memory_gb: float = 0.0
    stall_timeout_s: float = 120.0
    stall_factor: float = 20.0
    checkpoint_s: float = 300.0

    def validate(self) -> None:
        _check(
            self.kind in EXECUTORS,
            "executor.kind",
            f"must be one of {', '.join(EXECUTORS)}, got {self.kind!r}",
        )
        _check(self.workers >= 1, "executor.workers", f"must be >= 1, got {self.workers}")
        _check(self.memory_gb >= 0, "executor.memory_gb", f"must be >= 0, got {self.memory_gb}")
        _check(self.stall_timeout_s > 0, "executor.stall_timeout_s",
               f"must be > 0, got {self.stall_timeout_s}")
        _check(self.stall_factor >= 1, "executor.stall_factor",
               f"must be >= 1, got {self.stall_factor}")
        _check(self.checkpoint_s >= 0, "executor.checkpoint_s",
               f"must be >= 0 (0: no checkpoints), got {self.checkpoint_s}")
        if self.kind == "ray":


            _check(importlib.util.find_spec("ray") is not None, "executor.kind",
                   "executor.kind=ray needs Ray: pip install 'roska[ray]' (or pip install ray)")


@dataclass
class RewardConfig:
    """Limits on a reward in training (the checks before training have their own).

    Attributes:
        max_step_ms: the longest a reward may take per env step, in milliseconds (3 steps in a
            row over it fail the candidate; 0: no limit). Built-in rewards take well under 1 ms
            on 32-64 copies.
    """

    max_step_ms: float = 50.0

    def validate(self) -> None:
        _check(self.max_step_ms >= 0, "reward.max_step_ms", f"must be >= 0, got {self.max_step_ms}")


@dataclass
class Config:
    """The whole run.

    ``resume``: a run directory of an interrupted run; its own ``config.yaml`` is used and the
    run continues there from its last completed candidate. Only overrides that do not change
    the experiment are applied (:data:`roska.rundir.SAFE_KEYS`); any other is refused.
    ``resume=auto``: the run directory is Hydra's (a fixed ``hydra.run.dir``, or a sweep's
    subdir); a run of the same config found there is continued, an empty one starts anew, and a
    run of another config there is refused naming the keys (the study's mode).

    ``results_dir``: where a finished run copies its small records
    (:func:`roska.publish.publish`), to ``<results_dir>/<run directory's name>/``; a run whose
    finished records of the same config are already there is skipped (its summary reported,
    nothing trained). ``None``: nothing is copied.

    ``torch_threads``: torch's intra-op threads in every process of the run (the run's own and
    each training worker's), set at start-up whatever ``OMP_NUM_THREADS`` the launcher left
    (Hydra's joblib launcher sets 1): some CPU kernels round differently with another count,
    so a seed gives the same numbers under any launcher. Collection runs with one thread and
    updates with ``ppo.update_threads`` inside that.
    ``logger``: :data:`LOGGERS`; ``wandb`` (the ``wandb`` extra) logs the run-level records to
    Weights & Biases (``WANDB_MODE=offline``: to files under the run directory only) and the
    jobs' scalars to CSV.

    ``design``: a study's design, for a sweep whose grid is not a full product: run name
    without the seed (``<task>_<method row>``, :meth:`design_name`, e.g. ``ant_roska`` or
    ``humanoid_roska_fixed_alpha1``) -> its number of seeds ``n`` (seeds ``0 .. n-1``). A job
    of the sweep that it does not hold is skipped before it writes anything
    (:meth:`outside_design`); empty (the default): every job runs. It selects jobs only, so a
    run's directory is compared without it (:data:`roska.rundir.SAFE_KEYS`).
    """

    task: TaskConfig = field(default_factory=TaskConfig)
    method: MethodConfig = field(default_factory=MethodConfig)
    llm: LLMConfig = field(default_factory=LLMConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    scale: ScaleConfig = field(default_factory=ScaleConfig)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    fitness: FitnessConfig = field(default_factory=FitnessConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    seed: int = 0
    resume: str | None = None
    results_dir: str | None = None
    logger: str = "csv"
    progress: bool = True
    mujoco_threads: int = 2
    torch_threads: int = 1
    design: dict[str, int] = field(default_factory=dict)

    def design_name(self) -> str:
        """The run's name without its seed, ``<task>_<method row>`` (:func:`row_dir_name`): the
        keys of ``design``, and the study's directory names before ``_seed<seed>``.

        >>> c = Config()
        >>> c.task.name, c.method.name = "ant", "roska_fixed"
        >>> c.method.search, c.method.alpha = "fixed", 1.0
        >>> c.design_name()
        'ant_roska_fixed_alpha1'
        """
        m = self.method
        return f"{self.task.name}_{row_dir_name(m.name, m.search, m.alpha)}"

    def outside_design(self) -> str | None:
        """Why this job is not in the study's ``design`` (``None``: it is, or there is none)."""
        if not self.design:
            return None
        name = self.design_name()
        if name not in self.design:
            return f"{name} is not in the study's design"
        if self.seed >= self.design[name]:
            return f"{name} has seeds 0-{self.design[name] - 1} in the study's design, not {self.seed}"
        return None

    def validate(self) -> None:
        self.llm.validate()
        self.ppo.validate()
        self.scale.validate()
        self.method.validate()
        self.executor.validate()
        self.reward.validate()
        self.eval.validate()
        self.fitness.validate()
        self.policy.validate()
        _check(
            self.logger in LOGGERS,
            "logger",
            f"must be one of {', '.join(LOGGERS)}, got {self.logger!r}",
        )
        _check(self.mujoco_threads >= 0, "mujoco_threads", "must be >= 0")
        if self.logger == "wandb":


            _check(importlib.util.find_spec("wandb") is not None, "logger",
                   "logger=wandb needs the wandb package: pip install 'roska[wandb]' (or pip "
                   "install wandb)")
        _check(self.torch_threads >= 1, "torch_threads",
               f"must be >= 1 (fixed in every process of the run), got {self.torch_threads}")
        _check(0 <= self.seed < 2**31, "seed", f"must be in [0, 2**31), got {self.seed}")
        _check(self.resume is None or self.resume.strip() != "", "resume",
               "must be a run directory or auto, got an empty string")
        for name, seeds in self.design.items():
            _check(bool(name.strip()), "design", "a run name (<task>_<method row>) is empty")
            _check(seeds >= 1, f"design.{name}", f"must be a number of seeds >= 1, got {seeds}")


def row_dir_name(name: str, search: str, alpha: float) -> str:
    """A method row's part of a run directory's name (the ``roska_row`` resolver of the
    study's ``hydra.sweep.subdir``): its name, and a fixed search's alpha, so that the rows
    of Table 2 (``method=roska_fixed method.alpha=0,0.5,1``) get a directory each.

    >>> row_dir_name("roska_fixed", "fixed", 1.0), row_dir_name("roska", "scbo", 0.5)
    ('roska_fixed_alpha1', 'roska')
    """
    return f"{name}_alpha{float(alpha):g}" if search == "fixed" else name


def register_configs() -> None:
    """Put the schemas into Hydra's ConfigStore (``roska_schema`` heads ``conf/config.yaml``)."""
    cs = ConfigStore.instance()
    cs.store(name="roska_schema", node=Config)


def to_dataclass(cfg: Any) -> Config:
    """A composed OmegaConf config as a validated :class:`Config` object."""
    obj = OmegaConf.to_object(cfg)
    if not isinstance(obj, Config):
        raise ConfigError("the config was not composed from roska_schema")
    obj.validate()
    return obj


def _schema_fields(cls: Any) -> dict[str, Any]:
    """``{field: its type}`` of a dataclass schema (types resolved)."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints.get(f.name) for f in dataclasses.fields(cls)}


def _closest(name: str, names: Any) -> str:
    close = difflib.get_close_matches(name, sorted(names), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def check_override_keys(argv: Any) -> None:
    """Refuse a command-line override whose top-level key is not a key of the config.

    ``tsk=ant`` and ``+tsk=ant`` alike (Hydra would refuse the first with a hint to write the
    second, which it then accepts, and the key would be ignored). Group options
    (``+study=cpu``, ``hydra/launcher=joblib``) and flags pass; deeper keys are checked after
    composition (:func:`check_config_keys`).

    Raises:
        ConfigError: naming the key and the closest known one.
    """
    known = set(_schema_fields(Config)) | {"hydra"}
    groups = {p.name for p in CONF_DIR.iterdir() if p.is_dir()}
    for arg in argv:
        if arg.startswith("-") or ("=" not in arg and not arg.startswith("~")):
            continue
        key = arg.split("=", 1)[0].lstrip("+~")
        root = key.split(".")[0].split("/")[0].strip()
        if root and root not in known and root not in groups:
            raise ConfigError(
                f"unknown key '{root}' in `{arg}`{_closest(root, known | groups)}; the keys are "
                + ", ".join(sorted(known - {"hydra"}))
            )


def check_config_keys(cfg: Any) -> None:
    """Refuse keys of a composed config that its schema does not have (at any depth).

    Catches what ``+key=value`` or a config file of your own added: the typed config would
    drop it silently.

    Raises:
        ConfigError: naming the key's full path and the closest known one.
    """
    def walk(node: Any, schema: Any, prefix: str) -> None:
        fields = _schema_fields(schema)
        for key in node.keys() if isinstance(node, DictConfig) else ():
            if key not in fields:
                raise ConfigError(
                    f"unknown key '{prefix}{key!s}'{_closest(str(key), fields)}; the keys of "
                    f"{prefix.rstrip('.') or 'the config'} are " + ", ".join(sorted(fields))
                )
            sub = fields[key]
            if dataclasses.is_dataclass(sub):
                walk(node[key], sub, f"{prefix}{key}.")

    walk(cfg, Config, "")

