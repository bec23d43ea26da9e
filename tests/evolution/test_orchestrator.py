"""The co-evolution loop end to end on ant at smoke size, with the offline and scripted designers."""

import dataclasses
import json
from pathlib import Path

import pytest
from doubles import KilledAfter, ScriptedDesigner
from hydra import compose, initialize_config_dir

from roska.config import register_configs, to_dataclass
from roska.evolution.executors import LocalPoolExecutor
from roska.evolution.orchestrator import CoEvolution
from roska.metrics import planned_tts
from roska.records import Summary

CONF = str(Path(__file__).resolve().parents[2] / "conf")
FAST = [
    "scale=smoke", "method.initial_points=[0.0,1.0]", "method.bo_evaluations=3",
    "ppo.update_threads=1", "progress=false",
]


def cfg_for(*overrides):
    register_configs()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return to_dataclass(compose(config_name="config", overrides=list(overrides)))


def _tts(cfg):
    return planned_tts(cfg.method, cfg.scale)


@pytest.mark.parametrize(
    "overrides, epochs, ratio",
    [
        (["method=eureka"], 90000, 1.0),
        (["method=roska"], 80300, 0.89),
        (["+experiment=roska_tts074"], 66800, 0.74),
        (["+experiment=roska_tts056"], 50400, 0.56),
        (["method=roska_tts074"], 66800, 0.74),
        (["method=roska_tts056"], 50400, 0.56),
        (["method=roska_u"], 210000, 2.33),
        (["method=roska_frozen"], 80300, 0.89),
        (["method=roska_fixed"], 27500, 0.31),
        (["method=human"], 3000, 0.03),
        (["method=sparse"], 3000, 0.03),
        # matched baselines: ROSKA's final policy trains 500 + 2500 + 4 x (200 + 300 + 2500)
        # = 15000 epochs in sequence; its whole TTS is 80300
        (["method=sparse_seq"], 15000, 0.17),
        (["method=human", "method.epochs=sequential"], 15000, 0.17),
        (["method=human_tts"], 80300, 0.89),
        (["method=sparse", "method.epochs=tts"], 80300, 0.89),
    ],
)
def test_paper_scale_tts_matches_the_appendix(overrides, epochs, ratio):
    cfg = cfg_for("scale=paper", *overrides)
    assert _tts(cfg) == epochs
    assert round(epochs / 90000, 2) == ratio


def _records(run_dir):
    return (
        json.loads((run_dir / "summary.json").read_text()),
        json.loads((run_dir / "rounds.json").read_text())["batches"],
    )


@pytest.fixture(scope="module")
def roska_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("roska")
    cfg = cfg_for("method=roska", *FAST)
    summary = CoEvolution(cfg, run_dir).run()
    return cfg, run_dir, summary


def test_roska_smoke_records(roska_run):
    cfg, run_dir, summary = roska_run
    s, rounds = _records(run_dir)
    # on disk its paths are relative to the run directory; read back, they are under it
    assert Summary.load(run_dir / "summary.json").to_json() == summary.to_json()
    assert s["best_checkpoint"] == "best/policy.pt"
    assert len(rounds) == cfg.scale.rounds == s["batches"]
    for e in rounds:
        assert len(e["candidates"]) == cfg.scale.samples
    # batch 1 evolved each candidate from theta_best through SC-BO: 3 trials each
    for c in rounds[1]["candidates"]:
        if c["status"] == "ok":
            assert len(c["search"]["trials"]) == 3
            assert {t["alpha"] for t in c["search"]["trials"]} >= {0.0, 1.0}
    # the best is replaced only on improvement
    best = None
    for e in rounds:
        if best is None or e["winner_score"] > best:
            assert e["outcome"] == "new best"
            best = e["winner_score"]
        else:
            assert e["outcome"].startswith("no improvement")
    assert s["fitness_value"] == pytest.approx(best)  # V: the fitness every decision used
    assert s["tts_epochs"] == _tts(cfg)  # nothing failed: exact, as planned
    assert (run_dir / "best" / "policy.pt").exists() and (run_dir / "best" / "reward.py").exists()
    assert any((run_dir / "rounds" / "b01" / "ask0").glob("*.reply.md"))
    assert s["llm"]["replies"] == cfg.scale.rounds * cfg.scale.samples
    # every job's final training phase is logged through torchrl's CSV logger
    assert any((run_dir / "jobs").glob("*/logs/scalars/task_score.csv"))


