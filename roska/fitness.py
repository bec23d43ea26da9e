"""The fitness: the one number each decision of a run uses, with its standard error.

A candidate's last training phase yields a series of per-epoch mean task scores
``s_0 .. s_{n-1}`` (an epoch's score is collected by the state *before* that epoch's update)
and, under ``validation``, validation rounds ``(v_j, se_j)`` of the state *after* epoch
``e_j``. The fitness picks one point of the phase and scores it:

* ``mts``: ``f = max_t s_t`` (the paper's MTS);
* ``smoothed``: ``f = max_t m_t`` with the trailing mean ``m_t = (1/W) sum_{i=t-W+1}^{t} s_i``
  over full windows (a phase shorter than ``W`` has one window, all of it);
* ``validation``: ``f = max_j v_j``.

The first maximum wins ties. Its standard error: for task scores
``se = sigma_hat / sqrt(W)`` (``W = 1`` for ``mts``), where the per-epoch noise is estimated
from the epoch-to-epoch differences, which a slow learning trend hardly affects:
``sigma_hat^2 = sum_{t>=1} (s_t - s_{t-1})^2 / (2 (n - 1))``; for validation the picked
round's ``sd(episodes) / sqrt(episodes)``.

:class:`FitnessTracker` follows a phase epoch by epoch (the job that trains it keeps the state
of the epoch that is the best so far); :func:`series_fitness` scores a whole series at once.
A phase split over several jobs (a winner's extension continues its candidate's series) gives
each job the scores before it as ``history``: windows and noise run over the whole phase,
each job picks among its own epochs, and the larger of the jobs' fitnesses is the phase's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from typing import Any

from roska.config import FitnessConfig


@dataclasses.dataclass(frozen=True)
class Fitness:
    """A fitness value and where it was picked.

    Attributes:
        value: the fitness (higher is better; ``nan``: no finite score in the phase).
        se: its standard error (``nan``: unknown, e.g. one epoch only).
        epoch: index, in the phase's epoch records, of the picked epoch (task scores: the
            state kept is the one after ``epoch`` epochs of the phase, which collected it;
            validation: the state after ``epoch + 1`` epochs, which was validated); -1: none.
    """

    value: float = math.nan
    se: float = math.nan
    epoch: int = -1

    @property
    def state_epochs(self) -> int:
        """Epochs of the phase trained by the state this fitness scored."""
        return self.epoch + 1 if self._validated else self.epoch

    _validated: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "se": self.se, "epoch": self.epoch,
                "validated": self._validated}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Fitness:
        return cls(float(d["value"]), float(d["se"]), int(d["epoch"]), bool(d["validated"]))


def noise_sd(scores: Sequence[float]) -> float:
    """``sigma_hat``: one epoch's noise, from the differences of consecutive finite scores.

    ``sigma_hat^2 = sum (s_t - s_{t-1})^2 / (2 m)`` over the ``m`` consecutive pairs that are
    both finite; ``nan`` with no such pair.
    """
    diffs = [(b - a) ** 2 for a, b in zip(scores, scores[1:], strict=False)
             if math.isfinite(a) and math.isfinite(b)]
    return math.sqrt(sum(diffs) / (2 * len(diffs))) if diffs else math.nan


def beats(new: Fitness, best: Fitness, margin_se: float = 0.0) -> bool:
    """Whether ``new`` beats ``best`` by more than ``margin_se`` combined standard errors.

    ``new.value - best.value > k * sqrt(new.se^2 + best.se^2)``; an unknown (``nan``) standard
    error counts as 0, so ``k = 0`` is plain ``>``. A ``nan`` value never beats; anything
    finite beats a ``nan`` best.
    """
    if not math.isfinite(new.value):
        return False
    if not math.isfinite(best.value):
        return True
    se2 = sum(s * s for s in (new.se, best.se) if math.isfinite(s))
    return new.value - best.value > margin_se * math.sqrt(se2)


class FitnessTracker:
    """A phase's fitness, epoch by epoch.

    Args:
        cfg: the fitness.
        history: task scores of the phase before this tracker's first epoch (a candidate's
            records, continued by its extension): they fill the first windows and the noise
            estimate, but are never picked (their states are another job's). Epoch indices
            count from the first epoch after them.
    """

    def __init__(self, cfg: FitnessConfig, history: Iterable[float] = ()) -> None:
        self.cfg = cfg
        self.history = [float(s) for s in history]
        self.scores: list[float] = list(self.history)
        self.best = Fitness()

    @property
    def window(self) -> int:
        return self.cfg.window if self.cfg.name == "smoothed" else 1

    @property
    def validates(self) -> bool:
        return self.cfg.name == "validation"

    def add_epoch(self, score: float) -> bool:
        """Add the next epoch's task score; whether the fitness now picks it (a new best)."""
        self.scores.append(float(score))
        if self.validates:
            return False
        t = len(self.scores) - 1
        w = self.window
        new = None
        if t >= w - 1:
            tail = self.scores[t - w + 1:t + 1]
            if all(math.isfinite(x) for x in tail):
                new = sum(tail) / w
        improves = new is not None and (not math.isfinite(self.best.value)
                                        or new > self.best.value)
        if improves:
            assert new is not None
            self.best = Fitness(new, math.nan, t - len(self.history))
        self._refresh_se()
        return improves

    def finish(self) -> Fitness:
        """The fitness of the phase so far (a phase shorter than ``W``: its mean, all of it)."""
        n, own = len(self.scores), len(self.scores) - len(self.history)
        if (not self.validates and self.best.epoch < 0 and own > 0 and n < self.window
                and all(math.isfinite(x) for x in self.scores)):
            self.best = Fitness(sum(self.scores) / n, math.nan, own - 1)
            self._refresh_se(width=n)
        return self.best

    def add_validation(self, epoch: int, mean: float, se: float) -> bool:
        """A validation round of the state after epoch ``epoch``; whether it is a new best."""
        cand = Fitness(float(mean), float(se), int(epoch), _validated=True)
        if not math.isfinite(cand.value):
            return False
        if math.isfinite(self.best.value) and not cand.value > self.best.value:
            return False
        self.best = cand
        return True

    def _refresh_se(self, width: int | None = None) -> None:
        if self.best.epoch < 0 or self.validates:
            return
        w = width if width is not None else self.window
        se = noise_sd(self.scores) / math.sqrt(w)
        self.best = dataclasses.replace(self.best, se=se)


def series_fitness(scores: Sequence[float], cfg: FitnessConfig) -> Fitness:
    """The task-score fitness (``mts`` or ``smoothed``) of a whole phase's scores."""
    tracker = FitnessTracker(cfg if cfg.name != "validation" else
                             dataclasses.replace(cfg, name="mts"))
    for s in scores:
        tracker.add_epoch(s)
    return tracker.finish()


def recorded_fitness(value: float, se: float, records: Sequence[Any],
                     cfg: FitnessConfig) -> Fitness:
    """A job's recorded fitness, or, for a result of a roska before the fitness (``nan``), the
    task-score fitness of its records (``mts``: exactly the MTS it was selected by then)."""
    if math.isfinite(value) or cfg.name == "validation":
        return Fitness(value, se)
    return series_fitness(task_scores(records), cfg)


def task_scores(records: Iterable[Any]) -> list[float]:
    """The ``task_score`` of each epoch record (dicts or :class:`~roska.rl.trainer.EpochRecord`)."""
    out = []
    for r in records:
        v = r.get("task_score") if isinstance(r, dict) else r.task_score
        out.append(math.nan if v is None else float(v))
    return out


__all__ = ["Fitness", "FitnessTracker", "beats", "noise_sd", "recorded_fitness", "series_fitness",
           "task_scores"]
