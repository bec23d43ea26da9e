"""A run's time over every process that worked on it (``clock.json``)."""

import json
import logging
import math
import time

import pytest

from roska.evolution.clock import RunClock


class FakeNow:
    """A monotonic clock that moves only when told."""

    def __init__(self, t=1000.0):
        self.t = t

    def __call__(self):
        return self.t


def _entries(run_dir):
    return json.loads((run_dir / "clock.json").read_text())["wall_s"]


def test_a_fresh_run_has_one_entry_and_a_resumed_one_adds_its_own(tmp_path):
    now = FakeNow()
    with RunClock(tmp_path, interval=3600, now=now) as clock:
        assert _entries(tmp_path) == [0.0]  # written on entry
        now.t += 12.5
        assert clock.total() == 12.5 and clock.processes == 1
    assert _entries(tmp_path) == [12.5]
    with RunClock(tmp_path, interval=3600, now=now) as clock:
        now.t += 7.25
        assert clock.entries() == [12.5, 7.25]
        assert clock.total() == 19.75 and clock.processes == 2
    assert _entries(tmp_path) == [12.5, 7.25]


def test_progress_without_a_clock_is_an_unknown_earlier_process(tmp_path):
    (tmp_path / "jobs" / "b00_human").mkdir(parents=True)
    now = FakeNow()
    with RunClock(tmp_path, interval=3600, now=now) as clock:
        now.t += 5.0
        assert clock.processes == 2 and math.isnan(clock.total())
    assert _entries(tmp_path) == [None, 5.0]  # strict JSON: null
    with RunClock(tmp_path, interval=3600, now=now) as clock:  # and it stays unknown
        assert clock.processes == 3 and math.isnan(clock.total())


def test_an_empty_jobs_folder_is_no_progress(tmp_path):
    (tmp_path / "jobs").mkdir()
    with RunClock(tmp_path, interval=3600) as clock:
        assert clock.processes == 1 and math.isfinite(clock.total())


@pytest.mark.parametrize("text", ['{"wall_s": [3.0, ', '{"wall_s": 3.0}', '{"wall_s": [-1.0]}',
                                  '{"seconds": [3.0]}', '[3.0]', '{"wall_s": ["3"]}'])
def test_a_damaged_clock_is_a_warning_and_an_unknown_earlier_time(tmp_path, caplog, text):
    (tmp_path / "clock.json").write_text(text)
    with caplog.at_level(logging.WARNING), RunClock(tmp_path, interval=3600) as clock:
        assert clock.processes == 2 and math.isnan(clock.total())
    assert f"{tmp_path / 'clock.json'}: damaged" in caplog.text
    assert _entries(tmp_path)[0] is None


def test_the_beat_keeps_a_killed_process_time_on_disk(tmp_path):
    with RunClock(tmp_path, interval=0.02):
        deadline = time.monotonic() + 10
        while _entries(tmp_path)[0] < 0.1:  # rewritten while the process runs
            assert time.monotonic() < deadline, "the clock did not beat"
            time.sleep(0.01)


def test_the_interval_must_be_positive(tmp_path):
    with pytest.raises(ValueError, match="interval must be > 0 seconds, got 0"):
        RunClock(tmp_path, interval=0)


def test_each_process_names_its_commit_and_older_clocks_read_as_unknown(tmp_path):
    now = FakeNow()
    (tmp_path / "clock.json").write_text('{"wall_s": [4.0]}')  # a clock from before commits
    with RunClock(tmp_path, interval=3600, now=now, commit="abc") as clock:
        assert clock.commits() == ["", "abc"]
    with RunClock(tmp_path, interval=3600, now=now, commit="def+dirty") as clock:
        assert clock.commits() == ["", "abc", "def+dirty"]
    data = json.loads((tmp_path / "clock.json").read_text())
    assert data["commits"] == ["", "abc", "def+dirty"] and len(data["wall_s"]) == 3


def test_commits_that_do_not_match_the_processes_are_a_damaged_clock(tmp_path, caplog):
    (tmp_path / "clock.json").write_text('{"wall_s": [4.0, 5.0], "commits": ["abc"]}')
    with caplog.at_level(logging.WARNING), RunClock(tmp_path, interval=3600, commit="x") as c:
        assert c.commits() == ["", "x"] and math.isnan(c.total())
    assert "damaged" in caplog.text
