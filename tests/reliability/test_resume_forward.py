"""Resume can always move forward: safe overrides, stored replies without keys, failed batches
asked afresh, stopped runs summarised, infrastructure failures retried."""

import math

import pytest
from rundir_helpers import (
    BAD,
    FAST,
    GOOD,
    KilledAfter,
    ScriptedDesigner,
    cfg_for,
    comparable,
    compose_cfg,
    main_cmd,
    stored_results,
    write_config,
)

import roska.main
from roska.config import ConfigError
from roska.evolution.orchestrator import CoEvolution, RoundFailed, RunStopped
from roska.llm.base import MissingAPIKeyError
from roska.records import CandidatesFile, GaveUpRecord, JobResult, Summary

#: Eureka, one candidate per batch, one epoch each: batch 0's job, then batch 1's
EUREKA = ("method=eureka", *FAST, "scale.samples=1", "scale.epochs_eureka=1")


# -- overrides on resume -------------------------------------------------------------------------
def test_resume_runs_its_own_config_with_only_the_overrides_that_keep_the_experiment(tmp_path):
    d = tmp_path / "run"
    write_config(d, cfg_for("method=human", "scale=smoke", "seed=5", "ppo.gamma=0.9"))
    ok = [f"resume={d}", "executor.kind=pool", "executor.workers=3", "progress=false",
          "logger=none", "llm.api_base=http://localhost:1", "llm.replay=true",
          "llm.api_key_env=MY_KEY", "scale=smoke", "ppo.gamma=0.9"]
    cfg, run_dir, resumed = roska.main.resolve(compose_cfg(*ok), ok)
    assert resumed and run_dir == d.resolve() and cfg.resume is None
    # the run's own config ...
    assert (cfg.seed, cfg.ppo.gamma, cfg.method.name, cfg.scale.name) == (5, 0.9, "human", "smoke")
    # ... with the overrides that do not change the experiment applied
    assert (cfg.executor.kind, cfg.executor.workers, cfg.progress, cfg.logger) == (
        "pool", 3, False, "none")
    assert (cfg.llm.api_base, cfg.llm.replay, cfg.llm.api_key_env) == (
        "http://localhost:1", True, "MY_KEY")
    # anything else is refused, naming it (an override equal to the run's value changes nothing)
    bad = [f"resume={d}", "seed=3", "method=eureka", "ppo.gamma=0.9", "+experiment=roska_tts074",
           "progress=false"]
    with pytest.raises(ConfigError) as err:
        roska.main.resolve(compose_cfg(*bad), bad)
    msg = str(err.value)
    assert msg.startswith("resume: seed=3, method=eureka, +experiment=roska_tts074 would change")
    assert "executor.*" in msg and "llm.api_base" in msg
    with pytest.raises(ConfigError, match="not found"):
        roska.main.resolve(compose_cfg(f"resume={tmp_path}"), [f"resume={tmp_path}"])


# -- stored replies need no key ------------------------------------------------------------------
def test_a_resume_whose_replies_are_all_stored_needs_no_api_key(tmp_path, monkeypatch):
    offline = cfg_for(*EUREKA)
    whole = CoEvolution(offline, tmp_path / "whole").run()
    gpt = cfg_for(*EUREKA, "llm=openai")
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(MissingAPIKeyError, match="OPENAI_API_KEY"):  # a new run: at start-up
        roska.main.run(gpt, tmp_path / "new")
    # killed while batch 1 trained: every reply the run needs is stored
    d = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(offline, d, executor=KilledAfter(1)).run()
    write_config(d, gpt)
    resumed = roska.main.run(gpt, d, resumed=True)
    assert comparable(resumed, d) == comparable(whole, tmp_path / "whole")
    # killed before batch 1 was asked: the key is needed, and asked for, only then
    d2 = tmp_path / "run2"
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(offline, d2, executor=KilledAfter(0)).run()
    write_config(d2, gpt)
    with pytest.raises(MissingAPIKeyError, match="OPENAI_API_KEY"):
        roska.main.run(gpt, d2, resumed=True)
    assert stored_results(d2)["b00_reward_b00_a0_k0"]["status"] == "ok"  # batch 0 trained first


