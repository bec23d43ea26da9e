"""The paper's metrics: MTS, HNS (Eq. 11) and TTS (Appendix, "Calculation of TTS")."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from roska.config import ConfigError, MethodConfig, ScaleConfig, method_row


def _score(r: Any) -> float:
    v = r.get("task_score") if isinstance(r, Mapping) else r.task_score
    return math.nan if v is None else float(v)


def mts(records: Iterable[Any]) -> float:
    """Max Training Success: the maximum over training of the per-epoch mean task score.

    Args:
        records: epoch records (objects or dicts with ``task_score``, the mean over all copies
            and steps of that epoch: Table 4's "mean sparse reward across all agents").

    Returns:
        The maximum, or ``nan`` for no records.
    """
    scores = [s for s in (_score(r) for r in records) if math.isfinite(s)]
    return max(scores) if scores else float("nan")


def final_window(records: Sequence[Any], fraction: float = 0.1) -> float:
    """The mean task score of the last ``fraction`` of ``records`` (at least one epoch).

    ``ceil(fraction * n)`` epochs; ``nan`` for no records or no finite score among them.
    """
    n = len(records)
    if n == 0:
        return float("nan")
    tail = [s for s in (_score(r) for r in records[n - max(1, math.ceil(fraction * n)):])
            if math.isfinite(s)]
    return sum(tail) / len(tail) if tail else float("nan")


def hns(mts_method: float, mts_sparse: float, mts_human: float) -> float:
    """Human Normalised Score, Eq. 11: ``(method - sparse) / |human - sparse|``.

    Raises:
        ValueError: human and sparse MTS are equal (the score is undefined).
    """
    denom = abs(mts_human - mts_sparse)
    if denom == 0 or not math.isfinite(denom):
        raise ValueError(
            f"HNS undefined: |MTS_human - MTS_sparse| = {denom} (human {mts_human}, "
            f"sparse {mts_sparse})"
        )
    return (mts_method - mts_sparse) / denom


def first_epochs(method: MethodConfig, scale: ScaleConfig) -> int:
    """Epochs of a from-scratch candidate at ``scale``: ``method.epochs`` when set, else ``first``.

    ``sequential`` and ``tts`` are :func:`sequential_epochs` and :func:`planned_tts` of the
    ``compare`` row at the same scale.

    Raises:
        ConfigError: ``method.epochs`` is no budget.
    """
    e = str(method.epochs).strip()
    if not e:
        return scale.budget(method.first)
    if e == "t_eureka":
        return scale.epochs_eureka
    if e.isdigit():
        return int(e)
    if e not in ("sequential", "tts"):
        raise ConfigError(f"method.epochs: {method.epochs!r} is no budget")
    row = method_row(method.compare)
    return (sequential_epochs if e == "sequential" else planned_tts)(row, scale)


def method_label(method: MethodConfig) -> str:
    """A row's name in reports: the name, with a fixed search's alpha and a matched budget.

    ``roska_fixed(alpha=0.5)``, ``sparse(epochs=sequential)``,
    ``human(epochs=tts of roska_u)``, ``sparse(epochs=40)``; ``t_eureka`` is the paper's
    budget and adds nothing.
    """
    params = [f"alpha={method.alpha:g}"] if method.search == "fixed" else []
    e = str(method.epochs).strip()
    if e in ("sequential", "tts"):
        params.append(f"epochs={e}" + ("" if method.compare == "roska" else f" of {method.compare}"))
    elif e and e != "t_eureka":
        params.append(f"epochs={e}")
    return f"{method.name}({', '.join(params)})" if params else method.name


def planned_tts(method: MethodConfig, scale: ScaleConfig) -> int:
    """Total training epochs a method's schedule plans at ``scale`` (the paper's TTS).

    Batch 0: K candidates of ``first`` epochs, then ``extend_first`` for its winner. Each later
    batch: K evolved candidates of ``J x search_epochs + post`` (or, without ``evolve``, K of
    ``first`` from scratch), then ``extend`` for the winner. So ``eureka`` is N x K x T_eureka;
    ``roska`` K x T_init + T_best_first + (N - 1) x (K x J x T_BO + K x T_post + T_best);
    ``roska_u`` K x T_eureka + (N - 1) x K x (P x T_U + T_best) (the paper's formula; its text's
    ratio 2.2 does not follow from it: the formula gives 210000 / 90000 = 2.33); ``human`` and
    ``sparse`` one candidate's T_eureka (with ``method.epochs``: that budget,
    :func:`first_epochs`, in place of ``first``).
    """
    b = scale.budget
    k, n = method.num_samples(scale), method.num_rounds(scale)
    scratch = first_epochs(method, scale)
    first = k * scratch + b(method.extend_first)
    if method.evolve:
        per = k * (method.evaluations * b(method.search_epochs) + b(method.post))
    else:
        per = k * scratch
    return first + (n - 1) * (per + b(method.extend))


def sequential_epochs(method: MethodConfig, scale: ScaleConfig) -> int:
    """Epochs the final policy trains in sequence, if every batch's winner becomes the best.

    Batch 0's winner: ``first + extend_first``; each later batch adds, for an evolved winner,
    its best alpha's ``search_epochs`` + ``post`` + ``extend`` (without ``evolve`` the winner
    starts from scratch: the last batch's ``first + extend`` alone).
    """
    b = scale.budget
    n = method.num_rounds(scale)
    scratch = first_epochs(method, scale)
    if n == 1:
        return scratch + b(method.extend_first)
    if not method.evolve:
        return scratch + b(method.extend)
    trial = b(method.search_epochs) if method.evaluations else 0
    return scratch + b(method.extend_first) + (n - 1) * (
        trial + b(method.post) + b(method.extend)
    )


def tts_ratio(epochs: int, eureka_epochs: int) -> float:
    """TTS as a fraction of Eureka's (the paper's Table 3 column)."""
    return epochs / eureka_epochs
