"""The paper's metrics: MTS, HNS (Eq. 11) and TTS (Appendix, "Calculation of TTS")."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any


def _score(r: Any) -> float:
    return float(r["task_score"] if isinstance(r, Mapping) else r.task_score)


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


def planned_tts(
    method: str,
    *,
    rounds: int,
    samples: int,
    epochs_eureka: int,
    epochs_init: int,
    epochs_best: int,
    epochs_best_first: int,
    epochs_bo: int,
    epochs_post: int,
    epochs_uniform: int,
    bo_evaluations: int,
    uniform_points: int,
) -> int:
    """Total training epochs a method plans, as the paper's Appendix computes TTS.

    ``eureka``: N x K x T_eureka. ``roska``: K x T_init + T_best_first, then per later batch
    K x J x T_BO + K x T_post + T_best. ``roska_fixed``: as roska with J = 1. ``roska_u``:
    K x T_eureka, then per later batch K x (P x T_U + T_best) (the paper's formula; its text's
    ratio 2.2 does not follow from it: the formula gives 210000 / 90000 = 2.33). ``human`` and
    ``sparse``: one candidate's budget, T_eureka.
    """
    first_best = epochs_best_first or epochs_best
    later = rounds - 1
    if method in ("human", "sparse"):
        return epochs_eureka
    if method == "eureka":
        return rounds * samples * epochs_eureka
    if method in ("roska", "roska_fixed"):
        j = bo_evaluations if method == "roska" else 1
        per = samples * j * epochs_bo + samples * epochs_post + epochs_best
        return samples * epochs_init + first_best + later * per
    if method == "roska_u":
        return samples * epochs_eureka + later * samples * (uniform_points * epochs_uniform + epochs_best)
    raise ValueError(f"unknown method {method!r}")


def tts_ratio(epochs: int, eureka_epochs: int) -> float:
    """TTS as a fraction of Eureka's (the paper's Table 3 column)."""
    return epochs / eureka_epochs
