"""MTS and HNS against hand values."""

import math

import pytest

from roska.metrics import hns, mts


def test_mts_is_max_of_epoch_means():
    recs = [{"task_score": 0.1}, {"task_score": 0.7}, {"task_score": float("nan")}, {"task_score": 0.3}]
    assert mts(recs) == 0.7
    assert math.isnan(mts([]))


def test_hns_eq11():
    # (method - sparse) / |human - sparse| = (3 - 1) / |2 - 1| = 2
    assert hns(3.0, 1.0, 2.0) == 2.0
    # human worse than sparse: the denominator is an absolute value
    assert hns(3.0, 1.0, 0.0) == 2.0
    with pytest.raises(ValueError, match="undefined"):
        hns(1.0, 2.0, 2.0)
