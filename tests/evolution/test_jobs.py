"""A job's checkpoint: a killed job continues exactly where it was, in its final training phase
or in its alpha search."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest
import torch

from roska.config import FitnessConfig, MethodConfig, PPOConfig, TaskConfig
from roska.envs.card import task_card
from roska.evolution.jobs import (
    CHECKPOINT,
    CheckpointMismatch,
    SearchPlan,
    TrainJob,
    job_fingerprint,
    load_checkpoint,
    run_job,
    truncate_csv_scalars,
)
from roska.fitness import FitnessTracker, series_fitness
from roska.records import RewardSpec, SearchCheckpoint

PPO = PPOConfig(horizon=8, minibatch_size=32, ppo_epochs=2, actor_hidden=[32], critic_hidden=[32])
TIMINGS = ("collect_s", "update_s", "wall_s")


def _job(out: Path, **kw) -> TrainJob:
    base = dict(
        key="j", task=TaskConfig(name="ant", kwargs={"max_episode_steps": 12}), ppo=PPO,
        num_envs=4, mujoco_threads=1, reward=RewardSpec("builtin", "human"), seed=7, epochs=6,
        out_dir=str(out), logger="csv", torch_threads=1,
    )
    return TrainJob(**{**base, **kw})


class Killed(BaseException):
    """What a SIGKILL looks like to the code after it: nothing more runs."""


def _killed_after(n: int):
    seen = []

    def progress(epoch_s: float) -> None:
        seen.append(epoch_s)
        if len(seen) == n:  # after epoch n's scalars are logged, before its checkpoint
            raise Killed

    return progress


def _records(result) -> list[str]:
    return [json.dumps({k: v for k, v in r.items() if k not in TIMINGS}) for r in result.records]


def _scalars(out: Path) -> dict[str, str]:
    root = out / "logs" / "scalars"
    return {str(f.relative_to(root)): f.read_text() for f in sorted(root.rglob("*.csv"))
            if f.stem not in TIMINGS}


def _state_equal(a: Path, b: Path) -> None:
    sa, sb = torch.load(a, weights_only=False), torch.load(b, weights_only=False)
    for part in ("actor", "critic", "obs_norm"):
        assert sa[part].keys() == sb[part].keys()
        for k in sa[part]:
            assert torch.equal(sa[part][k], sb[part][k]), (part, k)
    assert sa["frames"] == sb["frames"] and sa["lr"] == sb["lr"]


def test_a_job_killed_after_a_checkpoint_continues_bit_for_bit(tmp_path):
    whole = run_job(_job(tmp_path / "whole"))  # no checkpoints
    job = _job(tmp_path / "cut", checkpoint_s=1e-9)  # one after every epoch
    with pytest.raises(Killed):
        run_job(job, _killed_after(4))
    ckpt = load_checkpoint(job)
    assert len(ckpt.phase) == 3  # epoch 4 was logged, not checkpointed
    assert (tmp_path / "cut" / "logs" / "scalars" / "task_score.csv").read_text().count("\n") == 4
    resumed = run_job(job)
    assert resumed.status == "ok" and resumed.epochs == whole.epochs == 6
    assert resumed.frames == whole.frames
    assert _records(resumed) == _records(whole)
    _state_equal(Path(resumed.state_path), Path(whole.state_path))
    assert _scalars(tmp_path / "cut") == _scalars(tmp_path / "whole")  # the 4th line once
    assert not (tmp_path / "cut" / CHECKPOINT).exists()  # the result supersedes it


def test_a_search_job_killed_in_its_final_phase_keeps_its_search(tmp_path):
    start = run_job(_job(tmp_path / "start", epochs=2))
    card = task_card("ant", {"max_episode_steps": 12})
    method = MethodConfig(name="roska", search="uniform", uniform_points=2)
    search = SearchPlan(method=method, epochs=1, init_seed=3)
    kw = dict(start_state=start.state_path, search=search, card=card, epochs=4)
    whole = run_job(_job(tmp_path / "whole", **kw))
    job = _job(tmp_path / "cut", checkpoint_s=1e-9, **kw)
    n_search = whole.search.trials[0].epochs * len(whole.search.trials)
    with pytest.raises(Killed):
        run_job(job, _killed_after(n_search + 3))
    assert len(load_checkpoint(job).phase) == 2
    resumed = run_job(job)
    def search(r):
        return {k: v for k, v in r.search.to_json().items() if k != "overhead_s"}

    assert search(resumed) == search(whole) and len(whole.search.trials) == 2
    assert (resumed.epochs, resumed.frames) == (whole.epochs, whole.frames)
    assert _records(resumed) == _records(whole)
    _state_equal(Path(resumed.state_path), Path(whole.state_path))


def _search_jobs(tmp_path: Path, method: MethodConfig, epochs_bo: int = 2):
    start = run_job(_job(tmp_path / "start", epochs=2))
    card = task_card("ant", {"max_episode_steps": 12})
    search = SearchPlan(method=method, epochs=epochs_bo, init_seed=3)
    kw = dict(start_state=start.state_path, search=search, card=card, epochs=3)
    return _job(tmp_path / "whole", **kw), _job(tmp_path / "cut", checkpoint_s=1e-9, **kw)


def _search(result) -> dict:
    return {k: v for k, v in result.search.to_json().items() if k != "overhead_s"}


def _counting(seen: list):
    return lambda epoch_s: seen.append(epoch_s)


@pytest.mark.parametrize("method", [
    MethodConfig(name="roska", search="uniform", uniform_points=3),
    MethodConfig(name="roska", search="scbo", initial_points=[0.0, 1.0], bo_evaluations=3),
], ids=["uniform", "scbo"])
def test_a_job_killed_in_its_alpha_search_replays_its_finished_trials(tmp_path, method):
    whole_job, job = _search_jobs(tmp_path, method)
    whole = run_job(whole_job)
    assert [t.epochs for t in whole.search.trials] == [2, 2, 2]
    with pytest.raises(Killed):  # in trial 2's first epoch: trials 0 and 1 are in the checkpoint
        run_job(job, _killed_after(5))
    ckpt = load_checkpoint(job)
    assert isinstance(ckpt, SearchCheckpoint) and len(ckpt.trials) == 2
    assert [t["alpha"] for t in ckpt.trials] == [t.alpha for t in whole.search.trials[:2]]
    trained = []
    resumed = run_job(job, _counting(trained))
    assert len(trained) == 2 + 3  # trial 2 and the final phase; trials 0 and 1 were replayed
    assert _search(resumed) == _search(whole)
    assert (resumed.epochs, resumed.frames) == (whole.epochs, whole.frames)
    assert _records(resumed) == _records(whole)  # the best trial's records, then the phase's
    _state_equal(Path(resumed.state_path), Path(whole.state_path))
    assert not (tmp_path / "cut" / CHECKPOINT).exists()


def test_a_job_killed_between_its_search_and_its_first_phase_checkpoint_keeps_the_best_trial(
    tmp_path,
):
    whole_job, job = _search_jobs(tmp_path, MethodConfig(name="roska", search="uniform",
                                                         uniform_points=2))
    whole = run_job(whole_job)
    with pytest.raises(Killed):  # the final phase's first epoch, before its checkpoint
        run_job(job, _killed_after(2 + 2 + 1))
    ckpt = load_checkpoint(job)
    assert isinstance(ckpt, SearchCheckpoint) and len(ckpt.trials) == 2
    trained = []
    resumed = run_job(job, _counting(trained))
    assert len(trained) == 3  # only the final phase: the best trial's state came from the file
    assert _search(resumed) == _search(whole)
    assert _records(resumed) == _records(whole)
    _state_equal(Path(resumed.state_path), Path(whole.state_path))


def test_a_search_that_proposes_another_alpha_than_its_checkpoint_searches_again(
    tmp_path, caplog,
):
    whole_job, job = _search_jobs(tmp_path, MethodConfig(name="roska", search="uniform",
                                                         uniform_points=3))
    whole = run_job(whole_job)
    with pytest.raises(Killed):
        run_job(job, _killed_after(5))
    path = tmp_path / "cut" / CHECKPOINT
    ckpt = torch.load(path, weights_only=False)
    ckpt["trials"][1]["alpha"] = 0.25  # what another attempt's search could have proposed
    ckpt["trials"][1]["score"] = 1e9  # and its best: a replay of it would win the search
    ckpt["best"] = 1
    torch.save(ckpt, path)
    trained = []
    with caplog.at_level("WARNING", logger="roska.evolution.jobs"):
        resumed = run_job(job, _counting(trained))
    assert "proposed alpha 0.5 at trial 1, the checkpoint's attempt 0.25" in caplog.text
    assert "searching again from its first trial" in caplog.text
    assert len(trained) == 3 * 2 + 3
    assert _search(resumed) == _search(whole)
    assert _records(resumed) == _records(whole)
    _state_equal(Path(resumed.state_path), Path(whole.state_path))


def test_a_checkpoint_of_another_job_or_a_damaged_one_is_refused(tmp_path):
    job = _job(tmp_path / "j", checkpoint_s=1e-9)
    with pytest.raises(Killed):
        run_job(job, _killed_after(3))
    assert load_checkpoint(job) is not None
    # where it writes and its threads are not what it trains: the same fingerprint
    assert job_fingerprint(dataclasses.replace(job, out_dir="elsewhere", torch_threads=2,
                                               mujoco_threads=4, logger="none")) == \
        job_fingerprint(job)
    with pytest.raises(CheckpointMismatch, match="another job"):
        load_checkpoint(dataclasses.replace(job, seed=8))
    path = tmp_path / "j" / CHECKPOINT
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(CheckpointMismatch, match="does not load"):
        load_checkpoint(job)
    # in the job itself: a failure of the run, not of the candidate (retried on resume)
    res = run_job(job)
    assert res.status == "failed" and res.fault == "infrastructure" and "does not load" in res.reason


def test_truncating_csv_scalars_drops_later_steps_and_half_lines(tmp_path):
    f = tmp_path / "logs" / "scalars" / "terms" / "x.csv"
    f.parent.mkdir(parents=True)
    f.write_text("32,1.0\n64,2.0\n96,3.0\n128,4")
    truncate_csv_scalars(tmp_path, 64)
    assert f.read_text() == "32,1.0\n64,2.0\n"
    f.write_text("32,1.0\n64,2.0\n96,3")
    truncate_csv_scalars(tmp_path, 96)
    assert f.read_text() == "32,1.0\n64,2.0\n"
    truncate_csv_scalars(tmp_path / "none", 0)  # no logs: nothing to do


def _tb_steps(out: Path, tag: str) -> tuple[list[int], list[list[int]]]:
    """The steps TensorBoard shows for ``tag``, and those each event file holds."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run = out / "tb"
    per_file = []
    for f in sorted(run.glob("events.*"), key=lambda f: f.stat().st_mtime_ns):
        acc = EventAccumulator(str(f))
        acc.Reload()
        per_file.append([e.step for e in acc.Scalars(tag)])
    shown = EventAccumulator(str(run))
    shown.Reload()
    return [e.step for e in shown.Scalars(tag)], per_file


