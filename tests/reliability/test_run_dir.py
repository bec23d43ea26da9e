"""The run directory is owned: a lock, a config fingerprint, unique default names, relative
paths, verified checkpoints, damaged records named, finished runs left alone."""

import json
import os
import re
import shutil
import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from rundir_helpers import (
    CONF,
    FAST,
    GOOD,
    ROOT,
    KilledAfter,
    KilledInJob,
    KilledInSearch,
    ScriptedDesigner,
    cfg_for,
    comparable,
    json_texts,
    main_cmd,
    stored_results,
    write_config,
)

import roska.main
from roska.config import register_configs
from roska.evolution.orchestrator import CheckpointError, CoEvolution, verify_state
from roska.evolution.store import RunStore
from roska.records import (
    CorruptRecord,
    JobResult,
    RewardCheck,
    Summary,
    sha256_file,
)
from roska.rundir import RunDirError, RunLock, RunLocked, check_new_run_dir

pytestmark = pytest.mark.process

#: ROSKA with one candidate per batch: b00, its extension b00_winner, b01 (SC-BO), b01_winner
ROSKA = ("method=roska", *FAST, "scale.samples=1")

HOLD_LOCK = """
import sys, time
from roska.rundir import RunLock

RunLock(sys.argv[1]).acquire()
print("locked", flush=True)
time.sleep(600)
"""


# -- the lock ------------------------------------------------------------------------------------
def test_a_second_run_on_a_locked_directory_fails_at_once_naming_the_holder(tmp_path):
    d = tmp_path / "run"
    holder = subprocess.Popen([sys.executable, "-c", HOLD_LOCK, str(d)], stdout=subprocess.PIPE,
                              text=True, cwd=ROOT)
    try:
        assert holder.stdout.readline().strip() == "locked"
        info = json.loads((d / ".lock").read_text())
        assert info["pid"] == holder.pid and info["host"]
        with pytest.raises(RunLocked, match=f"PID {holder.pid} on "):
            RunLock(d).acquire()
        cfg = cfg_for("method=human", *FAST)
        with pytest.raises(RunLocked, match=f"PID {holder.pid}"):
            CoEvolution(cfg, d).run()
        with pytest.raises(RunLocked, match=f"PID {holder.pid}"):
            roska.main.run(cfg, d)
        assert sorted(p.name for p in d.iterdir()) == [".lock"]  # nothing ran
    finally:
        holder.kill()
        holder.wait()
    # the lock went with its (killed) process: no stale lock
    lock = RunLock(d)
    with lock, lock:  # re-entrant on the same object (main hands its lock to the orchestrator)
        assert lock.held and json.loads((d / ".lock").read_text())["pid"] == os.getpid()
        with pytest.raises(RunLocked, match=f"PID {os.getpid()} on "):
            RunLock(d).acquire()  # another lock, even in this process
        with pytest.raises(RunLocked, match=f"PID {os.getpid()} on "):
            CoEvolution(cfg, d).run()
        CoEvolution(cfg, d, lock=lock)  # the holder's own lock is accepted
        with pytest.raises(ValueError, match="the lock of .* was given for the run in"):
            CoEvolution(cfg, tmp_path / "other", lock=lock)
    assert not lock.held
    RunLock(d).acquire().release()


