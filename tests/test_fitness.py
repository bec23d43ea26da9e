"""The fitness (roska.fitness): numbers worked by hand."""

import math

import pytest

from roska.config import ConfigError, FitnessConfig
from roska.fitness import (
    Fitness,
    FitnessTracker,
    beats,
    noise_sd,
    recorded_fitness,
    series_fitness,
)

SPIKE = [1.0, 1.0, 1.0, 3.0, 1.0, 1.0, 1.0, 1.0]  # one good epoch
STEADY = [1.6] * 8
MTS = FitnessConfig(name="mts")
SMOOTH4 = FitnessConfig(name="smoothed", window=4)


def test_noise_sd_from_consecutive_differences():
    # diffs 0, 0, 2, -2, 0, 0, 0: sigma^2 = 8 / (2 * 7)
    assert noise_sd(SPIKE) == pytest.approx(math.sqrt(8 / 14))
    assert noise_sd(STEADY) == 0.0
    assert math.isnan(noise_sd([1.0]))
    assert noise_sd([1.0, math.nan, 2.0, 4.0]) == pytest.approx(math.sqrt(4 / 2))


def test_a_spike_wins_under_mts_and_loses_under_smoothed():
    a, b = series_fitness(SPIKE, MTS), series_fitness(STEADY, MTS)
    assert (a.value, a.epoch) == (3.0, 3) and a.se == pytest.approx(math.sqrt(8 / 14))
    assert a.value > b.value
    a, b = series_fitness(SPIKE, SMOOTH4), series_fitness(STEADY, SMOOTH4)
    # the windows holding the spike: (1 + 1 + 1 + 3) / 4 = 1.5, the first ends at epoch 3
    assert (a.value, a.epoch) == (1.5, 3)
    assert a.se == pytest.approx(math.sqrt(8 / 14) / 2)
    assert (b.value, b.epoch, b.se) == (pytest.approx(1.6), 3, 0.0)
    assert b.value > a.value


def test_a_phase_shorter_than_the_window_is_its_mean():
    f = series_fitness([1.0, 2.0, 4.0], FitnessConfig(name="smoothed", window=10))
    assert (f.value, f.epoch) == (pytest.approx(7 / 3), 2)
    assert f.se == pytest.approx(math.sqrt((1 + 4) / 4) / math.sqrt(3))


def test_history_continues_the_series_and_is_never_picked():
    whole = series_fitness(SPIKE + STEADY, SMOOTH4)
    tracker = FitnessTracker(SMOOTH4, history=SPIKE)
    picked = [tracker.add_epoch(s) for s in STEADY]
    own = tracker.finish()
    # the windows reaching into STEADY: (1 + 1 + 1 + 1.6) / 4 = 1.15, 1.3, 1.45, then 1.6 at
    # the 4th epoch after the history (index 3; 11 of the whole series)
    assert whole.epoch == 11 and (own.value, own.epoch, own.se) == (whole.value, 3, whole.se)
    assert picked == [True, True, True, True, False, False, False, False]
    spike_later = FitnessTracker(MTS, history=[5.0])
    spike_later.add_epoch(1.0)
    assert (spike_later.finish().value, spike_later.finish().epoch) == (1.0, 0)


def test_non_finite_scores_are_never_picked():
    f = series_fitness([1.0, math.nan, 5.0, 2.0], FitnessConfig(name="smoothed", window=2))
    assert (f.value, f.epoch) == (3.5, 3)
    assert math.isnan(series_fitness([math.nan, math.nan], MTS).value)


def test_validation_rounds():
    t = FitnessTracker(FitnessConfig(name="validation"))
    assert not t.add_epoch(9.0)  # task scores do not pick under validation
    assert t.add_validation(9, 2.0, 0.1)
    assert not t.add_validation(19, 1.5, 0.1)
    assert t.add_validation(29, 2.5, 0.2)
    f = t.finish()
    assert (f.value, f.se, f.epoch, f.state_epochs) == (2.5, 0.2, 29, 30)
    assert Fitness.from_dict(f.to_dict()) == f


def test_beats_with_a_margin_of_standard_errors():
    best = Fitness(1.5, 0.3)
    assert beats(Fitness(1.6, 0.4), best)  # k = 0: any improvement
    assert not beats(Fitness(1.6, 0.4), best, margin_se=1.0)  # 0.1 < 1 * 0.5
    assert beats(Fitness(2.1, 0.4), best, margin_se=1.0)  # 0.6 > 0.5
    assert beats(Fitness(1.6, math.nan), Fitness(1.5, math.nan), margin_se=3.0)  # se unknown: 0
    assert not beats(Fitness(math.nan), best) and beats(Fitness(0.0), Fitness())


@pytest.mark.parametrize("key,value", [("name", "max"), ("window", 0), ("every", 0),
                                       ("episodes", 0), ("margin_se", -1.0)])
def test_bad_fitness_keys_name_the_key(key, value):
    with pytest.raises(ConfigError, match=f"fitness.{key}"):
        FitnessConfig(**{key: value}).validate()


def test_a_result_of_an_older_roska_is_scored_from_its_records():
    records = [{"task_score": s} for s in SPIKE]
    assert recorded_fitness(2.0, 0.1, records, MTS) == Fitness(2.0, 0.1)
    assert recorded_fitness(math.nan, math.nan, records, MTS) == series_fitness(SPIKE, MTS)
    assert recorded_fitness(math.nan, math.nan, records, SMOOTH4).value == 1.5
    assert math.isnan(recorded_fitness(math.nan, math.nan, records,
                                       FitnessConfig(name="validation")).value)