def test_tensorboard_drops_the_killed_attempts_steps_after_the_checkpoint(tmp_path):
    job = _job(tmp_path / "cut", checkpoint_s=1e-9, logger="tensorboard")
    with pytest.raises(Killed):
        run_job(job, _killed_after(4))
    run_job(job)
    shown, per_file = _tb_steps(tmp_path / "cut", "task_score")
    assert per_file[0] == [32, 64, 96, 128]  # the killed attempt logged epoch 4 ...
    assert shown == [32, 64, 96, 128, 160, 192]  # ... which TensorBoard shows once


# -- the kept state is the scored state ----------------------------------------------------------
def _scores(result) -> list[float]:
    return [r["task_score"] for r in result.records]


@pytest.mark.parametrize("fitness", [FitnessConfig(name="mts"),
                                     FitnessConfig(name="smoothed", window=3)],
                         ids=["mts", "smoothed"])
def test_the_kept_state_is_bit_for_bit_the_state_of_the_fitness_epoch(tmp_path, fitness):
    best = run_job(_job(tmp_path / "best", epochs=8, fitness=fitness, keep="best"))
    want = series_fitness(_scores(best), fitness)
    assert (best.fitness, best.fitness_se) == (want.value, want.se)
    # a task score is collected by the state before its epoch's update: epoch t keeps the
    # state after t epochs, which a job of t epochs ends with (same seed: same first t epochs)
    assert best.best_epoch == want.epoch
    assert best.last_state_path and Path(best.last_state_path).is_file()
    short = run_job(_job(tmp_path / "short", epochs=best.best_epoch, fitness=fitness))
    _state_equal(Path(best.state_path), Path(short.state_path))
    last = run_job(_job(tmp_path / "last", epochs=8, fitness=fitness, keep="last"))
    _state_equal(Path(best.last_state_path), Path(last.state_path))
    assert last.best_epoch == 8 and last.last_state_path is None
    assert _records(last) == _records(best)


