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