# -- the config fingerprint ----------------------------------------------------------------------
def test_a_new_run_refuses_a_directory_that_holds_a_run_naming_the_differing_keys(tmp_path):
    a = cfg_for("method=human", *FAST)
    d = tmp_path / "run"
    write_config(d, a)
    saved = (d / "config.yaml").read_text()
    b = cfg_for("method=human", *FAST, "seed=1", "ppo.gamma=0.9")
    with pytest.raises(RunDirError) as err:
        check_new_run_dir(d, b)
    msg = str(err.value)
    assert "another config" in msg and "seed (0 -> 1)" in msg and "ppo.gamma (0.99 -> 0.9)" in msg
    assert "executor" not in msg and "resume" not in msg
    # the same experiment (another executor, logger, progress bar) is the same run: resume it
    same = cfg_for("method=human", *FAST, "executor.kind=pool", "progress=true", "logger=none")
    with pytest.raises(RunDirError, match=re.escape(f"resume={d}")):
        check_new_run_dir(d, same)
    # roska.main refuses before writing anything
    with pytest.raises(RunDirError, match="another config"):
        roska.main.run(b, d)
    assert sorted(p.name for p in d.iterdir()) == [".lock", "config.yaml"]
    assert (d / "config.yaml").read_text() == saved
    # the orchestrator, too, refuses a directory whose config.yaml is of another experiment
    with pytest.raises(RunDirError, match="seed"):
        CoEvolution(b, d).run()
    # a directory with only Hydra's files is empty; one with anything else is not
    fresh = tmp_path / "fresh"
    (fresh / ".hydra").mkdir(parents=True)
    (fresh / "main.log").write_text("")
    check_new_run_dir(fresh, a)
    (fresh / "notes.txt").write_text("mine")
    with pytest.raises(RunDirError, match="no config.yaml"):
        check_new_run_dir(fresh, a)


# -- default directory names ---------------------------------------------------------------------
def test_default_run_directories_are_unique_to_the_second_and_beyond():
    register_configs()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfgs = [compose(config_name="config", overrides=["method=human", "seed=4"],
                        return_hydra_config=True) for _ in range(3)]
    dirs = [OmegaConf.select(c, "hydra.run.dir") for c in cfgs]
    assert len(set(dirs)) == 3  # composed in the same second, still three directories
    for d in dirs:
        assert re.fullmatch(r"outputs/ant/human/\d{4}-\d\d-\d\d_\d\d-\d\d-\d\d_seed4_[0-9a-f]{6}", d)
    # one value per config: the run's directory does not change as it is read again
    assert OmegaConf.select(cfgs[0], "hydra.run.dir") == dirs[0]
    assert OmegaConf.select(cfgs[0], "hydra.sweep.dir").endswith(dirs[0][-6:])


# -- relative paths ------------------------------------------------------------------------------
def test_a_moved_run_resumes_and_a_copied_one_reads_its_own_files(tmp_path):
    cfg = cfg_for(*ROSKA, "eval.episodes=2", "eval.num_envs=2")
    whole = CoEvolution(cfg, tmp_path / "whole").run()
    expected = comparable(whole, tmp_path / "whole")
    # killed after b00, b00_winner and b01, then moved elsewhere
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, tmp_path / "a", executor=KilledAfter(3)).run()
    for path, text in json_texts(tmp_path / "a").items():  # no record names its directory
        assert str(tmp_path) not in text, path
    shutil.move(tmp_path / "a", tmp_path / "elsewhere" / "a")
    moved = CoEvolution(cfg, tmp_path / "elsewhere" / "a").run()
    assert comparable(moved, tmp_path / "elsewhere" / "a") == expected
    # a copy of a killed run, whose original's states are then destroyed, resumes on its own
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, tmp_path / "orig", executor=KilledAfter(3)).run()
    shutil.copytree(tmp_path / "orig", tmp_path / "copy")
    for state in (tmp_path / "orig").rglob("*.pt"):
        state.write_bytes(b"not a state")
    copied = CoEvolution(cfg, tmp_path / "copy").run()
    assert comparable(copied, tmp_path / "copy") == expected
    assert Summary.load(tmp_path / "copy" / "summary.json").best_checkpoint == str(
        tmp_path / "copy" / "best" / "policy.pt")