def test_validation_keeps_the_state_it_validated_and_counts_its_steps(tmp_path):
    fitness = FitnessConfig(name="validation", every=3, episodes=4)
    best = run_job(_job(tmp_path / "best", epochs=7, fitness=fitness, keep="best"))
    # rounds after epochs 3, 6 and the last, 7: each 4 episodes of at most 12 steps on 4 copies
    assert 0 < best.validation_frames <= 3 * 12 * 4 and best.validation_frames % 4 == 0
    assert best.best_epoch in (3, 6, 7) and math.isfinite(best.fitness_se)
    short = run_job(_job(tmp_path / "short", epochs=best.best_epoch))
    _state_equal(Path(best.state_path), Path(short.state_path))


def test_a_continued_phase_scores_its_windows_over_the_history(tmp_path):
    fitness = FitnessConfig(name="smoothed", window=4)
    first = run_job(_job(tmp_path / "a", epochs=6, fitness=fitness, keep="best"))
    hist = _scores(first)
    ext = run_job(_job(tmp_path / "b", epochs=4, fitness=fitness, keep="best", history=hist,
                       start_state=first.last_state_path))
    tracker = FitnessTracker(fitness, history=hist)
    for s in _scores(ext):
        tracker.add_epoch(s)
    want = tracker.finish()
    assert (ext.fitness, ext.best_epoch) == (want.value, want.epoch)


