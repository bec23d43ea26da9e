"""``python -m roska.report``: tables, HNS, curves, alpha plots and reward diffs from run dirs.

Most tests build small synthetic run directories by hand (numbers chosen so every cell is known);
one runs the report on a real smoke run of ``python -m roska.main``.
"""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from roska.records import (
    BatchRecord,
    BestEntry,
    BestRecord,
    CandidateRecord,
    CandidatesFile,
    EvalRecord,
    JobResult,
    LLMUsage,
    RewardSpec,
    RoundsFile,
    SearchRecord,
    Summary,
)
from roska.report import best_so_far_curve, build_report, find_runs, load_run
from roska.report.__main__ import main as report_main
from roska.report.tables import (
    fmt_diff,
    fmt_mean_ci,
    fmt_mean_std,
    fmt_p,
    holm,
    holm_verdict,
    mean_ci,
    mean_std,
    paired_differences,
    paired_t_p,
)

ROOT = Path(__file__).resolve().parents[1]
FPE = 512
OLD = "/somewhere/else/run"  # where the synthetic runs "were" when they wrote their paths


def _ramp(n, peak):
    return [peak * (i + 1) / n for i in range(n)]


def _records(scores, start=0):
    return [
        {"epoch": start + i, "frames": (start + i + 1) * FPE, "task_score": s,
         "episode_length": float("nan"), "reward": s, "terms": {"a": s}, "losses": {}, "lr": 3e-4,
         "collect_s": 0.01, "update_s": 0.01, "wall_s": 0.02}
        for i, s in enumerate(scores)
    ]


def _write(path, obj):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=1))


def _llm(calls):
    return LLMUsage(calls=calls, replies=5 if calls else 0, prompt_tokens=1000 if calls else 0,
                    completion_tokens=500 if calls else 0, cost_usd=0.0123 if calls else 0.0)


def _baseline(root, method, seed, mts, extra_records=()):
    """A baseline's run directory, as ``method=human|sparse`` writes it: one batch, one job."""
    d = root / f"ant_{method}_smoke_seed{seed}_0"
    d.mkdir(parents=True)
    recs = _records(_ramp(4, mts)) + list(extra_records)
    key = f"b00_{method}"
    spec = RewardSpec("builtin", method)
    JobResult(key=key, records=recs, state_path=f"{OLD}/jobs/{key}/state.pt", epochs=4,
              frames=4 * FPE).save(d / "jobs" / key / "result.json")
    cand = CandidateRecord(0, 0, method, "ok", reward=spec, score=mts, epochs=4, frames=4 * FPE,
                           job=key)
    RoundsFile(batches=[BatchRecord(0, 0, [cand], "new best", method, mts, None, method)]).save(
        d / "rounds.json")
    Summary(task="ant", method=method, scale="smoke", seed=seed, mts=mts, tts_epochs=4,
            tts_frames=4 * FPE, planned_tts_epochs=4, frames_per_epoch=FPE, batches=1,
            candidates=1, best_checkpoint=f"{OLD}/best/policy.pt",
            best_history=[BestEntry(0, mts, None, method)], llm=_llm(0), wall_s=1.5,
            ).save(d / "summary.json")
    return d


class _CoRun:
    """Writes a co-evolution run directory through roska.records, as the orchestrator does."""

    def __init__(self, root, method, seed):
        self.d = root / f"ant_{method}_smoke_seed{seed}_0"
        self.method, self.seed = method, seed
        self.rounds, self.history, self.best = [], [], None

    def code(self, b, k, weight):
        rel = f"rounds/b{b:02d}/ask0/reward_b{b:02d}_a0_k{k}.py"
        (self.d / rel).parent.mkdir(parents=True, exist_ok=True)
        (self.d / rel).write_text(
            "import torch\n\n\ndef compute_reward(x: torch.Tensor):\n"
            f"    w = {weight}\n    return w * x, {{'x': x}}\n"
        )
        return f"{OLD}/{rel}"

    def job(self, key, records, epochs, search=None, status="ok"):
        JobResult(key=key, status=status, records=records,
                  search=None if search is None else SearchRecord.from_json(search),
                  state_path=f"{OLD}/jobs/{key}/state.pt", epochs=epochs,
                  frames=epochs * FPE).save(self.d / "jobs" / key / "result.json")

    def batch(self, b, cands, winner_ext=None):
        """``cands``: (k, weight, records, epochs, search) or (k, weight, error) for failures."""
        entries = []
        for c in cands:
            name = f"reward_b{b:02d}_a0_k{c[0]}"
            if len(c) == 3:
                k, weight, err = c
                entries.append(CandidateRecord(b, k, name, "compile_error", error=err,
                                               code_path=self.code(b, k, weight)))
                continue
            k, weight, recs, epochs, search = c
            key = f"b{b:02d}_{name}"
            self.job(key, recs, epochs, search)
            entries.append(CandidateRecord(
                b, k, name, "ok", reward=RewardSpec("code", name, None),
                code_path=self.code(b, k, weight), score=max(r["task_score"] for r in recs),
                epochs=epochs, frames=epochs * FPE,
                search=None if search is None else SearchRecord.from_json(search), job=key))
        ok = [e for e in entries if e.status == "ok"]
        win = max(ok, key=lambda e: e.score)
        score = win.score
        if winner_ext is not None:
            self.job(f"b{b:02d}_winner", winner_ext, len(winner_ext))
            score = max(score, max(r["task_score"] for r in winner_ext))
        before = self.best
        new = before is None or score > before
        if new:
            self.best = score
            self.best_code = win.code_path
            self.best_name = win.name
        self.rounds.append(BatchRecord(
            b, 0, entries, "new best" if new else "no improvement: dynamic population asks again",
            win.name, score, before, self.best_name))
        self.history.append(BestEntry(b, self.best, self.best_code, self.best_name))

    def finish(self, tts, eval_score=float("nan"), sequential=0):
        cands = [c for e in self.rounds for c in e.candidates]
        RoundsFile(batches=self.rounds).save(self.d / "rounds.json")
        CandidatesFile(candidates=cands).save(self.d / "candidates.json")
        Summary(
            task="ant", method=self.method, scale="smoke", seed=self.seed, mts=self.best,
            tts_epochs=tts, tts_frames=tts * FPE, planned_tts_epochs=tts, frames_per_epoch=FPE,
            batches=len(self.rounds), candidates=len(cands),
            failed_candidates=sum(c.status != "ok" for c in cands),
            best_batch=self.rounds[-1].batch, best_reward=f"{OLD}/best/reward.py",
            best_checkpoint=f"{OLD}/best/policy.pt", best_history=self.history, llm=_llm(2),
            eval_score=eval_score, eval_ci95=[eval_score - 0.1, eval_score + 0.1],
            eval_episodes=64, sequential_epochs=sequential, wall_s=12.0,
        ).save(self.d / "summary.json")
        return self.d


def _eureka(root, seed, mts):
    """2 batches x 2 candidates x 25 epochs = TTS 100; the best reaches ``mts`` in batch 1."""
    run = _CoRun(root, "eureka", seed)
    run.batch(0, [(0, 1.0, _records(_ramp(25, mts / 4)), 25, None),
                  (1, 1.5, _records(_ramp(25, mts / 2)), 25, None)])
    run.batch(1, [(0, 2.0, _records(_ramp(25, mts)), 25, None),
                  (1, 2.5, _records(_ramp(25, mts / 3)), 25, None)])
    return run.finish(100, eval_score=mts - 0.5, sequential=25)