def test_eureka_smoke(tmp_path):
    cfg = cfg_for("method=eureka", *FAST)
    summary = CoEvolution(cfg, tmp_path).run()
    s, rounds = _records(tmp_path)
    assert summary.tts_epochs == _tts(cfg) == 2 * 2 * 4
    for e in rounds:
        for c in e["candidates"]:
            assert c["search"] is None and c["epochs"] == cfg.scale.epochs_eureka
    # the second batch's prompt carries the first batch's winning code
    req = json.loads((tmp_path / "rounds" / "b01" / "ask0" / "request.json").read_text())
    winner_code = (tmp_path / "rounds" / "b00" / "ask0" / f"{rounds[0]['winner']}.py").read_text()
    body = winner_code.split("def compute_reward")[1][:200]
    assert body in req["messages"][-1]["content"]


GOOD = """Here is a reward.
```python
import torch
from typing import Dict, Tuple

def compute_reward(velocity: torch.Tensor, up_proj: torch.Tensor) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    forward = {w} * velocity[:, 0]
    upright = 0.1 * up_proj
    return forward + upright, {{"forward": forward, "upright": upright}}
```
"""
BAD = "I cannot write code today."


def test_compile_failures_count_toward_k_and_all_failed_batches_are_asked_again(tmp_path):
    cfg = cfg_for("method=eureka", *FAST, "scale.rounds=1")
    designer = ScriptedDesigner([[BAD, BAD], [BAD, GOOD.format(w=1.0)]])
    summary = CoEvolution(cfg, tmp_path, designer=designer).run()
    assert len(designer.requests) == 2
    # the re-ask carries the execution-error feedback
    assert "no code" in designer.requests[1].messages[-1]["content"].lower() or (
        designer.requests[1].context.error_feedback is not None
    )
    cands = json.loads((tmp_path / "candidates.json").read_text())["candidates"]
    assert [c["status"] for c in cands] == ["compile_error"] * 3 + ["ok"]
    assert summary.failed_candidates == 3


def test_dynamic_population_keeps_best_until_improvement(tmp_path, monkeypatch):
    """A designer whose second batch never beats the first: theta_best is kept, DP asks again."""
    import roska.evolution.orchestrator as orch

    cfg = cfg_for("method=roska", *FAST, "scale.rounds=3")
    designer = ScriptedDesigner(
        [[GOOD.format(w=1.0)] * 2, [GOOD.format(w=0.5)] * 2, [GOOD.format(w=2.0)] * 2]
    )
    # scripted scores: batch 0 winner 1.0, batch 1 winner 0.5 (no improvement), batch 2 2.0
    scores = {0: 1.0, 1: 0.5, 2: 2.0}
    real_extend = orch.CoEvolution._extend

    def fake_extend(self, key, winner, result, epochs):
        best = real_extend(self, key, winner, result, epochs)
        return dataclasses.replace(best, score=scores[winner.batch])

    monkeypatch.setattr(orch.CoEvolution, "_extend", fake_extend)
    CoEvolution(cfg, tmp_path, designer=designer).run()
    _, rounds = _records(tmp_path)
    assert [e["outcome"].split(":")[0] for e in rounds] == ["new best", "no improvement", "new best"]
    assert [e["dp_round"] for e in rounds] == [0, 0, 0]
    # batch 2 was asked with theta_best's (batch 0's) code, not batch 1's
    assert "1.0 * velocity" in designer.requests[2].messages[-1]["content"]
    # the re-ask repeats batch 1's prompt, but with its own seed (fresh samples, past the cache)
    assert designer.requests[2].messages == designer.requests[1].messages
    assert designer.requests[2].seed != designer.requests[1].seed
    assert "0.5 * velocity" not in designer.requests[2].messages[-1]["content"]


def _comparable(summary):
    return {k: v for k, v in summary.to_json().items()
            if k not in ("wall_s", "run_wall_s", "processes", "commits", "best_reward",
                         "best_checkpoint", "best_history")}


def test_resume_after_kill_gives_the_same_summary(tmp_path, roska_run):
    cfg, _, uninterrupted = roska_run
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, tmp_path, executor=KilledAfter(3)).run()
    assert not (tmp_path / "summary.json").exists()
    killed_s = json.loads((tmp_path / "clock.json").read_text())["wall_s"]
    assert len(killed_s) == 1 and killed_s[0] > 0
    resumed = CoEvolution(cfg, tmp_path).run()
    assert _comparable(resumed) == _comparable(uninterrupted)
    # the run's time is both processes'; the summary's wall_s only the last one's
    assert uninterrupted.processes == 1 and resumed.processes == 2
    assert len(uninterrupted.commits) == 1 and len(resumed.commits) == 2  # one per process
    assert uninterrupted.run_wall_s >= uninterrupted.wall_s
    entries = json.loads((tmp_path / "clock.json").read_text())["wall_s"]
    assert entries[0] == killed_s[0]
    assert killed_s[0] + resumed.wall_s <= resumed.run_wall_s <= sum(entries)


