"""MTS and HNS against hand values; matched baselines' budgets against the schedule by hand."""

import math
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from roska.config import ConfigError, MethodConfig, ScaleConfig, method_row
from roska.metrics import first_epochs, hns, method_label, mts, planned_tts, sequential_epochs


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


# -- baselines with a budget matched to another row (method.epochs) ---------------------------

CONF = Path(__file__).resolve().parents[1] / "conf"

# ROSKA's schedule at scale=smoke (conf/scale/smoke.yaml, conf/method/roska.yaml): T_init 2,
# T_best 2 (T_best_first 0: T_best), T_BO 1, T_post 1, N = 2 batches of K = 2, J = 12.
# sequential: batch 0's winner T_init + T_best_first = 2 + 2, then (N - 1) = 1 evolved batch
#   adds its best alpha's T_BO + T_post + T_best = 1 + 1 + 2: 4 + 4 = 8 epochs.
# tts: K x T_init + T_best_first = 2 x 2 + 2 = 6, then (N - 1) x (K x (J x T_BO + T_post)
#   + T_best) = 1 x (2 x (12 x 1 + 1) + 2) = 28: 6 + 28 = 34 epochs.
SMOKE_SEQUENTIAL, SMOKE_TTS = 8, 34


def _smoke() -> ScaleConfig:
    smoke = OmegaConf.load(CONF / "scale" / "smoke.yaml")
    node = OmegaConf.merge(OmegaConf.structured(ScaleConfig), smoke)
    return OmegaConf.to_object(node)


def _baseline(**kw) -> MethodConfig:
    row = dict(name="sparse", rewards="sparse", revise=False, rounds=1, samples=1,
               first="eureka", evolve=False, search="none", post="none", extend_first="none",
               extend="none", feedback="best", dynamic_population=False)
    return MethodConfig(**{**row, **kw})


def test_roskas_smoke_schedule_by_hand():
    roska, s = method_row("roska"), _smoke()
    assert sequential_epochs(roska, s) == SMOKE_SEQUENTIAL
    assert planned_tts(roska, s) == SMOKE_TTS


@pytest.mark.parametrize(
    "epochs, want, label",
    [
        ("", 4, "sparse"),  # the row's own first: eureka = T_eureka 4
        ("t_eureka", 4, "sparse"),
        ("sequential", SMOKE_SEQUENTIAL, "sparse(epochs=sequential)"),
        ("tts", SMOKE_TTS, "sparse(epochs=tts)"),
        ("7", 7, "sparse(epochs=7)"),
    ],
)
def test_method_epochs_is_the_one_policys_whole_budget(epochs, want, label):
    row, s = _baseline(epochs=epochs), _smoke()
    row.validate()
    assert first_epochs(row, s) == planned_tts(row, s) == sequential_epochs(row, s) == want
    assert method_label(row) == label


def test_matched_rows_and_another_compared_row():
    s = _smoke()
    for name, want in [("sparse_seq", SMOKE_SEQUENTIAL), ("human_seq", SMOKE_SEQUENTIAL),
                       ("sparse_tts", SMOKE_TTS), ("human_tts", SMOKE_TTS)]:
        row = method_row(name)
        row.validate()
        assert row.compare == "roska" and planned_tts(row, s) == want, name
        assert method_label(row) == f"{name}(epochs={row.epochs})"
    # roska_u at smoke: sequential T_eureka 4 + (N - 1) x (T_U 2 + post=best 2) = 8;
    # tts K x T_eureka + (N - 1) x K x (P x T_U + T_best) = 8 + 2 x (11 x 2 + 2) = 56
    row = _baseline(epochs="tts", compare="roska_u")
    row.validate()
    assert first_epochs(row, s) == 56 and method_label(row) == "sparse(epochs=tts of roska_u)"
    assert first_epochs(_baseline(epochs="sequential", compare="roska_u"), s) == 8


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"epochs": "forever"}, "method.epochs: must be one of t_eureka, sequential, tts or a "
                                "positive epoch count"),
        ({"epochs": "0"}, "method.epochs: must be one of"),
        ({"epochs": "sequential", "rewards": "designer", "revise": True},
         "method.epochs: only a row whose reward is fixed"),
        ({"epochs": "tts", "samples": 2}, "method.epochs: is one policy's whole training: needs "
                                          "method.rounds=1 and method.samples=1"),
        ({"epochs": "tts", "rounds": None}, "method.rounds=1"),
        ({"epochs": "sequential", "extend_first": "best"}, "needs method.extend_first=none"),
        ({"epochs": "sequential", "compare": "nope"},
         "method.compare: no method row 'nope' to compare with"),
        ({"epochs": "tts", "compare": "sparse_seq"},
         "method.compare: row 'sparse_seq' takes its own budget from another row"),
    ],
)
def test_method_epochs_validation_names_the_key(kw, message):
    with pytest.raises(ConfigError) as err:
        _baseline(**kw).validate()
    assert message in str(err.value)