def test_a_check_record_stores_its_files_beside_it(tmp_path):
    cfg = cfg_for("method=eureka", *FAST, "scale.rounds=1", "scale.samples=1",
                  "scale.epochs_eureka=1")
    CoEvolution(cfg, tmp_path / "run", designer=ScriptedDesigner([[GOOD.format(w=1.0)]])).run()
    check = next((tmp_path / "run" / "rounds").rglob("*.check.json"))
    raw = json.loads(check.read_text())
    assert raw["code_path"] == check.name.replace(".check.json", ".py")
    assert raw["script_path"] == check.name.replace(".check.json", ".ts")
    assert RewardCheck.load(check).code_path == str(check.with_suffix("").with_suffix(".py"))
    cands = json.loads((tmp_path / "run" / "candidates.json").read_text())["candidates"]
    assert cands[0]["reward"]["check"] == f"rounds/b00/ask0/{check.name}"


# -- verified checkpoints ------------------------------------------------------------------------
def test_every_state_is_hashed_and_a_damaged_one_is_trained_again_on_resume(tmp_path, caplog):
    cfg = cfg_for(*ROSKA)
    whole = CoEvolution(cfg, tmp_path / "whole").run()
    for key, r in stored_results(tmp_path / "whole").items():
        assert r["state_path"] == f"jobs/{key}/state.pt"
        assert r["state_sha256"] == sha256_file(tmp_path / "whole" / r["state_path"])
    d = tmp_path / "a"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, d, executor=KilledAfter(3)).run()
    state = d / "jobs" / "b00_winner" / "state.pt"
    state.write_bytes(state.read_bytes()[: state.stat().st_size // 2])  # truncated
    result = next((d / "jobs").glob("b01_*/result.json"))
    result.write_text(result.read_text()[:100])  # a truncated record
    caplog.set_level("WARNING")
    resumed = CoEvolution(cfg, d).run()
    assert comparable(resumed, d) == comparable(whole, tmp_path / "whole")
    assert f"{state} is damaged" in caplog.text and str(result) in caplog.text
    assert "training it again" in caplog.text
    assert sha256_file(d / "best" / "policy.pt") == sha256_file(tmp_path / "whole" / "best" / "policy.pt")


def test_a_job_killed_before_its_result_trains_again_in_an_empty_directory(tmp_path, caplog):
    cfg = cfg_for(*ROSKA)
    whole = CoEvolution(cfg, tmp_path / "whole").run()
    d = tmp_path / "a"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, d, executor=KilledAfter(3)).run()
    # the third job was killed while it trained: its scalars so far, no result, no state
    key = sorted(stored_results(d))[-1]
    job = d / "jobs" / key
    (job / "result.json").unlink()
    (job / "state.pt").unlink()
    stale = job / "logs" / "scalars" / "reward.csv"
    stale.write_text(stale.read_text() + "999999,-7.0\n")
    (d / "retried" / f"{key}.0").mkdir(parents=True)  # an earlier retry's attempt stays
    caplog.set_level("WARNING")
    resumed = CoEvolution(cfg, d).run()
    assert comparable(resumed, d) == comparable(whole, tmp_path / "whole")
    aside = d / "retried" / f"{key}.1"
    assert not any((d / "retried" / f"{key}.0").iterdir())
    assert f"job {key}: an earlier attempt stopped before its result" in caplog.text
    assert str(aside) in caplog.text
    assert (aside / "logs" / "scalars" / "reward.csv").read_text().endswith("999999,-7.0\n")
    fresh = (job / "logs" / "scalars" / "reward.csv").read_text()
    assert fresh == (tmp_path / "whole" / "jobs" / key / "logs" / "scalars" / "reward.csv").read_text()
    assert "999999" not in fresh


def test_a_run_killed_inside_its_one_job_continues_it_from_its_checkpoint(tmp_path, caplog):
    """A baseline's single job, killed after 3 of its 4 epochs (checkpoints after each):
    resumed, it trains the last epoch only, and the run's records are the uninterrupted
    run's; the job's scalars hold each epoch once. Without a checkpoint of this job (another
    seed's), the attempt is set aside and trained again."""
    over = ("method=human", *FAST, "eval.episodes=2", "executor.checkpoint_s=1e-9")
    cfg = cfg_for(*over)
    whole = CoEvolution(cfg, tmp_path / "whole").run()
    d = tmp_path / "a"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, d, executor=KilledInJob(3)).run()
    (key,) = [p.name for p in (d / "jobs").iterdir()]
    assert (d / "jobs" / key / "checkpoint.pt").is_file()
    caplog.set_level("INFO")
    resumed = CoEvolution(cfg, d).run()
    assert f"job {key}: continuing from its checkpoint after epoch 2 of 4" in caplog.text
    assert comparable(resumed, d) == comparable(whole, tmp_path / "whole")
    assert not (d / "retried").exists()
    for f in ("reward.csv", "task_score.csv"):
        got = (d / "jobs" / key / "logs" / "scalars" / f).read_text()
        assert got == (tmp_path / "whole" / "jobs" / key / "logs" / "scalars" / f).read_text()
        assert got.count("\n") == 4
    # another job's checkpoint in the directory: set aside, trained from its first epoch
    other = tmp_path / "b"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg_for(*over, "seed=1"), other, executor=KilledInJob(3)).run()
    shutil.copy(other / "jobs" / key / "checkpoint.pt", d / "jobs" / key / "checkpoint.pt")
    (d / "jobs" / key / "result.json").unlink()
    (d / "summary.json").unlink()
    CoEvolution(cfg, d).run()
    assert f"job {key}: an earlier attempt stopped before its result, and its checkpoint" in caplog.text
    assert "was written by another job" in caplog.text
    assert (d / "retried" / f"{key}.0" / "checkpoint.pt").is_file()
    assert JobResult.load(d / "jobs" / key / "result.json").epochs == 4


