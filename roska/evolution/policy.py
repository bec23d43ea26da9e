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
from roska.evolution.search import AlphaSearch, EvalResult, Evaluate, SearchResult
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
    """A policy after an evaluation: its trainer state and the records of its training."""

    state: dict[str, Any]
    records: list[EpochRecord]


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


def make_evaluate(
    make_trainer: TrainerFactory,
    best: dict[str, Any],
    init: dict[str, Any],
    epochs: int,
    score_window: int,
) -> Callable[[float], EvalResult]:
    """The SC-BO objective: fuse at alpha, train ``epochs`` (T_BO), score by the window mean.

    A candidate whose reward turns non-finite scores ``nan`` (the search records it and never
    picks it); its completed epochs still count towards the budget.
    """

    def evaluate(alpha: float) -> EvalResult:
        trainer = make_trainer()
        trainer.load_state_dict(fused_start(best, init, alpha))
        try:
            records = trainer.learn(epochs)
        except TrainingFailed as err:
            n = len(err.records)
            trainer.close()
            return EvalResult(math.nan, n, n * trainer.frames_per_epoch, None)
        state = trainer.state_dict()
        trainer.close()
        return EvalResult(
            window_score(records, score_window),
            len(records),
            len(records) * trainer.frames_per_epoch,
            TrainedPolicy(state, records),
        )

    return evaluate


def evolve_policy(
    search: AlphaSearch,
    make_trainer: TrainerFactory,
    best: dict[str, Any],
    init: dict[str, Any],
    epochs_bo: int,
    score_window: int | None = None,
    around: Callable[[Evaluate], Evaluate] | None = None,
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

    Returns:
        The search result; ``best_state`` is the :class:`TrainedPolicy` of the best alpha,
        from which training continues (the paper's +T_post epochs).
    """
    window = score_window if score_window is not None else max(1, epochs_bo // 4)
    evaluate = make_evaluate(make_trainer, best, init, epochs_bo, window)
    return search.run(evaluate if around is None else around(evaluate))
