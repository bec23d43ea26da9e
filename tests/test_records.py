"""roska.records: one typed, versioned, strict-JSON form for every run record."""

import dataclasses
import json
import math

import pytest

from roska.records import (
    SCHEMA_VERSION,
    BatchRecord,
    CandidateRecord,
    JobResult,
    RecordError,
    RewardSpec,
    RoundsFile,
    SearchRecord,
    Summary,
    TrialRecord,
    strict,
    write_json,
)


def _strict_load(path):
    def no_constant(name):
        raise ValueError(f"non-strict JSON constant {name}")

    return json.loads(path.read_text(), parse_constant=no_constant)


def test_non_finite_floats_are_null_and_read_back_as_nan(tmp_path):
    s = Summary(task="ant", method="roska", mts=math.nan, tts_epochs=3)
    s.save(tmp_path / "summary.json")
    data = _strict_load(tmp_path / "summary.json")
    assert data["mts"] is None and data["schema_version"] == SCHEMA_VERSION
    back = Summary.load(tmp_path / "summary.json")
    assert math.isnan(back.mts) and back.tts_epochs == 3 and back.method == "roska"


def test_nested_records_round_trip(tmp_path):
    search = SearchRecord(0.6, 2.0, 10, 5120, [TrialRecord(0.0, math.inf, 5, 2560, 0, "initial"),
                                               TrialRecord(0.6, 2.0, 5, 2560, 1, "acquisition",
                                                           -3.0)])
    cand = CandidateRecord(1, 0, "r", "train_failed", error="boom",
                           reward=RewardSpec("code", "r", "/x/r.check.json"), search=search)
    RoundsFile(batches=[BatchRecord(1, 0, [cand], "all candidates failed in training")]).save(
        tmp_path / "rounds.json")
    back = RoundsFile.load(tmp_path / "rounds.json").batches[0].candidates[0]
    assert back.reward == cand.reward and back.error == "boom" and math.isnan(back.score)
    assert back.search.trials[1] == search.trials[1]
    assert math.isnan(back.search.trials[0].score)  # inf was written as null
    assert back.search.best_trial().index == 1
    assert _strict_load(tmp_path / "rounds.json")["batches"][0]["candidates"][0]["score"] is None


def test_epoch_records_keep_nan_figures(tmp_path):
    rec = {"epoch": 0, "frames": 512, "task_score": 0.5, "episode_length": math.nan,
           "terms": {"a": math.nan}}
    JobResult(key="j", records=[rec], epochs=1, frames=512).save(tmp_path / "result.json")
    assert _strict_load(tmp_path / "result.json")["records"][0]["episode_length"] is None
    back = JobResult.load(tmp_path / "result.json")
    assert math.isnan(back.records[0]["episode_length"]) and math.isnan(back.records[0]["terms"]["a"])
    assert back.mts == 0.5


def test_an_older_schema_is_a_clear_error(tmp_path):
    p = tmp_path / "summary.json"
    p.write_text(json.dumps({"task": "ant", "method": "human", "mts": 1.0, "epochs": 4}))
    with pytest.raises(RecordError, match="schema version 1; this roska reads version 2"):
        Summary.load(p)
    p.write_text("{not json")
    with pytest.raises(RecordError, match="unreadable"):
        Summary.load(p)
    with pytest.raises(RecordError, match="missing"):
        JobResult.load(tmp_path / "nope.json")


def test_a_missing_required_field_names_the_file_and_field(tmp_path):
    p = tmp_path / "rounds.json"
    p.write_text(json.dumps({"schema_version": SCHEMA_VERSION, "batches": [{"batch": 0}]}))
    with pytest.raises(RecordError, match=r"rounds.json.batches\[0\]: field 'dp_round' missing"):
        RoundsFile.load(p)


def test_write_json_writes_non_finite_values_as_null(tmp_path):
    write_json(tmp_path / "x.json", {"a": [1.0, math.nan, -math.inf], "b": {"c": math.inf}})
    assert _strict_load(tmp_path / "x.json") == {"a": [1.0, None, None], "b": {"c": None}}
    assert strict((1, math.nan)) == [1, None]
    assert dataclasses.is_dataclass(Summary())