def _search(best_score, gp):
    """3 trials of 5 epochs (alpha 0 and 1 initial, 0.6 chosen); best alpha 0.6."""
    kinds = ("initial", "initial", "acquisition") if gp else ("uniform",) * 3
    trials = [
        {"alpha": a, "score": s, "epochs": 5, "frames": 5 * FPE, "index": i, "kind": kind,
         "acq_value": -3.0 if kind == "acquisition" else None}
        for i, (a, s, kind) in enumerate(zip((0.0, 1.0, 0.6), (1.0, 2.0, best_score), kinds, strict=True))
    ]
    grid = [i / 10 for i in range(11)]
    posterior = {"alpha": grid, "mean": [1.0 + 2.0 * a for a in grid], "std": [0.2] * 11,
                 "noise_std": 0.1} if gp else None
    return {"best_alpha": 0.6, "best_score": best_score, "total_epochs": 15,
            "total_frames": 15 * FPE, "trials": trials, "posterior": posterior,
            "overhead_s": [0.1] if gp else []}


def _roska(root, seed, gp=True):
    """TTS 89 = batch 0 (2 x 10 + winner 9) + batch 1 (2 x (15 search + 5 post) + winner 20)."""
    run = _CoRun(root, "roska", seed)
    run.batch(0, [(0, 1.0, _records(_ramp(10, 1.0)), 10, None),
                  (1, 1.5, _records(_ramp(10, 2.0)), 10, None)],
              winner_ext=_records(_ramp(9, 3.0), start=10))
    run.batch(1, [(0, 2.0, _records(_ramp(5, 3.5) + _ramp(5, 4.0)), 20, _search(3.5, gp)),
                  (1, 2.5, _records(_ramp(5, 3.0) + _ramp(5, 3.2)), 20, _search(3.0, gp)),
                  (2, 3.0, "SyntaxError: invalid syntax | here\n  line 3")],
              winner_ext=_records(_ramp(20, 5.0), start=10))
    return run.finish(89, eval_score=4.0, sequential=69)


@pytest.fixture
def sweep(tmp_path):
    root = tmp_path / "multirun" / "2026-01-01_00-00-00"
    for seed, m in enumerate((1.0, 3.0)):
        _baseline(root, "human", seed, m)
    for seed in (0, 1):
        _baseline(root, "sparse", seed, 0.0)
    _eureka(root, 0, 2.0)
    _eureka(root, 1, 4.0)
    _roska(root, 0, gp=True)
    _roska(root, 1, gp=False)
    killed = root / "ant_roska_smoke_seed2_0"
    (killed / ".hydra").mkdir(parents=True)
    (killed / "config.yaml").write_text("seed: 2\n")
    return root


def _is_png(path):
    data = path.read_bytes()
    return len(data) > 2000 and data[:8] == b"\x89PNG\r\n\x1a\n"


def test_mean_and_sample_std():
    assert fmt_mean_std(*mean_std([1.0, 3.0])) == "2.00 ± 1.41 (n=2)"
    assert fmt_mean_std(*mean_std([0.25])) == "0.25 (n=1)"
    assert fmt_mean_std(*mean_std([float("nan")])) == "—"
    assert fmt_mean_std(*mean_std([0.0007, 0.0021]), show_n=False) == "0.0014 ± 0.0010"


def test_t_intervals_and_paired_differences_by_hand():
    # mean 2, std 1, t(0.975, df=2) = 4.3027: half-width 4.3027 / sqrt(3) = 2.484
    assert fmt_mean_ci(*mean_ci([1.0, 2.0, 3.0])) == "2.00 ± 2.48 (n=3)"
    # n = 2: t(0.975, 1) = 12.706, std sqrt(2): half-width 12.706
    assert fmt_mean_ci(*mean_ci([1.0, 3.0])) == "2.00 ± 12.71 (n=2, anecdotal)"
    assert fmt_mean_ci(*mean_ci([0.25])) == "0.25 (n=1, anecdotal)"
    assert fmt_mean_ci(*mean_ci([])) == "—"
    # paired by seed: only seeds both have, finite
    a = {0: 5.0, 1: 5.0, 2: 1.0, 3: float("nan")}
    b = {0: 2.0, 1: 4.0, 3: 1.0, 4: 0.0}
    assert paired_differences(a, b) == [3.0, 1.0]


def test_report_tables_hns_diffs_and_plots(sweep, tmp_path):
    out = tmp_path / "rep"
    md_path = build_report([sweep], out)
    assert md_path == out / "report.md"
    md = md_path.read_text()
    # Table 1: mean ± sample std (ddof=1) over seeds
    # Table 1: mean ± 95% t-interval over seeds (2 seeds: t = 12.706, marked anecdotal)
    mts = md[md.index("### MTS, scale=smoke"):md.index("### held-out evaluation")]
    assert "| human | 2.00 ± 12.71 (n=2, anecdotal) |" in mts
    assert "| sparse | 0.00 ± 0.00 (n=2, anecdotal) |" in mts
    assert "| eureka | 3.00 ± 12.71 (n=2, anecdotal) |" in mts
    assert "| roska | 5.00 ± 0.00 (n=2, anecdotal) |" in mts
    ev = md[md.index("### held-out evaluation, scale=smoke"):md.index("## Paired")]
    assert "| eureka | 2.50 ± 12.71 (n=2, anecdotal) |" in ev and "| human | — |" in ev
    # the final window: the last ceil(10 %) epochs of the best batch's winner and its
    # extension; eureka: ramp(25, m)'s last 3 = m (23 + 24 + 25) / 75 = 0.96 m for m = 2, 4;
    # roska: batch 1's winner (10 epochs) + its 20-epoch ramp to 5: the last 3 of 30 epochs,
    # 5 (18 + 19 + 20) / 60 = 4.75; human: the last 1 of 4 epochs, its MTS
    fw = md[md.index("### final window, scale=smoke"):md.index("### held-out evaluation")]
    assert "| eureka | 2.88 ± 12.20 (n=2, anecdotal) |" in fw  # std 0.96 sqrt(2), t 12.706
    assert "| roska | 4.75 ± 0.00 (n=2, anecdotal) |" in fw
    assert "| human | 2.00 ± 12.71 (n=2, anecdotal) |" in fw
    # paired by seed: roska - eureka = (5 - 2, 5 - 4) in MTS, (4 - 1.5, 4 - 3.5) in evaluation;
    # df = 1 (Cauchy): p = 1 - 2 atan(|t|) / pi; MTS t = 2 / 1: p = 0.295; evaluation t = 1.5:
    # p = 0.374. The MTS family (human, sparse, roska − eureka): p = 0 (differences -1, -1),
    # 0.205 (t = 3), 0.295 -> Holm 0, 2 x 0.205 = 0.410, max(0.410, 0.295) = 0.410; the
    # evaluation family is roska's alone (no other row evaluated): Holm = p
    assert ("| ant | roska − eureka | +2.00 ± 12.71 (n=2, anecdotal) | 0.295 | 0.410 | "
            "no difference resolved | +1.50 ± 12.71 (n=2, anecdotal) | 0.374 | 0.374 | "
            "no difference resolved |") in md
    assert "| ant | sparse − eureka | -3.00 ± 12.71 (n=2, anecdotal) | 0.205 | 0.410 |" in md
    assert "over this table's 3 comparisons" in md
    # Table 3: TTS ratio to Eureka's mean TTS, sequential epochs, MTS and evaluation
    assert "| ant | roska | 2 | 89 | 45,568 | 0.89 | 69 | 5.00 ± 0.00 | 4.00 ± 0.00 |" in md
    assert "| ant | eureka | 2 | 100 | 51,200 | 1.00 | 25 | 3.00 ± 12.71 | 2.50 ± 12.71 |" in md
    # HNS: human − sparse is 1 and 3 on the two seeds, 2.00 ± 12.71, an interval holding 0
    hns = md[md.index("## HNS"):md.index("## Best score")]
    assert "| roska | undefined |" in hns and "| human | undefined |" in hns
    assert ("ant (scale=smoke): HNS undefined: human − sparse MTS, paired by seed, is +2.00 ± "
            "12.71 (n=2, anecdotal), an interval that includes 0") in hns
    assert not (out / "hns.png").exists()
    # reward diff between the two best rewards (found in the moved run dir)
    assert "```diff" in md and "-    w = 1.5" in md and "+    w = 2.0" in md
    # the outcome table names the failed candidate with the first line of its error
    assert "reward_b01_a0_k2 (compile_error: SyntaxError: invalid syntax \\| here)" in md
    # header: runs, LLM usage, the killed run skipped with a note, consistent runs have no notes
    assert "ant_roska_smoke_s1" in md and "1,000 + 500" in md and "$0.0123" in md
    assert "ant_roska_smoke_seed2_0`: no `summary.json`" in md
    assert "Notes on the records" not in md
    for name in ("curves_ant.png", "alpha_ant_roska_smoke_s0_b01.png",
                 "alpha_ant_roska_smoke_s1_b01.png"):
        assert _is_png(out / name), name
        assert f"]({name})" in md
    assert not list(out.glob("alpha_*eureka*"))