# -- failed batches ------------------------------------------------------------------------------
def test_a_batch_whose_rewards_all_failed_is_asked_afresh_on_resume(tmp_path):
    cfg = cfg_for(*EUREKA, "scale.rounds=1")
    d = tmp_path / "run"
    with pytest.raises(RoundFailed, match="failed their checks 4 times"):
        CoEvolution(cfg, d, designer=ScriptedDesigner([[BAD]] * 4)).run()
    assert GaveUpRecord.load(d / "rounds" / "b00" / "gave_up.json").attempts == 4
    again = ScriptedDesigner([[BAD], [GOOD.format(w=1.0)]])
    s = CoEvolution(cfg, d, designer=again).run()
    # the 4 stored failures are replayed, then the batch is asked afresh (with the feedback)
    assert len(again.requests) == 2 and again.requests[0].context.error_feedback
    assert s.status == "finished" and s.batches == 1 and s.failed_candidates == 5
    assert (d / "rounds" / "b00" / "ask5" / "replies.json").exists()
    # and a run that gives up again asks as many times more on the next resume
    d2 = tmp_path / "run2"
    for n, limit in ((4, 4), (4, 8)):
        with pytest.raises(RoundFailed, match=f"failed their checks {limit} times"):
            CoEvolution(cfg, d2, designer=ScriptedDesigner([[BAD]] * n)).run()


def test_a_later_batch_that_fails_for_good_stops_with_a_summary_of_the_best_so_far(tmp_path):
    cfg = cfg_for(*EUREKA)
    d = tmp_path / "run"
    with pytest.raises(RunStopped) as err:
        CoEvolution(cfg, d, designer=ScriptedDesigner([[GOOD.format(w=1.0)]] + [[BAD]] * 4)).run()
    assert "batch 1: all 1 rewards failed their checks 4 times" in str(err.value)
    assert "resume the run to ask batch 1 afresh" in str(err.value)
    s = Summary.load(d / "summary.json")
    assert s.status == "stopped" and s.stop_reason.startswith("batch 1: all 1 rewards failed")
    assert s.batches == 1 and math.isfinite(s.mts) and s.mts == err.value.summary.mts
    assert s.failed_candidates == 4 and (d / "best" / "policy.pt").exists()
    # resuming asks batch 1 afresh and finishes, with nothing of batch 0 trained again
    b00 = d / "jobs" / "b00_reward_b00_a0_k0" / "result.json"
    before = b00.stat().st_mtime_ns
    done = CoEvolution(cfg, d, designer=ScriptedDesigner([[GOOD.format(w=2.0)]])).run()
    assert done.status == "finished" and done.stop_reason == "" and done.batches == 2
    assert b00.stat().st_mtime_ns == before


@pytest.mark.slow
def test_the_command_exits_non_zero_when_a_later_batch_fails_and_its_resume_moves_on(tmp_path):
    """Two smoke runs of ``python -m roska.main`` with replies from files (about 40 s)."""
    replies = tmp_path / "replies"
    replies.mkdir()
    (replies / "a_good.md").write_text(GOOD.format(w=1.0))
    for name in "bcde":
        (replies / f"{name}_bad.md").write_text(BAD)
    d = tmp_path / "run"
    args = ["method=eureka", "scale=smoke", "scale.samples=1", "scale.epochs_eureka=1",
            "eval.episodes=0", "progress=false", "llm=files", f"llm.path={replies}"]
    p = main_cmd(*args, f"hydra.run.dir={d}", cwd=tmp_path)
    assert p.returncode == 1 and "Traceback" not in p.stderr
    assert "RunStopped: batch 1: all 1 rewards failed their checks 4 times" in p.stderr
    s = Summary.load(d / "summary.json")
    assert s.status == "stopped" and s.batches == 1
    q = main_cmd(f"resume={d}", "progress=false", cwd=tmp_path)  # the files cycle: a_good again
    assert q.returncode == 0, q.stderr[-2000:]
    s = Summary.load(d / "summary.json")
    assert s.status == "finished" and s.batches == 2 and s.failed_candidates == 4


# -- job faults ----------------------------------------------------------------------------------
def test_infrastructure_failures_train_again_on_resume_and_candidate_faults_stay(tmp_path):
    cfg = cfg_for(*EUREKA, "scale.rounds=1", "scale.samples=3")
    d = tmp_path / "run"
    texts = [GOOD.format(w=w) for w in (1.0, 2.0, 3.0)]
    CoEvolution(cfg, d, designer=ScriptedDesigner([texts])).run()
    keys = sorted(stored_results(d))
    # stored failures: the machine's, the candidate's, and one from before faults were recorded
    for key, fault in zip(keys, ["infrastructure", "candidate", ""], strict=True):
        path = d / "jobs" / key / "result.json"
        r = JobResult.load(path)
        r.status, r.reason, r.fault = "failed", f"{fault or 'old'} failure", fault
        r.records, r.state_path, r.state_sha256 = [], None, ""
        r.save(path)
    s = CoEvolution(cfg, d, designer=ScriptedDesigner([])).run()
    cands = CandidatesFile.load(d / "candidates.json").candidates
    assert [c.status for c in cands] == ["ok", "train_failed", "train_failed"]
    assert [c.error for c in cands[1:]] == ["candidate failure", "old failure"]
    after = stored_results(d)
    assert after[keys[0]]["status"] == "ok" and after[keys[0]]["fault"] == ""
    assert s.failed_candidates == 2 and s.best_batch == 0