def test_a_run_killed_in_an_alpha_search_replays_the_trials_it_finished(tmp_path, caplog):
    """ROSKA killed in batch 1's SC-BO job, in the first epoch of its third trial: resumed,
    the job replays trials 0 and 1 from its checkpoint and trains the rest; the run's records
    are the uninterrupted run's."""
    cfg = cfg_for(*ROSKA, "executor.checkpoint_s=1e-9")
    whole = CoEvolution(cfg, tmp_path / "whole").run()
    d = tmp_path / "a"
    (key,) = [p.parent.name for p in sorted((tmp_path / "whole" / "jobs").glob("*/result.json"))
              if JobResult.load(p).search is not None]
    search = JobResult.load(tmp_path / "whole" / "jobs" / key / "result.json").search
    assert key.startswith("b01_") and len(search.trials) == 3
    per_trial = search.trials[0].epochs
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, d, executor=KilledInSearch(2 * per_trial + 1)).run()
    assert (d / "jobs" / key / "checkpoint.pt").is_file()
    caplog.set_level("INFO")
    resumed = CoEvolution(cfg, d).run()
    assert f"job {key}: continuing from its checkpoint after 2 trials of its alpha search" \
        in caplog.text
    assert comparable(resumed, d) == comparable(whole, tmp_path / "whole")
    assert not (d / "retried").exists()


def test_a_state_damaged_while_the_run_uses_it_is_a_clear_error(tmp_path, monkeypatch):
    real_seal = RunStore.seal

    def seal_then_damage(self, job, r):
        real_seal(self, job, r)
        if job.key != "b00_winner" and r.state_path:
            for path in (r.state_path, r.last_state_path):
                if path:
                    with open(path, "ab") as f:
                        f.write(b"altered")

    monkeypatch.setattr(RunStore, "seal", seal_then_damage)
    with pytest.raises(CheckpointError) as err:
        CoEvolution(cfg_for(*ROSKA), tmp_path).run()
    msg = str(err.value)
    assert "jobs/b00_" in msg and "state.pt: the trained state is damaged" in msg
    assert "delete" in msg and "resume the run" in msg
    with pytest.raises(CheckpointError, match="missing"):
        verify_state(str(tmp_path / "nope" / "state.pt"), "00")
    verify_state(str(tmp_path / "nope" / "state.pt"), "")  # nothing recorded: nothing to check


