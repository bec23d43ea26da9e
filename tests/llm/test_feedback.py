"""Tests of roska.llm.feedback: the fixed-size measurement of the best policy."""

import math

import pytest

from roska.llm.feedback import (
    FeedbackStats,
    format_value,
    policy_feedback,
    sample_indices,
    summarize,
)
from roska.rl.trainer import EpochRecord


def _records():
    # 5 epochs, worked out by hand below.
    a = [1.0, 2.0, 3.0, 4.0, 5.0]  # max 5, mean 3, min 1
    b = [-0.5, -0.25, -0.25, -0.5, -1.0]  # max -0.25, mean -0.5, min -1
    score = [0.0, 0.5, 1.0, 1.5, 2.0]  # max 2, mean 1, min 0
    length = [math.nan, 10.0, 20.0, 30.0, 40.0]  # nan left out: max 40, mean 25, min 10
    return [
        {
            "epoch": 10 + i,
            "task_score": score[i],
            "episode_length": length[i],
            "terms": {"a": a[i], "b": b[i]},
        }
        for i in range(5)
    ]


def _epoch_record(i, terms, score=0.0, length=100.0):
    return EpochRecord(
        epoch=i,
        frames=64 * (i + 1),
        task_score=score,
        episode_length=length,
        reward=sum(terms.values()),
        terms=terms,
        losses={},
        lr=3e-4,
        collect_s=0.0,
        update_s=0.0,
        wall_s=0.0,
    )


def test_hand_computed_stats():
    st = summarize(_records(), num_points=3)
    assert list(st.series) == ["a", "b", "task_score", "episode_length"]
    assert st.term_names == ["a", "b"]
    assert st.epochs == (10, 12, 14)
    assert st.num_epochs == 5
    a = st.series["a"]
    assert a.values == (1.0, 3.0, 5.0)
    assert (a.max, a.mean, a.min) == (5.0, 3.0, 1.0)
    b = st.series["b"]
    assert b.values == (-0.5, -0.25, -1.0)
    assert (b.max, b.mean, b.min) == (-0.25, -0.5, -1.0)
    s = st.task_score
    assert (s.max, s.mean, s.min) == (2.0, 1.0, 0.0)
    e = st.episode_length
    assert math.isnan(e.values[0]) and e.values[1:] == (20.0, 40.0)
    assert (e.max, e.mean, e.min) == (40.0, 25.0, 10.0)


def test_text_lines_pinned():
    text = policy_feedback(_records(), num_points=3)
    assert text.splitlines() == [
        "a: ['1.00', '3.00', '5.00'], Max: 5.00, Mean: 3.00, Min: 1.00",
        "b: ['-0.50', '-0.25', '-1.00'], Max: -0.25, Mean: -0.50, Min: -1.00",
        "task_score: ['0.00', '1.00', '2.00'], Max: 2.00, Mean: 1.00, Min: 0.00",
        "episode_length: ['nan', '20.00', '40.00'], Max: 40.00, Mean: 25.00, Min: 10.00",
    ]


def test_epoch_records_and_dicts_agree():
    recs = [_epoch_record(i, {"x": float(i), "y": 1.0}, score=0.1 * i) for i in range(12)]
    as_dicts = [r.to_dict() for r in recs]
    assert summarize(recs) == summarize(as_dicts)
    st = summarize(recs)
    assert st.series["x"].values == (0.0, 1.0, 2.0, 4.0, 5.0, 6.0, 7.0, 9.0, 10.0, 11.0)
    assert st.series["x"].mean == pytest.approx(5.5)


@pytest.mark.parametrize("length", [1, 7, 10, 11, 300, 5000])
def test_sample_indices_fixed_size(length):
    idx = sample_indices(length, 10)
    assert idx[0] == 0 or length == 1
    assert idx[-1] == length - 1
    assert len(idx) == min(10, length)
    assert idx == sorted(set(idx))


def test_fixed_size_whatever_the_length():
    short = [_epoch_record(i, {"t": 1.0 + i}) for i in range(7)]
    long = [_epoch_record(i, {"t": 1.0 + (i % 13)}) for i in range(5000)]
    s, lg = policy_feedback(short), policy_feedback(long)
    assert len(s.splitlines()) == len(lg.splitlines()) == 3
    assert all(line.count("'") == 2 * 7 for line in s.splitlines())
    assert all(line.count("'") == 2 * 10 for line in lg.splitlines())


def test_missing_terms_and_empty():
    recs = [
        {"epoch": 0, "task_score": 1.0, "episode_length": 5.0, "terms": {"a": 1.0}},
        {"epoch": 1, "task_score": 2.0, "episode_length": 6.0, "terms": {"a": 3.0, "new": 7.0}},
    ]
    st = summarize(recs)
    assert st.series["new"].mean == 7.0 and math.isnan(st.series["new"].values[0])
    assert st.series["a"].mean == 2.0
    with pytest.raises(ValueError, match="no training records"):
        summarize([])


def test_format_value_and_roundtrip():
    assert format_value(0.184) == "0.18"
    assert format_value(-2.5) == "-2.50"
    assert format_value(0.00123) == "0.00123"
    assert format_value(0.0) == "0.00"
    assert format_value(math.nan) == "nan"
    st = summarize(_records())
    assert isinstance(st, FeedbackStats)
    assert policy_feedback(st) == st.to_text()
    assert st.to_dict()["series"]["a"]["mean"] == 3.0
