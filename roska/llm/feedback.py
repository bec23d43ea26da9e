"""Policy feedback: the "measurement of the best-performed policy" of the paper's feedback prompt.

Training records (:class:`~roska.rl.trainer.EpochRecord`, or plain dicts with the same keys) are
summarised into a fixed-size :class:`FeedbackStats`, however long training ran: for each series
(every reward term, the task score, the episode length) its values at about ``num_points`` evenly
spaced epochs, the first and last included, and its maximum, mean and minimum over all epochs.
Non-finite values (e.g. an epoch in which no episode ended has ``episode_length = nan``) are left
out of max/mean/min; a series without any finite value reports ``nan``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

#: names of the two policy-level series (every other series is a reward term)
TASK_SCORE = "task_score"
EPISODE_LENGTH = "episode_length"


@dataclasses.dataclass(frozen=True)
class SeriesStats:
    """One series of the feedback.

    Attributes:
        values: the values at the sampled epochs.
        max: maximum over all epochs (finite values only).
        mean: mean over all epochs (finite values only).
        min: minimum over all epochs (finite values only).
    """

    values: tuple[float, ...]
    max: float
    mean: float
    min: float

    @property
    def range(self) -> float:
        """``max - min`` (``nan`` when the series has no finite value)."""
        return self.max - self.min

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form.

        Returns:
            dict[str, Any]: ``{"values", "max", "mean", "min"}``.
        """
        return {"values": list(self.values), "max": self.max, "mean": self.mean, "min": self.min}


@dataclasses.dataclass(frozen=True)
class FeedbackStats:
    """The measurement of a trained policy, in structured form.

    Attributes:
        series: ``{name: SeriesStats}``: the reward terms first (in the order they were first
            seen), then ``task_score`` and ``episode_length``.
        epochs: the epoch numbers of the sampled points (the records' ``epoch`` fields).
        num_epochs: how many records were summarised.
    """

    series: dict[str, SeriesStats]
    epochs: tuple[int, ...]
    num_epochs: int

    @property
    def term_names(self) -> list[str]:
        """Names of the reward-term series (everything but task score and episode length)."""
        return [k for k in self.series if k not in (TASK_SCORE, EPISODE_LENGTH)]

    @property
    def task_score(self) -> SeriesStats:
        """The task-score series."""
        return self.series[TASK_SCORE]

    @property
    def episode_length(self) -> SeriesStats:
        """The episode-length series."""
        return self.series[EPISODE_LENGTH]

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form.

        Returns:
            dict[str, Any]: ``{"series": {...}, "epochs": [...], "num_epochs": int}``.
        """
        return {
            "series": {k: v.to_dict() for k, v in self.series.items()},
            "epochs": list(self.epochs),
            "num_epochs": self.num_epochs,
        }

    def to_text(self) -> str:
        """One line per series, as the feedback prompt shows it.

        Returns:
            str: lines ``name: ['v0', 'v1', ...], Max: x, Mean: y, Min: z``.
        """
        lines = []
        for name, s in self.series.items():
            values = ", ".join(f"'{format_value(v)}'" for v in s.values)
            lines.append(
                f"{name}: [{values}], Max: {format_value(s.max)}, "
                f"Mean: {format_value(s.mean)}, Min: {format_value(s.min)}"
            )
        return "\n".join(lines)


def format_value(v: float) -> str:
    """A number as the feedback shows it: 2 decimals, or 3 significant digits below 0.01.

    Args:
        v (float): the value.

    Returns:
        str: e.g. ``'0.18'``, ``'-2.50'``, ``'0.00123'``, ``'nan'``.
    """
    if not math.isfinite(v):
        return str(v)
    if v != 0.0 and abs(v) < 0.01:
        return f"{v:.3g}"
    return f"{v:.2f}"


def sample_indices(length: int, num_points: int = 10) -> list[int]:
    """About ``num_points`` evenly spaced indices of ``range(length)``, first and last included.

    Args:
        length (int): number of records.
        num_points (int): wanted number of points (fewer when ``length`` is shorter).

    Returns:
        list[int]: increasing, distinct indices.
    """
    if length <= 0:
        return []
    if num_points < 1:
        raise ValueError(f"num_points must be >= 1, got {num_points}")
    k = min(num_points, length)
    if k == 1:
        return [length - 1]
    return sorted({round(i * (length - 1) / (k - 1)) for i in range(k)})


def _get(record: Any, key: str) -> Any:
    if isinstance(record, Mapping):
        return record.get(key)
    return getattr(record, key, None)


def _as_float(v: Any) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _summary(values: Sequence[float], idx: Sequence[int]) -> SeriesStats:
    finite = [v for v in values if math.isfinite(v)]
    if finite:
        hi, mean, lo = max(finite), math.fsum(finite) / len(finite), min(finite)
    else:
        hi = mean = lo = math.nan
    return SeriesStats(values=tuple(values[i] for i in idx), max=hi, mean=mean, min=lo)


def summarize(records: Sequence[Any], num_points: int = 10) -> FeedbackStats:
    """Summarise training records into a :class:`FeedbackStats`.

    Args:
        records (Sequence[EpochRecord | Mapping]): one per epoch, in order; each has ``epoch``,
            ``task_score``, ``episode_length`` and ``terms`` (``{name: mean}``).
        num_points (int): how many evenly spaced epochs to report.

    Returns:
        FeedbackStats: the summary (a term missing from some records counts as ``nan`` there).

    Raises:
        ValueError: when ``records`` is empty.
    """
    if len(records) == 0:
        raise ValueError("no training records to summarise")
    names: dict[str, None] = {}
    for r in records:
        for k in _get(r, "terms") or {}:
            names.setdefault(str(k), None)
    idx = sample_indices(len(records), num_points)
    series: dict[str, SeriesStats] = {}
    for name in names:
        vals = [_as_float((_get(r, "terms") or {}).get(name, math.nan)) for r in records]
        series[name] = _summary(vals, idx)
    for key in (TASK_SCORE, EPISODE_LENGTH):
        series[key] = _summary([_as_float(_get(r, key)) for r in records], idx)
    epochs = []
    for i in idx:
        e = _get(records[i], "epoch")
        epochs.append(int(e) if e is not None else i)
    return FeedbackStats(series=series, epochs=tuple(epochs), num_epochs=len(records))


def policy_feedback(records: Sequence[Any] | FeedbackStats, num_points: int = 10) -> str:
    """The measurement lines of the feedback prompt (one line per series, fixed size).

    Args:
        records (Sequence[EpochRecord | Mapping] | FeedbackStats): the training records, or
            their summary.
        num_points (int): how many evenly spaced epochs to report.

    Returns:
        str: the lines, see :meth:`FeedbackStats.to_text`.
    """
    stats = records if isinstance(records, FeedbackStats) else summarize(records, num_points)
    return stats.to_text()