def _fixed_alpha_run(root):
    """A roska_fixed run: batch 0 from scratch, batch 1 one trial at alpha 1."""
    run = _CoRun(root, "roska_fixed", 0)
    run.batch(0, [(0, 1.0, _records(_ramp(10, 1.0)), 10, None)])
    one = _search(2.5, gp=False)
    one["trials"] = [dict(one["trials"][0], alpha=1.0, score=2.5, kind="fixed")]
    one.update(best_alpha=1.0, total_epochs=5, total_frames=5 * FPE)
    run.batch(1, [(0, 2.0, _records(_ramp(10, 2.5)), 10, one)])
    run.finish(20, eval_score=2.0, sequential=20)
    return run


def test_a_fixed_ratio_has_its_search_table_and_no_plot(tmp_path):
    """One alpha per candidate is nothing to plot (48 single points at scale=cpu)."""
    root = tmp_path / "runs"
    _fixed_alpha_run(root)
    out = tmp_path / "rep"
    md = build_report([root], out).read_text()
    alpha = md[md.index("## Fusion-ratio searches"):md.index("## Reward evolution")]
    assert "### ant_roska_fixed_smoke_s0, batch 1" in alpha
    assert "| reward_b01_a0_k0 | ok | 1 | fixed | 1.000 | 2.50 | no | 5 |" in alpha
    assert "![alpha trials]" not in alpha
    assert not list(out.glob("alpha_*.png"))


def test_curve_follows_jobs_in_execution_order(sweep):
    runs, _ = find_runs([sweep])
    roska = next(r for r in runs if r.label == "ant_roska_smoke_s0")
    c = best_so_far_curve(roska)
    assert c.total_epochs == 89 and c.batch_ends == [29, 89]
    assert c.x == sorted(c.x) and c.y == sorted(c.y)
    assert c.y[-1] == pytest.approx(5.0) and c.x[-1] == 89
    # non-best trials: their score at their last epoch (29 + 5, 29 + 10); best trial per epoch
    assert c.value_at(34) == pytest.approx(3.0) and c.value_at(44) == pytest.approx(3.5)
    eureka = next(r for r in runs if r.label == "ant_eureka_smoke_s1")
    e = best_so_far_curve(eureka)
    assert e.total_epochs == 100 and e.batch_ends == [50, 100] and e.y[-1] == pytest.approx(4.0)


def test_inconsistent_and_partial_runs_are_reported_not_fatal(tmp_path):
    root = tmp_path / "runs"
    bad = _roska(root, 0)
    s = json.loads((bad / "summary.json").read_text())
    s["tts_epochs"] = 90
    (bad / "summary.json").write_text(json.dumps(s))
    (bad / "jobs" / "b00_winner" / "result.json").unlink()  # a lost job result
    (bad / "rounds" / "b01" / "ask0" / "reward_b01_a0_k0.py").unlink()  # a lost best reward
    norounds = _eureka(root / "x", 0, 1.0)
    (norounds / "rounds.json").unlink()
    _baseline(root, "human", 0, 1.0, extra_records=_records([0.5]))  # 5 records, 4 epochs
    other = _roska(root, 1)
    for d, evals in ((bad, 12), (other, 3)):
        (d / "config.yaml").write_text(f"seed: 0\nmethod:\n  name: roska\n  bo_evaluations: {evals}\n")
    twin = _baseline(root / "y", "human", 0, 3.0)  # the same seed twice in one group
    run = load_run(bad)
    assert any("tts_epochs" in n for n in run.notes)
    md = build_report([root], tmp_path / "rep").read_text()
    assert "Notes on the records" in md
    assert "`rounds.json` missing" in md and "5 records for 4 epochs" in md
    assert "not found" in md and "no diff, a file is missing" in md
    assert "ant (scale=smoke): not computed, no sparse runs" in md
    assert "`method.bo_evaluations` differs: 12 vs 3" in md
    # the same seed twice is one sample: the second run is skipped, named, and n counts seeds
    assert f"`{twin}`: another run of ant human smoke seed 0" in md
    runs, _ = find_runs([root])
    assert [r.seed for r in runs if r.method == "human"] == [0]
    assert (tmp_path / "rep" / "curves_ant.png").exists()


def test_hns_undefined_when_human_equals_sparse(tmp_path):
    _baseline(tmp_path / "r", "human", 0, 1.0)
    _baseline(tmp_path / "r", "sparse", 0, 1.0)
    md = build_report([tmp_path / "r"], tmp_path / "rep").read_text()
    assert "ant (scale=smoke): HNS undefined: |MTS_human - MTS_sparse| = 0.0" in md
    assert not (tmp_path / "rep" / "hns.png").exists()
    # no co-evolution runs: no searches or diffs; the baselines' own curves (Fig. 5) remain
    assert "## Fusion-ratio searches" not in md and "## Reward evolution" not in md
    assert "## Best score" in md and _is_png(tmp_path / "rep" / "curves_ant.png")


def test_cli_prints_the_path_and_fails_without_runs(sweep, tmp_path, capsys):
    assert report_main([str(sweep), "--out", str(tmp_path / "o")]) == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "o" / "report.md")
    empty = tmp_path / "empty"
    empty.mkdir()
    old = tmp_path / "o" / "report.md"
    before = old.read_text()
    assert report_main([str(empty), "--out", str(tmp_path / "o")]) == 1
    assert old.read_text() == before  # nothing written: the earlier report is kept
    assert "no finished runs found: nothing written" in capsys.readouterr().err