# -- damaged records -----------------------------------------------------------------------------
@pytest.mark.parametrize("cls, name, hint", [
    (Summary, "summary.json", "resume the run"),
    (JobResult, "jobs/k/result.json", "delete the job's directory"),
    (RewardCheck, "r.check.json", "check the reward again"),
])
def test_a_damaged_record_names_its_file_and_what_to_do(tmp_path, cls, name, hint):
    path = tmp_path / name
    cls().save(path)
    path.write_text(path.read_text()[:15])
    with pytest.raises(CorruptRecord) as err:
        cls.load(path)
    assert str(path) in str(err.value) and "unreadable (JSONDecodeError" in str(err.value)
    assert hint in str(err.value)
    path.write_text("[1, 2]")
    with pytest.raises(CorruptRecord, match=re.escape(f"{path}: expected a JSON object")):
        cls.load(path)


# -- finished runs -------------------------------------------------------------------------------
def test_resuming_a_finished_baseline_reports_its_summary_and_touches_nothing(tmp_path,
                                                                              monkeypatch):
    cfg = cfg_for("method=human", *FAST, "eval.episodes=2", "eval.num_envs=2")
    d = tmp_path / "run"
    first = roska.main.run(cfg, d)
    assert first.status == "finished" and first.stop_reason == ""
    files = {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in d.rglob("*")
             if p.is_file() and p.name != ".lock"}
    monkeypatch.setattr(CoEvolution, "run", lambda self: pytest.fail("the run ran again"))
    again = roska.main.run(cfg, d, resumed=True)
    assert again.to_json() == Summary.load(d / "summary.json").to_json()
    assert again.mts == first.mts and again.wall_s == first.wall_s
    assert {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in files} == files


# -- the command ---------------------------------------------------------------------------------
def test_the_command_refuses_a_locked_or_damaged_run_with_one_message(tmp_path):
    """Two ``python -m roska.main`` start-ups that stop before training (10 s together)."""
    cfg = cfg_for("method=eureka", *FAST, "scale.samples=1", "scale.epochs_eureka=1")
    d = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, d, executor=KilledAfter(0)).run()
    write_config(d, cfg)
    with RunLock(d):
        p = main_cmd(f"resume={d}", cwd=tmp_path)
    assert p.returncode == 1 and "Traceback" not in p.stderr
    assert f"RunLocked: {d} is in use by another roska run (PID {os.getpid()} on " in p.stderr
    replies = d / "rounds" / "b00" / "ask0" / "replies.json"
    replies.write_text(replies.read_text()[:30])
    p = main_cmd(f"resume={d}", cwd=tmp_path)
    assert p.returncode == 1 and "Traceback" not in p.stderr
    assert f"{replies}: unreadable" in p.stderr and "delete" in p.stderr
    assert not list(tmp_path.glob("outputs/*/*/*/config.yaml"))


def test_the_layout_names_the_small_records_of_a_run_and_nothing_large(tmp_path):
    from roska.rundir import RunLayout

    layout = RunLayout(tmp_path)
    rf = layout.reward_files(1, 0, 2)
    small = [layout.config_file, layout.hydra_overrides_file, layout.summary_file,
             layout.rounds_file, layout.best_record, layout.eval_file, layout.best_reward,
             layout.replies_file(1, 0), rf.code, rf.check, layout.gave_up_file(3)]
    large = [layout.candidates_file, layout.request_file(1, 0), rf.error, layout.best_policy,
             layout.best_actor, layout.checkpoint_file(layout.job_dir("b01_x")),
             layout.result_file(layout.job_dir("b01_x")), layout.hydra_config_file]
    for f in small + large:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("x")
    got = layout.record_files()
    assert sorted(got) == sorted(small)
    assert len(got) == len(set(got))
    assert RunLayout(tmp_path / "empty").record_files() == []