@pytest.mark.process
def test_process_pool_gives_the_same_results(tmp_path, roska_run):
    cfg, _, sequential = roska_run
    ex = LocalPoolExecutor(2)
    try:
        pooled = CoEvolution(cfg, tmp_path, executor=ex).run()
    finally:
        ex.close()
    assert _comparable(pooled) == _comparable(sequential)


@pytest.mark.slow
def test_ray_executor_gives_the_same_results(tmp_path, roska_run):
    """On a local Ray instance (``pip install 'ray[default]'``); slow: Ray's start-up."""
    ray = pytest.importorskip("ray")
    from roska.evolution.executors import RayExecutor

    cfg, _, sequential = roska_run
    try:
        ex = RayExecutor("local", cpus_per_job=1)
        got = CoEvolution(cfg, tmp_path, executor=ex).run()
    finally:
        ray.shutdown()
    assert _comparable(got) == _comparable(sequential)


# -- methods as rows, baselines on the same path, records, checks once -----------------------
def _strict_json_files(run_dir):
    def no_constant(name):
        raise ValueError(f"non-strict JSON constant {name}")

    files = sorted(run_dir.rglob("*.json"))
    for f in files:
        json.loads(f.read_text(), parse_constant=no_constant)
    return files


def test_a_run_with_failed_candidates_writes_only_strict_json(tmp_path):
    cfg = cfg_for("method=eureka", *FAST, "scale.rounds=1")
    designer = ScriptedDesigner([[BAD, GOOD.format(w=1.0)]])
    CoEvolution(cfg, tmp_path, designer=designer).run()
    files = _strict_json_files(tmp_path)
    names = {f.name for f in files}
    assert {"summary.json", "rounds.json", "candidates.json", "result.json", "best.json",
            "reward_b00_a0_k1.check.json"} <= names
    cands = json.loads((tmp_path / "candidates.json").read_text())["candidates"]
    assert cands[0]["status"] == "compile_error" and cands[0]["score"] is None


def test_each_reward_is_checked_and_dry_run_once_per_candidate(tmp_path, monkeypatch):
    """One SC-BO candidate with 3 alpha trials, post-training and a winner extension."""
    import roska.reward.compile as compile_mod
    import roska.reward.pipeline as pipeline

    calls = {"check": 0, "dry_run": 0}
    real_check, real_dry = compile_mod.check_source, pipeline.dry_run

    def count_check(*a, **k):
        calls["check"] += 1
        return real_check(*a, **k)

    def count_dry(*a, **k):
        calls["dry_run"] += 1
        return real_dry(*a, **k)

    monkeypatch.setattr(compile_mod, "check_source", count_check)
    monkeypatch.setattr(pipeline, "dry_run", count_dry)
    cfg = cfg_for("method=roska", *FAST, "scale.samples=1", "eval.episodes=0")
    designer = ScriptedDesigner([[GOOD.format(w=1.0)], [GOOD.format(w=2.0)]])
    CoEvolution(cfg, tmp_path, designer=designer).run()
    _, rounds = _records(tmp_path)
    assert len(rounds[1]["candidates"][0]["search"]["trials"]) == 3
    assert calls == {"check": 2, "dry_run": 2}  # one per candidate, none in the jobs


def test_a_tampered_reward_fails_its_job_not_the_run(tmp_path):
    """A job verifies the hash of the code it was given; a changed file is a clear failure."""
    from roska.evolution.jobs import TrainJob, run_job
    from roska.records import RewardSpec

    cfg = cfg_for("method=eureka", *FAST, "scale.rounds=1", "scale.samples=1", "eval.episodes=0")
    designer = ScriptedDesigner([[GOOD.format(w=1.0)]])
    run = CoEvolution(cfg, tmp_path / "run", designer=designer)
    run.run()
    check = next((tmp_path / "run" / "rounds").rglob("*.check.json"))
    code = check.with_name(check.name.replace(".check.json", ".py"))
    code.write_text(code.read_text() + "\n# edited\n")
    job = TrainJob(key="j", task=cfg.task, ppo=cfg.ppo, num_envs=4, mujoco_threads=1,
                   reward=RewardSpec("code", "x", str(check)), seed=0, epochs=1,
                   out_dir=str(tmp_path / "j"), card=run.card)
    res = run_job(job)
    assert res.status == "failed" and "changed after it was checked" in res.reason


