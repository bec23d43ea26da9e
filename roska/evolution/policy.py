"""Policy evolution (Eq. 7-10): fuse the best policy with a fresh init, search alpha, train on.

Only state_dicts and small records cross this module's boundary: a ``make_trainer`` callable
builds a fresh :class:`~roska.rl.trainer.PPOTrainer` (env, collector, reward) per evaluation.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any

import torch

from roska.config import PPOConfig
from roska.evolution.fusion import fuse_policy_state
from roska.evolution.keep import Keeper
from roska.evolution.search import AlphaSearch, EvalResult, Evaluate, SearchResult
from roska.fitness import Fitness
from roska.rl.trainer import EpochRecord, PPOTrainer, TrainingFailed, build_actor_critic

TrainerFactory = Callable[[], PPOTrainer]


def fresh_init_state(obs_dim: int, action_dim: int, cfg: PPOConfig, seed: int) -> dict[str, Any]:
    """``theta_0``: a fresh random actor and critic drawn from ``seed`` (global RNG untouched).

    Returns:
        ``{"actor": state_dict, "critic": state_dict}``.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        actor, critic = build_actor_critic(obs_dim, action_dim, cfg)
    return {"actor": actor.state_dict(), "critic": critic.state_dict()}


def window_score(records: Sequence[EpochRecord], window: int) -> float:
    """``s(alpha)``: mean task score over the last ``window`` epochs of ``records``.

    A short mean rather than the last epoch's value: one epoch's task score is noisy, and the
    last few epochs of a T_BO-epoch run are where the fused policies have diverged (Short-Cut BO).
    """
    if not records:
        return float("nan")
    tail = records[-max(1, window) :]
    return sum(r.task_score for r in tail) / len(tail)


@dataclasses.dataclass
class TrainedPolicy:
    """A policy after an evaluation: its trainer state and the records of its training.

    Attributes:
        state: the trainer's state at the end of the evaluation (training continues from it).
        records: the evaluation's epoch records.
        kept: the state its fitness scored (``policy.keep=best``), or ``None`` (the end).
        fitness: the fitness of its epochs (:mod:`roska.fitness`).
        validation_frames: env steps of its validation rounds.
    """

    state: dict[str, Any]
    records: list[EpochRecord]
    kept: dict[str, Any] | None = None
    fitness: Fitness = dataclasses.field(default_factory=Fitness)
    validation_frames: int = 0


#: a trial's keeper: the trainer (at the fused start) and the trial's epochs -> its Keeper
KeeperFactory = Callable[[PPOTrainer, int], Keeper]
#: s(alpha) and its standard error, from a trial's records and fitness
Objective = Callable[[Sequence[EpochRecord], Fitness], tuple[float, float]]


def fused_start(best: dict[str, Any], init: dict[str, Any], alpha: float) -> dict[str, Any]:
    """Eq. 7 on actor and critic; observation statistics from ``best``; fresh optimiser.

    The return-normalisation statistics are dropped: they describe the previous reward's
    returns, not the new one's. Epoch and frame counters restart at 0 (the budget of this phase
    is counted by its own records).
    """
    fused = fuse_policy_state(best, init, alpha)
    for key in ("reward_norm", "epoch", "frames", "lr"):
        fused.pop(key, None)
    return fused


def window_objective(window: int) -> Objective:
    """The paper's ``s(alpha)``: the mean of a trial's last ``window`` epochs, noise unknown."""
    return lambda records, _fitness: (window_score(records, window), math.nan)


def fitness_objective(records: Sequence[EpochRecord], fitness: Fitness) -> tuple[float, float]:
    """``s(alpha)`` as the trial's fitness, with its standard error (SC-BO's known noise)."""
    return fitness.value, fitness.se


def make_evaluate(
    make_trainer: TrainerFactory,
    best: dict[str, Any],
    init: dict[str, Any],
    epochs: int,
    score_window: int,
    keeper: KeeperFactory | None = None,
    objective: Objective | None = None,
) -> Callable[[float], EvalResult]:
    """The SC-BO objective: fuse at alpha, train ``epochs`` (T_BO), score the trial.

    Args:
        make_trainer: builds a trainer on the candidate reward.
        best: ``theta_best``'s trainer state.
        init: ``theta_0``.
        epochs: T_BO.
        score_window: the window of the default objective (:func:`window_objective`).
        keeper: follows each trial's fitness and keeps its scored state (``None``: none).
        objective: ``s(alpha)`` and its standard error (default: the window mean).

    A candidate whose reward turns non-finite scores ``nan`` (the search records it and never
    picks it); its completed epochs still count towards the budget.
    """
    score = objective or window_objective(score_window)

    def evaluate(alpha: float) -> EvalResult:
        trainer = make_trainer()
        trainer.load_state_dict(fused_start(best, init, alpha))
        k = keeper(trainer, epochs) if keeper is not None else None
        try:
            records = trainer.learn(epochs, callback=k)
        except TrainingFailed as err:
            n = len(err.records)
            trainer.close()
            return EvalResult(math.nan, n, n * trainer.frames_per_epoch, None)
        state = trainer.state_dict()
        trainer.close()
        fit = k.fitness() if k is not None else Fitness()
        value, se = score(records, fit)
        policy = TrainedPolicy(state, records, k.kept if k is not None else None, fit,
                               k.validation_frames if k is not None else 0)
        return EvalResult(value, len(records), len(records) * trainer.frames_per_epoch, policy,
                          se=se)

    return evaluate


def evolve_policy(
    search: AlphaSearch,
    make_trainer: TrainerFactory,
    best: dict[str, Any],
    init: dict[str, Any],
    epochs_bo: int,
    score_window: int | None = None,
    around: Callable[[Evaluate], Evaluate] | None = None,
    keeper: KeeperFactory | None = None,
    objective: Objective | None = None,
) -> SearchResult:
    """Search the fusion ratio for one candidate reward (Eq. 9).

    Args:
        search: SC-BO, uniform or fixed alpha (:mod:`roska.evolution.search`).
        make_trainer: builds a trainer on the candidate reward (same seed every call, so the
            alphas are compared on common random numbers).
        best: ``theta_best``'s trainer state.
        init: ``theta_0`` (:func:`fresh_init_state`).
        epochs_bo: T_BO, epochs per evaluation.
        score_window: epochs averaged into ``s(alpha)``; default a quarter of T_BO.
        around: wraps the objective before the search gets it (a job's checkpoint of its
            trials, :mod:`roska.evolution.jobs`); ``None``: the objective itself.
        keeper, objective: as :func:`make_evaluate`.

    Returns:
        The search result; ``best_state`` is the :class:`TrainedPolicy` of the best alpha,
        from which training continues (the paper's +T_post epochs).
    """
    window = score_window if score_window is not None else max(1, epochs_bo // 4)
    evaluate = make_evaluate(make_trainer, best, init, epochs_bo, window, keeper, objective)
    return search.run(evaluate if around is None else around(evaluate))