@pytest.mark.e2e
def test_report_on_a_real_smoke_run(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    run_dir = tmp_path / "run"
    p = subprocess.run(
        [sys.executable, "-m", "roska.main", "task=ant", "method=roska", "scale=smoke",
         "method.initial_points=[0.0,1.0]", "method.bo_evaluations=3", "progress=false",
         f"hydra.run.dir={run_dir}"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    q = subprocess.run(
        [sys.executable, "-m", "roska.report", str(tmp_path), "--out", str(tmp_path / "rep")],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=120,
    )
    assert q.returncode == 0, q.stderr[-3000:]
    md_path = Path(q.stdout.strip())
    assert md_path == tmp_path / "rep" / "report.md"
    md = md_path.read_text()
    summary = json.loads((run_dir / "summary.json").read_text())
    assert f"| {summary['mts']:.2f} (n=1, anecdotal) |" in md
    for section in ("## MTS and held-out evaluation (Table 1)", "## TTS (Table 3)", "## HNS", "## Best score",
                    "## Fusion-ratio searches", "## Reward evolution"):
        assert section in md
    assert _is_png(tmp_path / "rep" / "curves_ant.png")
    assert _is_png(tmp_path / "rep" / "alpha_ant_roska_smoke_s0_b01.png")
    run = load_run(run_dir)
    assert best_so_far_curve(run).total_epochs == summary["tts_epochs"]
    assert math.isclose(max(best_so_far_curve(run).y), summary["mts"])
    assert "Notes on the records" not in md, md[md.index("Notes"):][:2000]


def test_hns_when_the_human_reward_is_below_the_sparse_one(tmp_path):
    _baseline(tmp_path / "r", "human", 0, 0.5)
    _baseline(tmp_path / "r", "sparse", 0, 1.0)
    md = build_report([tmp_path / "r"], tmp_path / "rep").read_text()
    hns = md[md.index("## HNS"):]
    # (0.5 - 1.0) / |0.5 - 1.0| = -1: the text must not call it the human level of +1
    assert "| human | -1.00 |" in hns
    assert "human reward's MTS (0.50) is below the sparse reward's (1.00): human reads −1" in hns


def test_a_run_with_a_video_gets_a_gif_strip_in_the_report(tmp_path):
    imageio = pytest.importorskip("imageio.v2")
    pytest.importorskip("imageio_ffmpeg")
    import types

    import numpy as np

    from roska.report.build import section_videos

    run = tmp_path / "run"
    (run / "best").mkdir(parents=True)
    frames = [np.full((48, 64, 3), i * 8, dtype=np.uint8) for i in range(30)]
    imageio.mimsave(run / "play.mp4", frames, fps=10)
    out = tmp_path / "report"
    out.mkdir()
    lines = section_videos([types.SimpleNamespace(path=run, label="ant_roska_s0")], out)
    assert "![ant_roska_s0: best policy (play.mp4)](policy_ant_roska_s0.gif)" in lines
    gif = imageio.mimread(out / "policy_ant_roska_s0.gif")
    assert 2 <= len(gif) <= 24
    # a run without a video adds nothing
    assert section_videos([types.SimpleNamespace(path=tmp_path, label="x")], out) == []


# -- the README's results section (results/cpu layout) ----------------------------------------
def _cpu_run(cpu, method, seed, mts, eval_score=float("nan"), *, task="ant", label="",
             alpha=None, tts=8, sequential=8, wall_s=180.0, co=False):
    """A run directory as the CPU study commits it: config, summary, rounds, candidates,
    ``best/best.json``, ``best/eval.json``, the best reward's code, the job's ``result.json``
    (one job of ``tts`` epochs reaching ``mts``); no checkpoints, no logs."""
    name = method if alpha is None else f"{method}{alpha:g}"
    d = cpu / f"{task}_{name}_seed{seed}"
    key = f"b00_{method}"
    if co:
        code = "rounds/b00/ask0/reward_b00_a0_k0.py"
        (d / code).parent.mkdir(parents=True)
        (d / code).write_text("def compute_reward(x):\n    return x, {}\n")
        spec, rname = RewardSpec("code", "reward_b00_a0_k0"), "reward_b00_a0_k0"
    else:
        code, spec, rname = None, RewardSpec("builtin", method), method
    JobResult(key=key, records=_records(_ramp(tts, mts)), state_path=f"jobs/{key}/state.pt",
              epochs=tts, frames=tts * FPE).save(d / "jobs" / key / "result.json")
    cand = CandidateRecord(0, 0, rname, "ok", reward=spec, code_path=code, score=mts,
                           epochs=tts, frames=tts * FPE, job=key)
    RoundsFile(batches=[BatchRecord(0, 0, [cand], "new best", rname, mts, None, rname)]).save(
        d / "rounds.json")
    CandidatesFile(candidates=[cand]).save(d / "candidates.json")
    BestRecord(score=mts, batch=0, reward=spec, code_path=code).save(d / "best" / "best.json")
    EvalRecord(episodes=64, score=eval_score).save(d / "best" / "eval.json")
    search = "fixed" if alpha is not None else "scbo"
    (d / "config.yaml").write_text(
        f"seed: {seed}\ntask:\n  name: {task}\nmethod:\n  name: {method}\n  search: {search}\n"
        f"  alpha: {0.5 if alpha is None else alpha}\n")
    Summary(task=task, method=method, scale="smoke", seed=seed, label=label, mts=mts,
            tts_epochs=tts, tts_frames=tts * FPE, planned_tts_epochs=tts,
            sequential_epochs=sequential, frames_per_epoch=FPE, batches=1, candidates=1,
            best_reward=code, best_checkpoint="best/policy.pt",
            best_history=[BestEntry(0, mts, code, rname)], llm=_llm(2 if co else 0),
            eval_score=eval_score, eval_episodes=64, wall_s=wall_s).save(d / "summary.json")
    return d


README = "# project\n\nintro text\n\n<!-- roska.report results: begin -->\nstale\n" \
         "<!-- roska.report results: end -->\n\n## After\n\ntail text\n"


@pytest.fixture
def cpu(tmp_path):
    """``<project>/results/cpu`` with numbers chosen so every compared cell is known."""
    cpu = tmp_path / "proj" / "results" / "cpu"
    for seed in (0, 1, 2):
        # roska: MTS 1, 2, 3 (mean 2, t-interval half-width 4.303 / sqrt(3) = 2.48)
        _cpu_run(cpu, "roska", seed, 1.0 + seed, 1.0 + seed, tts=40, sequential=20,
                 wall_s=1800.0, co=True)
        # eureka: MTS 0.5 below roska's on every seed; evaluation differences -1, +1, 0
        _cpu_run(cpu, "eureka", seed, 0.5 + seed, (2.0, 1.0, 3.0)[seed], tts=40, sequential=10,
                 wall_s=1800.0, co=True)
        # roska_frozen: the same MTS as roska on every seed, no evaluation
        _cpu_run(cpu, "roska_frozen", seed, 1.0 + seed, tts=40, sequential=20, co=True)
        _cpu_run(cpu, "sparse_seq", seed, 0.1 * (seed + 1), 0.0, tts=2, sequential=2,
                 label="sparse_seq(epochs=sequential)")
    for seed, alpha in ((0, 0.0), (1, 0.0), (0, 1.0), (1, 1.0)):
        _cpu_run(cpu, "roska_fixed", seed, 1.0 + alpha + seed, tts=40, sequential=20, co=True,
                 alpha=alpha, label=f"roska_fixed(alpha={alpha:g})")
    # an older summary without a label: its alpha comes from config.yaml
    _cpu_run(cpu, "roska_fixed", 0, 0.25, alpha=0.5, tts=40, co=True)
    _cpu_run(cpu, "sparse", 0, 0.0)
    _cpu_run(cpu, "human", 0, 1.0)
    _cpu_run(cpu, "roska", 0, 2.0, task="humanoid", wall_s=1800.0, co=True)
    _cpu_run(cpu, "eureka", 0, 1.0, task="humanoid", wall_s=1800.0, co=True)
    return cpu


def test_holm_adjustment_against_a_worked_example():
    # m = 4, sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04;
    # the running maximum: 0.02, 0.03, 0.06, 0.06; back in the input's order
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    # capped at 1; a missing test (NaN) is not counted in m: m = 2 here
    assert holm([0.6, 0.7]) == [1.0, 1.0]
    adjusted = holm([0.02, float("nan"), 0.04])
    assert adjusted[0] == pytest.approx(0.04) and math.isnan(adjusted[1])
    assert adjusted[2] == pytest.approx(0.04)
    assert holm([]) == [] and holm([0.03]) == [0.03]


def test_paired_t_test_p_values_by_hand():
    # df = 1 (Cauchy): p = 1 - 2 atan(|t|) / pi; differences 3, 1: t = 2 / (sqrt(2) / sqrt(2))
    assert paired_t_p([3.0, 1.0]) == pytest.approx(1 - 2 * math.atan(2.0) / math.pi)
    # df = 2: p = 1 - |t| / sqrt(t^2 + 2); differences 0.5, 0.5, 3: t = 1.3333 / 0.8333 = 1.6
    assert paired_t_p([0.5, 0.5, 3.0]) == pytest.approx(1 - 1.6 / math.sqrt(1.6**2 + 2))
    assert fmt_p(paired_t_p([0.5, 0.5, 3.0])) == "0.251"
    # p < 0.05 exactly where the 95% interval excludes 0 (same t, same df)
    for diffs in ([0.9, 1.8, 2.7], [0.5, 0.6, 0.4], [-1.0, 1.0, 0.0]):
        mean, half, _ = mean_ci(diffs)
        assert (paired_t_p(diffs) < 0.05) == (abs(mean) > half)
    assert paired_t_p([0.5, 0.5]) == 0.0 and paired_t_p([0.0, 0.0]) == 1.0  # no spread
    assert math.isnan(paired_t_p([2.0])) and fmt_p(float("nan")) == "—"
    assert fmt_p(0.0001) == "< 0.001"


def test_verdicts_follow_the_holm_adjusted_p_and_differences_are_signed():
    from roska.report.tables import Paired

    assert holm_verdict(Paired(0.5, 0.1, 3, 0.001), 0.004) == "ROSKA higher"
    assert holm_verdict(Paired(-1.0, 0.2, 3, 0.001), 0.01, "roska_frozen") == "roska_frozen lower"
    # unadjusted p 0.02 (the interval excludes 0), adjusted 0.3: nothing resolved
    assert holm_verdict(Paired(0.32, 0.2, 3, 0.02), 0.3) == "no difference resolved"
    assert holm_verdict(Paired(2.0, math.nan, 1, math.nan), math.nan) == "one seed, no test"
    assert holm_verdict(Paired(math.nan, math.nan, 0, math.nan), math.nan) == "no paired seeds"
    assert fmt_diff(-1e-17, 0.66, 3) == "0.00 ± 0.66 (n=3)"  # a rounding error has no sign
    assert fmt_diff(*mean_ci([0.5, 0.5, 0.5])) == "+0.50 ± 0.00 (n=3)"
    assert fmt_diff(*mean_ci([-1.0, 1.0, 0.0])) == "0.00 ± 2.48 (n=3)"
    assert fmt_diff(*mean_ci([-0.25])) == "-0.25 (n=1, anecdotal)"


def test_results_section_numbers_tables_and_figures(cpu, tmp_path):
    out = tmp_path / "rep"
    md = build_report([cpu], out).read_text()
    res = (out / "results.md").read_text()
    # Table 1: tasks as columns (MTS, evaluation), every method a row, mean ± 95% t-CI (n)
    t1 = res[res.index("#### Table 1"):res.index("#### Paired")]
    # the final window: ant roska ramps 40 epochs to m = 1, 2, 3: its last 4 epochs,
    # m (37 + 38 + 39 + 40) / 160 = 0.9625 m, mean 1.925, half-width 0.9625 x 2.48; a ramp of
    # 8 or 2 epochs: its last epoch (ceil(0.8) = ceil(0.2) = 1), the MTS
    assert ("| method | ant MTS | ant final window | ant held-out evaluation | humanoid MTS | "
            "humanoid final window | ") in t1
    assert ("| roska | 2.00 ± 2.48 (n=3) | 1.93 ± 2.39 (n=3) | 2.00 ± 2.48 (n=3) | "
            "2.00 (n=1, anecdotal) | 2.00 (n=1, anecdotal) | —") in t1
    assert ("| sparse_seq(epochs=sequential) | 0.20 ± 0.25 (n=3) | 0.20 ± 0.25 (n=3) | "
            "0.00 ± 0.00 (n=3) | — |") in t1
    # paired: roska − eureka MTS +0.5 on every seed (no spread: p = 0), evaluation -1, +1, 0
    # (p = 1). The MTS column's family: p = 0 (roska − eureka, − roska_fixed(alpha=1),
    # roska_frozen − eureka), 0.074 (− sparse_seq: 0.9, 1.8, 2.7, t = 2 sqrt(3), df 2:
    # 1 - sqrt(12 / 14)), 1, 1 (no differences): m = 6, Holm 0, 0, 0, 3 x 0.074 = 0.223, 1, 1;
    # the evaluation column's: 1 and 0.074 (− sparse_seq: 1, 2, 3): 2 x 0.074 = 0.148, 1
    assert ("| ant | roska − eureka | +0.50 ± 0.00 (n=3) | < 0.001 | < 0.001 | ROSKA higher "
            "| 0.00 ± 2.48 (n=3) | 1.000 | 1.000 | no difference resolved |") in res
    assert ("| ant | roska − roska_frozen | 0.00 ± 0.00 (n=3) | 1.000 | 1.000 | no difference "
            "resolved | — | — | — | no paired seeds |") in res
    # every fixed ratio, by its alpha (roska 1, 2 on seeds 0, 1; alpha 0: 1, 2; alpha 1: 2, 3),
    # before the matched baselines
    assert ("| ant | roska − roska_fixed(alpha=0) | 0.00 ± 0.00 (n=2, anecdotal) | 1.000 | "
            "1.000 | no difference resolved | — | — | — | no paired seeds |") in res
    assert ("| ant | roska − roska_fixed(alpha=1) | -1.00 ± 0.00 (n=2, anecdotal) | < 0.001 | "
            "< 0.001 | ROSKA lower |") in res
    assert ("| ant | roska − roska_fixed(alpha=0.5) | +0.75 (n=1, anecdotal) | — | — | one "
            "seed, no test") in res
    order = [r.split(" | ")[1] for r in res.splitlines() if r.startswith("| ant | roska −")]
    assert order == ["roska − eureka", "roska − roska_frozen", "roska − roska_fixed(alpha=0)",
                     "roska − roska_fixed(alpha=0.5)", "roska − roska_fixed(alpha=1)",
                     "roska − sparse_seq(epochs=sequential)"]
    assert ("| ant | roska − sparse_seq(epochs=sequential) | +1.80 ± 2.24 (n=3) | 0.074 | "
            "0.223 | no difference resolved | +2.00 ± 2.48 (n=3) | 0.074 | 0.148 | no "
            "difference resolved |") in res
    assert ("| humanoid | roska − eureka | +1.00 (n=1, anecdotal) | — | — | one seed, "
            "no test |") in res
    # the control against Eureka: roska_frozen's MTS is roska's, 0.5 above Eureka's each seed
    assert ("| ant | roska_frozen − eureka | +0.50 ± 0.00 (n=3) | < 0.001 | < 0.001 | "
            "roska_frozen higher | — | — | — | no paired seeds |") in res
    assert "humanoid | roska_frozen − eureka" not in res  # no roska_frozen run there
    # the families and the primary endpoint are named
    assert "Holm's step-down over this table's 8 comparisons, each score column" in res
    assert "The **primary endpoint** is the held-out test of the kept policy" in res
    # findings, in words, with their numbers (no-difference outcomes included)
    assert ("- ant: ROSKA − Eureka MTS +0.50 ± 0.00 (n=3), p (Holm) < 0.001: ROSKA higher; "
            "held-out evaluation 0.00 ± 2.48 (n=3), p (Holm) 1.000: no difference "
            "resolved.") in res
    assert ("- ant: ROSKA − roska_frozen MTS 0.00 ± 0.00 (n=3), p (Holm) 1.000: no difference "
            "resolved; held-out evaluation: no paired seeds.") in res
    # Table 2: fixed alphas are separate rows (the unlabelled one by its config), then SC-BO
    t2 = res[res.index("#### Table 2"):res.index("#### HNS")]
    rows = [line.split(" | ")[0] for line in t2.splitlines() if line.startswith("| roska")]
    assert rows == ["| roska_fixed(alpha=0)", "| roska_fixed(alpha=0.5)", "| roska_fixed(alpha=1)",
                    "| roska (SC-BO)"]
    assert "| roska_fixed(alpha=0) | 1.50 ± 6.35 (n=2, anecdotal) |" in t2
    assert "| roska_fixed(alpha=1) | 2.50 ± 6.35 (n=2, anecdotal) |" in t2
    assert "Table 3" not in res  # no roska_tts* runs
    assert "| roska | 2.00 |" in res[res.index("#### HNS"):]  # (2 - 0) / |1 - 0|
    # cost: mean wall time per run and hours in all
    assert "- roska: 4 runs, 30.0 min per run on average, 2.00 h in all" in res
    assert "- sparse: 1 run, 3.0 min per run on average, 0.05 h in all" in res
    assert "- all 21 runs: 4.65 h" in res  # 4 x 2 x 1800 s + 13 x 180 s
    # figures: Fig. 5 (baselines included) and the matched-budget plots, linked from both files
    for name in ("curves_ant.png", "curves_humanoid.png", "budget_ant_smoke.png",
                 "budget_humanoid_smoke.png"):
        assert _is_png(out / name), name
        assert f"]({name})" in res and f"]({name})" in md
    curves = md[md.index("## Best score"):md.index("## Fusion-ratio")]
    assert "| ant_sparse_seq-epochs-sequential_smoke_s0 | sparse_seq(epochs=sequential) |" in curves
    # the committed layout (no state.pt, no logs) reads without notes; no paths, no dates
    assert "Notes on the records" not in md and "state.pt" not in md
    assert str(tmp_path) not in res and "202" not in res


def test_diverged_copy_steps_are_summed_per_run_and_in_the_readme(tmp_path):
    from roska.report.readme import results_section
    from roska.report.tables import group_runs

    cpu = tmp_path / "cpu"
    _cpu_run(cpu, "sparse", 0, 1.0)  # made before epochs counted divergences
    for seed, counts in ((1, [0, 0, 0, 0]), (2, [0, 3, 0, 2])):
        d = _cpu_run(cpu, "sparse", seed, 1.0, tts=4)
        path = d / "jobs" / "b00_sparse" / "result.json"
        job = JobResult.load(path)
        for rec, c in zip(job.records, counts, strict=True):
            rec["unstable"] = c
        job.save(path)
    runs, _ = find_runs([cpu])
    by_seed = {r.seed: r for r in runs}
    assert [by_seed[s].unstable_steps for s in (0, 1, 2)] == [None, 0, 5]
    res = "\n".join(results_section(runs, group_runs(runs)))
    assert ("(reset and scored 0): 5 copy-steps in the recorded epochs of the 2 runs that count "
            "them; most in one run: 5 (ant / sparse / seed 2).") in res


def test_cost_counts_every_process_of_a_resumed_run_and_marks_lower_bounds(tmp_path):
    from roska.report.readme import results_section
    from roska.report.tables import group_runs

    cpu = tmp_path / "cpu"
    cases = {0: (600.0, 1500.0, 2),             # resumed with the clock: 1 500 s in all
             1: (600.0, float("nan"), 2),       # resumed from before it: 600 s at least
             2: (900.0, float("nan"), 0)}       # records from before the clock
    for seed, (wall, run_wall, processes) in cases.items():
        d = _cpu_run(cpu, "human", seed, 1.0, wall_s=wall)
        s = Summary.load(d / "summary.json")
        s.run_wall_s, s.processes = run_wall, processes
        s.save(d / "summary.json")
    runs, _ = find_runs([cpu])
    by_seed = {r.seed: r for r in runs}
    assert [by_seed[k].wall_s for k in (0, 1, 2)] == [1500.0, 600.0, 900.0]
    assert [by_seed[k].wall_counts_every_process for k in (0, 1, 2)] == [True, False, None]
    res = "\n".join(results_section(runs, group_runs(runs)))
    assert "- human: 3 runs, 16.7 min per run on average, 0.83 h in all" in res  # 3 000 s
    assert ("Resumed from a directory written before `run_wall_s` (their time is the last "
            "process's, a lower bound): ant human seed 1.") in res
    table = (build_report([cpu], tmp_path / "rep")).read_text()
    walls = [line.split(" | ")[8] for line in table.splitlines() if "| `" in line]
    assert walls == ["25.0 min", "≥ 10.0 min", "15.0 min"]  # the runs table, seeds 0, 1, 2


def test_baseline_curve_is_the_running_max_of_its_job(tmp_path):
    d = _cpu_run(tmp_path, "sparse_tts", 0, 1.0, tts=4)
    job = json.loads((d / "jobs" / "b00_sparse_tts" / "result.json").read_text())
    for rec, s in zip(job["records"], (0.5, 0.2, 1.0, 0.7), strict=True):
        rec["task_score"] = s
    (d / "jobs" / "b00_sparse_tts" / "result.json").write_text(json.dumps(job))
    c = best_so_far_curve(load_run(d))
    assert c.x == [1, 2, 3, 4] and c.y == [0.5, 0.5, 1.0, 1.0] and c.total_epochs == 4
    (d / "rounds.json").unlink()  # without rounds.json: the jobs in key order
    assert best_so_far_curve(load_run(d)).y == [0.5, 0.5, 1.0, 1.0]


def test_learning_curves_are_window_means_of_a_baselines_job(tmp_path):
    from roska.report.build import LEARNING_WINDOW, section_learning

    d = _cpu_run(tmp_path, "human", 0, 1.0, tts=4)
    path = d / "jobs" / "b00_human" / "result.json"
    job = json.loads(path.read_text())
    w = LEARNING_WINDOW
    # 2 windows: 0.0 ... then 1.0 ..., and 10 epochs that fill no window
    job["records"] = [{"epoch": i, "task_score": 0.0 if i < w else 1.0} for i in range(2 * w + 10)]
    job["epochs"] = 2 * w + 10
    path.write_text(json.dumps(job))
    run = load_run(d)
    run.label = "ant_human_s0"
    (tmp_path / "out").mkdir()
    lines = section_learning([run], tmp_path / "out")
    assert (tmp_path / "out" / "learning_ant.png").exists()
    assert f"| ant_human_s0 | {w}: 0.00, {2 * w}: 1.00 |" in lines
    assert section_learning([], tmp_path / "out") == []


@pytest.fixture
def no_figures(monkeypatch):
    """The report's plot functions replaced by stubs writing a placeholder (speed: the text
    does not depend on the figures' pixels)."""
    import roska.report.build as build

    def stub(*args, **kwargs):
        path = next(a for a in args if isinstance(a, Path))
        path.write_bytes(b"placeholder")

    for name in ("plot_alpha_trials", "plot_budget", "plot_curves", "plot_hns",
                 "plot_learning_curves"):
        monkeypatch.setattr(build, name, stub)


def test_readme_section_rewrite_and_check(cpu, tmp_path, capsys, no_figures):
    proj = cpu.parents[1]
    readme = proj / "README.md"
    readme.write_text(README)
    args = [str(cpu), "--out", str(cpu / "figures")]
    # no markers: one-line error naming them, nothing written
    (proj / "OTHER.md").write_text("# no markers\n")
    assert report_main([*args, "--check", str(proj / "OTHER.md")]) == 2
    err = capsys.readouterr().err
    assert "<!-- roska.report results: begin -->" in err and "results: end -->" in err
    assert len(err.strip().splitlines()) == 1 and not (cpu / "figures").exists()
    assert report_main([*args, "--check", str(readme)]) == 1  # the stale section
    assert "-stale" in capsys.readouterr().out
    assert report_main([*args, "--readme", str(readme)]) == 0
    text = readme.read_text()
    head, tail = README.split("stale\n")
    assert text.startswith(head) and text.endswith(tail)
    section = text[len(head):-len(tail)]
    assert section == (cpu / "figures" / "results.md").read_text()
    assert "](results/cpu/figures/budget_ant_smoke.png)" in section  # relative to the README
    assert "](results/cpu/figures/curves_ant.png)" in section
    capsys.readouterr()
    assert report_main([*args, "--check", str(readme)]) == 0
    assert report_main([*args, "--readme", str(readme)]) == 0
    assert readme.read_text() == text  # byte-identical on a re-run
    # the same records elsewhere give the same text (no absolute paths, no dates)

    copy = tmp_path / "copy"
    shutil.copytree(proj, copy)
    assert report_main([str(copy / "results" / "cpu"), "--out",
                        str(copy / "results" / "cpu" / "figures"),
                        "--check", str(copy / "README.md")]) == 0
    # a record changes: --check fails with a unified diff of the section
    s = json.loads((cpu / "ant_eureka_seed2" / "summary.json").read_text())
    s["mts"] = 0.0  # roska − eureka MTS: 0.5, 0.5, 3.0 -> interval holds 0
    (cpu / "ant_eureka_seed2" / "summary.json").write_text(json.dumps(s))
    capsys.readouterr()
    assert report_main([*args, "--check", str(readme)]) == 1
    out = capsys.readouterr().out
    assert "--- README.md (as it is)" in out and "+++ README.md (from the records)" in out
    assert ("-| ant | roska − eureka | +0.50 ± 0.00 (n=3) | < 0.001 | < 0.001 | "
            "ROSKA higher |") in out
    # 0.5, 0.5, 3: p = 0.251; with roska_frozen − eureka's (the same differences) and
    # − sparse_seq's 0.074, − roska_fixed(alpha=1)'s 0 in the family of 6: 4 x 0.251 > 1
    assert ("+| ant | roska − eureka | +1.33 ± 3.59 (n=3) | 0.251 | 1.000 | no difference "
            "resolved |") in out
    assert readme.read_text() == text  # --check writes nothing into the README


def test_final_window_of_the_kept_policys_last_phase_by_hand(tmp_path):
    from roska.report.runs import last_phase_records

    d = _roska(tmp_path / "r", 0)
    run = load_run(d)
    # the best batch (1): its winner k0's 10 records (5-epoch best trial + 5 post), then the
    # extension's 20 (ramp to 5.0): 30 epochs, the last ceil(3.0) = 3 of them:
    # 5.0 x (18 + 19 + 20) / 20 / 3 = 4.75
    recs = last_phase_records(run)
    assert len(recs) == 30 and recs[-1]["task_score"] == pytest.approx(5.0)
    assert run.final_window == pytest.approx(4.75)
    # a summary that records it is read as it is
    s = Summary.load(d / "summary.json")
    s.final_window = 1.25
    s.save(d / "summary.json")
    assert load_run(d).final_window == 1.25
    # records from before it, kept state = the best one: not reconstructed (NaN)
    s.final_window, s.keep = float("nan"), "best"
    s.save(d / "summary.json")
    assert math.isnan(load_run(d).final_window)
    # an extension that failed adds no records (the winner's own are the phase): its last
    # ceil(1.0) = 1 epoch, ramp(5, 4.0)'s last, 4.0
    s.keep = "last"
    s.save(d / "summary.json")
    ext = JobResult.load(d / "jobs" / "b01_winner" / "result.json")
    ext.status = "train_failed"
    ext.save(d / "jobs" / "b01_winner" / "result.json")
    assert load_run(d).final_window == pytest.approx(4.0)


def test_hns_is_undefined_where_human_minus_sparse_is_not_resolved_from_zero(tmp_path):
    cpu = tmp_path / "cpu"
    # human − sparse: -0.1, +0.3, -0.2: mean 0.00, std 0.26, half-width 4.303 x 0.26 / sqrt 3
    for seed, (h, sp) in enumerate(((1.0, 1.1), (1.2, 0.9), (0.8, 1.0))):
        _cpu_run(cpu, "human", seed, h)
        _cpu_run(cpu, "sparse", seed, sp)
        _cpu_run(cpu, "roska", seed, 3.0, co=True)
    # humanoid: human − sparse 1.0, 1.1, 0.9: 1.00 ± 0.25, resolved: roska (3 - 1) / |2 - 1|
    for seed, h in enumerate((2.0, 2.1, 1.9)):
        _cpu_run(cpu, "human", seed, h, task="humanoid")
        _cpu_run(cpu, "sparse", seed, 1.0, task="humanoid")
        _cpu_run(cpu, "roska", seed, 3.0, task="humanoid", co=True)
    out = tmp_path / "rep"
    md = build_report([cpu], out).read_text()
    res = (out / "results.md").read_text()
    for text in (md[md.index("## HNS"):], res[res.index("#### HNS"):]):
        assert "| method | ant | humanoid |" in text
        assert "| roska | undefined | 2.00 |" in text and "| human | undefined | 1.00 |" in text
        assert ("ant (scale=smoke): HNS undefined: human − sparse MTS, paired by seed, is "
                "0.00 ± 0.66 (n=3), an interval that includes 0: the denominator "
                "|MTS_human − MTS_sparse| is not resolved from zero (mean MTS 1.00 human, "
                "1.00 sparse)") in text
        assert "humanoid (scale=smoke): HNS undefined" not in text
    assert _is_png(out / "hns.png")  # humanoid's bars


def test_the_alphas_chosen_per_batch_winner_mean_and_candidate_range(tmp_path):
    root = tmp_path / "r"
    for seed, (win, other) in enumerate(((0.6, 0.9), (0.8, 0.3))):
        run = _CoRun(root, "roska", seed)
        run.batch(0, [(0, 1.0, _records(_ramp(10, 1.0)), 10, None)])
        s_win, s_other = _search(3.5, gp=True), _search(3.0, gp=True)
        s_win["best_alpha"], s_other["best_alpha"] = win, other
        run.batch(1, [(0, 2.0, _records(_ramp(10, 3.5)), 15, s_win),
                      (1, 2.5, _records(_ramp(10, 3.0)), 15, s_other)])
        run.finish(40, eval_score=3.0, sequential=20)
    _fixed_alpha_run(root)
    out = tmp_path / "rep"
    md = build_report([root], out).read_text()
    res = (out / "results.md").read_text()
    # winners 0.6 and 0.8: mean 0.70; every candidate of batch 1: 0.3 ... 0.9
    for text in (md, res):
        assert "| task | method | n | batch 1 | all batches |" in text
        assert "| ant | roska | 2 | 0.70 (0.30–0.90) | 0.70 (0.30–0.90) |" in text
        assert "One alpha per candidate, not tabulated: ant roska_fixed." in text


def test_validation_frames_get_their_own_column_only_where_runs_validated(tmp_path):
    root = tmp_path / "runs"
    for seed in (0, 1):
        _baseline(root, "human", seed, 1.0)
    md = build_report([root], tmp_path / "a").read_text()
    assert "validation frames" not in md
    path = root / "ant_human_smoke_seed1_0" / "summary.json"
    s = Summary.load(path)
    s.fitness, s.validation_frames = "validation", 2048
    s.save(path)
    md = build_report([root], tmp_path / "b").read_text()
    header = next(line for line in md.splitlines() if "validation frames" in line)
    row = next(line for line in md.splitlines() if line.startswith("| ant | human |")
               and line.count("|") == header.count("|"))
    cells = [c.strip() for c in row.split("|")]
    col = [c.strip() for c in header.split("|")].index("validation frames")
    assert cells[col] == "1,024 (0–2,048)"  # mean over the seeds, the range


def test_each_probe_is_compared_with_roska_after_the_controls():
    from roska.report.readme import comparisons

    assert comparisons(["roska_bo4x", "eureka", "roska", "human_tts", "roska_frozen",
                        "roska_tinit_eureka"]) == [
        ("roska", "eureka"), ("roska", "roska_frozen"), ("roska", "human_tts"),
        ("roska_frozen", "eureka"), ("roska_tinit_eureka", "roska"), ("roska_bo4x", "roska")]
    # without ROSKA's runs a probe has nothing to be compared with
    assert comparisons(["roska_bo4x", "eureka"]) == []


def test_replacements_count_the_margin_in_the_winners_standard_errors():
    from roska.report.runs import Run
    from roska.report.tables import replacement_table

    def run(seed, batches, jobs):
        rounds = [BatchRecord(b, 0, [CandidateRecord(b, 0, "w", "ok", job=f"j{b}")], outcome,
                              "w", score, before) for b, score, before, outcome in batches]
        results = {f"j{b}": JobResult(key=f"j{b}", fitness_se=se, best_epoch=ep)
                   for b, se, ep in jobs}
        s = Summary(task="ant", method="roska", scale="cpu", seed=seed)
        return Run(Path(f"/r{seed}"), s, rounds=rounds, jobs=results)

    # seed 0: batch 1 beats V = 1.0 by 0.1 with se 0.05 (m = 2.0), batch 2 does not (1.05 <
    # 1.1); seed 1: batch 1 beats V = 2.0 by 0.03, se 0.06 (m = 0.5). Median of (2.0, 0.5):
    # 1.25; one margin below 1 se, one below 2 (2.0 is not); kept epochs 9 and 29: median 19
    runs = [run(0, [(0, 1.0, None, "new best"), (1, 1.1, 1.0, "new best"),
                    (2, 1.05, 1.1, "kept")], [(1, 0.05, 9), (2, 0.05, 40)]),
            run(1, [(0, 2.0, None, "new best"), (1, 2.03, 2.0, "new best")], [(1, 0.06, 29)])]
    headers, rows = replacement_table(runs, "cpu")
    assert headers[3:8] == ["batches after the first", "replacements",
                            "margin / se: median (range)", "margin < 1 se", "margin < 2 se"]
    assert rows == [["ant", "roska", "2", "3", "2", "1.2 (0.5–2.0)", "1", "1", "19 (9–29)"]]
    # another scale: nothing
    assert replacement_table(runs, "small") == (headers, [])
    # records from before the fitness option (no se, no kept epoch): counted, not measured
    for r in runs:
        r.jobs.clear()
    assert replacement_table(runs, "cpu")[1] == [
        ["ant", "roska", "2", "3", "2", "—", "—", "—", "—"]]


def test_probes_are_tabulated_against_roska_on_the_seeds_both_ran():
    from roska.report.runs import Run
    from roska.report.tables import probe_table

    def run(method, seed, history, winner0, alphas):
        cands = [CandidateRecord(1, i, f"c{i}", "ok", search=SearchRecord(a, 1.0, 20, 0))
                 for i, a in enumerate(alphas)]
        rounds = [BatchRecord(0, 0, [], "new best", winner0, history[0], None),
                  BatchRecord(1, 0, cands, "new best", "c0", history[1], history[0])]
        s = Summary(task="ant", method=method, scale="cpu", seed=seed,
                    best_history=[BestEntry(b, v, None, "") for b, v in enumerate(history)])
        return Run(Path(f"/{method}{seed}"), s, rounds=rounds)

    runs = [run("roska", 0, [1.0, 1.2], "r_k1", [0.95, 1.0]),
            run("roska", 1, [2.0, 2.2], "r_k0", [0.98]),
            run("roska_bo4x", 0, [1.0, 1.5], "r_k1", [0.5, 0.9]),
            run("roska_bo4x", 1, [1.8, 2.5], "r_k2", [0.3]),
            run("roska_bo4x", 2, [9.0, 9.0], "r_k2", [0.5])]  # no ROSKA twin: left out
    headers, rows = probe_table(runs, "cpu", ["roska_tinit_eureka", "roska_bo4x"])
    assert headers[3:5] == ["V after batch 0 (probe / roska)", "V after batch 1 (probe / roska)"]
    # V after batch 0: (1.0 + 1.8) / 2 = 1.40 against (1.0 + 2.0) / 2 = 1.50; after batch 1:
    # (1.5 + 2.5) / 2 = 2.00 against (1.2 + 2.2) / 2 = 1.70. Alphas: 0.3, 0.5, 0.9 (median 0.5,
    # 1 of 3 in 0.34-0.8) against 0.95, 0.98, 1.0 (none); batch 0 picked ROSKA's reward in
    # seed 0, not in seed 1
    assert rows == [["ant", "roska_bo4x", "0, 1", "1.40 / 1.50", "2.00 / 1.70",
                     "0.50 (0.30–0.90; 33% in 0.34–0.8)", "0.98 (0.95–1.00; 0% in 0.34–0.8)",
                     "1 of 2"]]
    assert probe_table(runs[:2], "cpu", ["roska_bo4x"])[1] == []