@pytest.mark.parametrize("fitness", [FitnessConfig(name="smoothed", window=3),
                                     FitnessConfig(name="validation", every=2, episodes=4)],
                         ids=["smoothed", "validation"])
def test_a_killed_job_resumes_to_the_same_kept_state(tmp_path, fitness):
    kw = dict(fitness=fitness, keep="best")
    whole = run_job(_job(tmp_path / "whole", **kw))
    job = _job(tmp_path / "cut", checkpoint_s=1e-9, **kw)
    with pytest.raises(Killed):
        run_job(job, _killed_after(4))
    resumed = run_job(job)
    assert (resumed.fitness, resumed.fitness_se, resumed.best_epoch) == (
        whole.fitness, whole.fitness_se, whole.best_epoch)
    assert resumed.validation_frames == whole.validation_frames
    _state_equal(Path(resumed.state_path), Path(whole.state_path))
    _state_equal(Path(resumed.last_state_path), Path(whole.last_state_path))


def test_a_search_job_keeps_its_best_trials_state_when_the_trial_scored_higher(tmp_path):
    start = run_job(_job(tmp_path / "start", epochs=2))
    card = task_card("ant", {"max_episode_steps": 12})
    method = MethodConfig(name="roska", search="uniform", uniform_points=2)
    kw = dict(start_state=start.state_path, card=card, epochs=3, keep="best",
              fitness=FitnessConfig(name="mts"),
              search=SearchPlan(method=method, epochs=3, init_seed=3))
    res = run_job(_job(tmp_path / "s", **kw))
    want = series_fitness(_scores(res), FitnessConfig(name="mts"))
    # the phase is the best trial's 3 epochs, then 3 more: the fitness picks among all 6
    assert len(res.records) == 6 and (res.fitness, res.best_epoch) == (want.value, want.epoch)
    assert Path(res.state_path).is_file() and Path(res.last_state_path).is_file()