def test_baseline_is_a_one_job_schedule_that_resumes(tmp_path):
    cfg = cfg_for("method=human", "scale=smoke", "ppo.update_threads=1", "progress=false")
    whole = CoEvolution(cfg, tmp_path / "whole").run()
    assert whole.tts_epochs == whole.planned_tts_epochs == cfg.scale.epochs_eureka
    assert whole.batches == 1 and whole.candidates == 1 and whole.llm.calls == 0
    assert whole.eval_episodes == cfg.scale.eval_episodes == 8
    assert whole.eval_ci95[0] <= whole.eval_score <= whole.eval_ci95[1]
    ev = json.loads((tmp_path / "whole" / "best" / "eval.json").read_text())
    assert len(ev["episode_scores"]) == 8 and ev["score"] == pytest.approx(whole.eval_score)
    job = json.loads((tmp_path / "whole" / "jobs" / "b00_human" / "result.json").read_text())
    assert len(job["records"]) == cfg.scale.epochs_eureka
    with pytest.raises(KeyboardInterrupt):
        CoEvolution(cfg, tmp_path / "killed", executor=KilledAfter(0)).run()
    resumed = CoEvolution(cfg, tmp_path / "killed").run()
    assert _comparable(resumed) == _comparable(whole)
    _strict_json_files(tmp_path / "whole")


def test_roska_frozen_trains_r_best_again_and_asks_once(tmp_path):
    cfg = cfg_for("method=roska_frozen", *FAST)
    summary = CoEvolution(cfg, tmp_path).run()
    _, rounds = _records(tmp_path)
    assert summary.llm.calls == 1 and summary.tts_epochs == _tts(cfg)
    best0 = rounds[0]["winner"]
    for c in rounds[1]["candidates"]:
        assert c["reward"]["name"] == best0 and len(c["search"]["trials"]) == 3
    assert not (tmp_path / "rounds" / "b01").exists()


def test_eureka_and_roska_get_the_same_batch0_replies(tmp_path, roska_run):
    _, roska_dir, _ = roska_run
    cfg = cfg_for("method=eureka", *FAST, "scale.rounds=1")
    CoEvolution(cfg, tmp_path).run()
    ask = Path("rounds") / "b00" / "ask0"
    for name in ("request.json", "replies.json"):
        a = json.loads((tmp_path / ask / name).read_text())
        b = json.loads((roska_dir / ask / name).read_text())
        if name == "replies.json":
            a = [r["text"] for r in a]
            b = [r["text"] for r in b]
        assert a == b, name


def test_the_task_description_is_the_instruction_the_designer_receives(tmp_path):
    cfg = cfg_for("method=eureka", *FAST, "scale.rounds=1", "scale.samples=1", "eval.episodes=0",
                  "task.description='To make the ant walk backwards slowly'")
    designer = ScriptedDesigner([[GOOD.format(w=1.0)]])
    CoEvolution(cfg, tmp_path, designer=designer).run()
    req = json.loads((tmp_path / "rounds" / "b00" / "ask0" / "request.json").read_text())
    assert "To make the ant walk backwards slowly" in json.dumps(req["messages"])


def test_the_dry_run_sees_the_runs_task_kwargs(tmp_path):
    from roska.envs import make_task

    cfg = cfg_for("method=eureka", *FAST, "task.kwargs.frame_skip=2")
    run = CoEvolution(cfg, tmp_path, designer=ScriptedDesigner([]))
    want = make_task("ant", num_envs=1, frame_skip=2).dt
    assert want != make_task("ant", num_envs=1).dt
    assert run._dry_state()["dt"] == pytest.approx(want)
    assert run.card.kwargs["frame_skip"] == 2


def test_budget_expressions_and_rows():
    from roska.config import ConfigError, MethodConfig, ScaleConfig
    from roska.metrics import sequential_epochs

    s = ScaleConfig(epochs_eureka=150, epochs_init=25, epochs_best=125, epochs_best_first=0,
                    epochs_bo=10, epochs_post=15, rounds=5, samples=6)
    assert [s.budget(e) for e in ("none", "0", "7", "init", "best_first", "best*0.52")] == [
        0, 0, 7, 25, 125, 65]
    with pytest.raises(ConfigError, match="budget 'nope'"):
        s.budget("nope")
    row = MethodConfig(name="mine", first="init", search="fixed", search_epochs="bo",
                       post="post", extend_first="none", extend="best*0.2", samples=2, rounds=3)
    row.validate()
    # batch 0: 2 x 25; later: 2 x (1 x 10 + 15) + 25, twice
    assert planned_tts(row, s) == 50 + 2 * (50 + 25)
    assert sequential_epochs(row, s) == 25 + 2 * (10 + 15 + 25)
    with pytest.raises(ConfigError, match="method.revise"):
        MethodConfig(name="h", rewards="human", rounds=2).validate()
