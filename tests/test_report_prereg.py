"""The pre-registered comparisons (``roska.report.prereg``): the file, the tests, the verdicts,
the provenance of the runs, and where the section goes in the report.

The numbers are worked by hand (Student's t with 2 degrees of freedom has closed forms: the
two-sided p of t is ``1 - t / sqrt(t^2 + 2)``, the 97.5 % quantile 4.302653).
"""

import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from roska.records import Summary
from roska.report import build as build_module
from roska.report import find_runs, write_report
from roska.report.__main__ import main as report_main
from roska.report.prereg import (
    EXPLORATORY,
    Comparison,
    PreregError,
    Preregistration,
    family_results,
    find_preregistration,
    prereg_section,
    provenance,
    verdict,
)
from roska.report.tables import Paired, group_runs

T975_DF2 = 4.302653  # the 97.5 % quantile of Student's t with 2 degrees of freedom
# differences 0.9, 1.0, 1.1: mean 1, s = 0.1, t = 1 / (0.1 / sqrt 3) = sqrt 300 = 17.32,
# p = 1 - sqrt(300 / 302); half-width 4.302653 x 0.1 / sqrt 3 = 0.2484
P_TIGHT = 1 - math.sqrt(300 / 302)  # 0.0033168
# differences 1, 2, 3: mean 2, s = 1, t = 2 / (1 / sqrt 3) = sqrt 12 = 3.46, p = 1 - sqrt(12 / 14)
P_WIDE = 1 - math.sqrt(6 / 7)  # 0.0741799


def _run(root, task, method, seed, eval_score, *, label="", scale="cpu", commits=(),
         mts=1.0):
    """A run directory with only its ``summary.json`` (what the pre-registered section reads)."""
    name = (label or method).replace("(", "").replace(")", "").replace("=", "")
    d = root / f"{task}_{name}_{scale}_seed{seed}"
    Summary(task=task, method=method, scale=scale, seed=seed, label=label, mts=mts,
            eval_score=eval_score, tts_epochs=4, tts_frames=4 * 512, frames_per_epoch=512,
            wall_s=10.0, commits=list(commits)).save(d / "summary.json")
    return d


PREREG = {
    "registered_at": "",
    "endpoint": "held-out evaluation",
    "alpha": 0.05,
    "families": [
        {"name": "primary", "comparisons": [{"task": "ant", "a": "roska", "b": "eureka"},
                                            {"task": "humanoid", "a": "roska", "b": "eureka"}]},
        {"name": "secondary", "comparisons": [
            {"task": "ant", "a": "roska_frozen", "b": "eureka"},
            {"task": "humanoid", "a": "roska_frozen", "b": "eureka"}]},
    ],
}


def _study(root, commits=()):
    """The hand-worked study: ant roska − eureka 0.9, 1.0, 1.1; humanoid 1, 2, 3; ant
    roska_frozen − eureka −0.9, −1.0, −1.1; humanoid roska_frozen has seed 0 only."""
    for seed in (0, 1, 2):
        _run(root, "ant", "eureka", seed, 1.0, commits=commits)
        _run(root, "ant", "roska", seed, 1.0 + (0.9, 1.0, 1.1)[seed], commits=commits)
        _run(root, "ant", "roska_frozen", seed, 1.0 - (0.9, 1.0, 1.1)[seed], commits=commits)
        _run(root, "humanoid", "eureka", seed, 1.0, commits=commits)
        _run(root, "humanoid", "roska", seed, 2.0 + seed, commits=commits)
    _run(root, "humanoid", "roska_frozen", 0, 5.0, commits=commits)
    return root


def _write_prereg(root, obj=PREREG, **changes):
    path = root / "preregistration.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({**obj, **changes}, indent=1))
    return path


def _results(root, family=0, obj=PREREG):
    prereg = Preregistration.load(_write_prereg(root, obj))
    runs, _ = find_runs([root])
    return family_results(prereg, prereg.families[family], runs, group_runs(runs))


# -- the numbers and the verdicts ------------------------------------------------------------
def test_a_family_is_tested_and_holm_adjusted_by_hand(tmp_path):
    ant, humanoid = _results(_study(tmp_path / "study"))
    assert ant.test.n == 3 and ant.test.mean == pytest.approx(1.0)
    assert ant.test.half == pytest.approx(T975_DF2 * 0.1 / math.sqrt(3), rel=1e-5)  # 0.2484
    assert ant.test.p == pytest.approx(P_TIGHT, rel=1e-4)
    assert humanoid.test.mean == pytest.approx(2.0)
    assert humanoid.test.half == pytest.approx(T975_DF2 / math.sqrt(3), rel=1e-5)  # 2.484
    assert humanoid.test.p == pytest.approx(P_WIDE, rel=1e-4)
    # Holm over the family of 2: 2 x 0.0033 = 0.0066; max(0.0066, 1 x 0.0742) = 0.0742
    assert ant.p_holm == pytest.approx(2 * P_TIGHT, rel=1e-4)
    assert humanoid.p_holm == pytest.approx(P_WIDE, rel=1e-4)
    assert ant.verdict == "roska better than eureka"
    assert humanoid.verdict == "no difference resolved"
    assert ant.scale == "cpu" and [r.seed for r in ant.runs] == [0, 0, 1, 1, 2, 2]


def test_a_missing_comparison_counts_in_its_family_and_families_are_apart(tmp_path):
    frozen, missing = _results(_study(tmp_path / "study"), family=1)
    # the family's other comparison is missing: it counts in m with p = 1, so 2 x 0.0033
    # (were it dropped, 0.0033; were both families one, 4 x 0.0033 = 0.013)
    assert frozen.test.mean == pytest.approx(-1.0)
    assert frozen.p_holm == pytest.approx(2 * P_TIGHT, rel=1e-4)
    assert frozen.verdict == "roska_frozen worse than eureka"
    assert missing.test.n == 1 and math.isnan(missing.p_holm)
    assert missing.verdict == (
        "missing: 1 seed pair on humanoid (scale=cpu) with a finite held-out evaluation, 2 "
        "needed (seeds with one: roska_frozen: seed 0; eureka: seeds 0, 1, 2)")


def test_the_verdict_rule_on_every_branch():
    up, down = Paired(1.0, 0.5, 3, 0.01), Paired(-1.0, 0.5, 3, 0.01)
    assert verdict(up, 0.02, 0.05, "roska", "eureka") == "roska better than eureka"
    assert verdict(down, 0.02, 0.05, "roska", "eureka") == "roska worse than eureka"
    # the adjusted p decides, not the raw one, and at the registered alpha
    assert verdict(up, 0.06, 0.05, "roska", "eureka") == "no difference resolved"
    assert verdict(up, 0.05, 0.05, "roska", "eureka") == "no difference resolved"
    assert verdict(up, 0.02, 0.01, "roska", "eureka") == "no difference resolved"
    assert verdict(Paired(0.0, 0.0, 3, 1.0), 1.0, 0.05, "a", "b") == "no difference resolved"
    one = Paired(1.0, math.nan, 1, math.nan)
    assert verdict(one, math.nan, 0.05, "a", "b") == "missing: fewer than 2 seed pairs"
    assert verdict(one, math.nan, 0.05, "a", "b", "no b runs") == "missing: no b runs"


def test_missing_runs_scales_and_endpoints_are_said(tmp_path):
    root = tmp_path / "study"
    for seed in (0, 1):
        _run(root, "ant", "roska", seed, 1.0 + seed)
        _run(root, "ant", "eureka", seed, math.nan)  # no held-out evaluation
        _run(root, "humanoid", "roska", seed, 1.0, scale="cpu")
        _run(root, "humanoid", "eureka", seed, 0.0, scale="smoke")
    obj = {**PREREG, "families": [{"name": "primary", "comparisons": [
        {"task": "ant", "a": "roska", "b": "roska_fixed(alpha=1)"},
        {"task": "shadow_hand", "a": "roska", "b": "eureka"},
        {"task": "ant", "a": "roska", "b": "eureka"},
        {"task": "humanoid", "a": "roska", "b": "eureka"},
        {"task": "humanoid", "a": "roska", "b": "eureka", "scale": "cpu"},
    ]}]}
    fixed, hand, noeval, scales, at_cpu = _results(root, obj=obj)
    assert fixed.verdict == "missing: no roska_fixed(alpha=1) runs on ant (scale=cpu)"
    assert hand.verdict == "missing: no roska or eureka runs on shadow_hand"
    assert hand.scale is None
    assert noeval.verdict == ("missing: 0 seed pairs on ant (scale=cpu) with a finite held-out "
                              "evaluation, 2 needed (seeds with one: roska: seeds 0, 1; "
                              "eureka: none)")
    assert scales.verdict == ("missing: humanoid runs of roska and eureka at scales cpu, smoke; "
                              "the comparison names none")
    assert at_cpu.verdict == "missing: no eureka runs on humanoid (scale=cpu)"
    assert all(math.isnan(r.p_holm) and not r.runs for r in (fixed, hand, noeval, scales, at_cpu))


def test_a_fixed_ratio_row_is_compared_by_its_report_name(tmp_path):
    root = tmp_path / "study"
    for seed in (0, 1, 2):
        _run(root, "ant", "roska", seed, 2.0 + seed)
        _run(root, "ant", "roska_fixed", seed, 1.0, label="roska_fixed(alpha=1)")
    obj = {**PREREG, "endpoint": "MTS", "families": [{"name": "primary", "comparisons": [
        {"task": "ant", "a": "roska", "b": "roska_fixed(alpha=1)"}]}]}
    (res,) = _results(root, obj=obj)
    assert res.test.n == 3 and res.test.mean == 0.0  # MTS: 1.0 in every run
    assert res.verdict == "no difference resolved"


# -- the file ---------------------------------------------------------------------------------
def _family(name="primary", **comparison):
    return {"name": name, "comparisons": [{"task": "ant", "a": "roska", "b": "eureka",
                                           **comparison}]}


@pytest.mark.parametrize(("changes", "key", "what"), [
    ({"endpoint": "held-out"}, "endpoint", "unknown endpoint 'held-out'"),
    ({"endpoint": "final window"}, "endpoint", "'MTS', 'held-out evaluation'"),
    ({"alpha": 0}, "alpha", "not a number in (0, 1)"),
    ({"alpha": 1.0}, "alpha", "not a number in (0, 1)"),
    ({"alpha": 1.5}, "alpha", "not a number in (0, 1)"),
    ({"alpha": "0.05"}, "alpha", "not a number in (0, 1)"),
    ({"alpha": True}, "alpha", "not a number in (0, 1)"),
    ({"registered_at": "main"}, "registered_at", "not a commit hash"),
    ({"registered_at": None}, "registered_at", "expected a string"),
    ({"families": []}, "families", "non-empty list"),
    ({"families": [_family(), {"name": "secondary", "comparisons": []}]},
     "families[1].comparisons", "family 'secondary' has no comparisons"),
    ({"families": [_family(), _family()]}, "families[1].name", "registered twice"),
    ({"families": [_family(b="roska")]}, "families[0].comparisons[0].b", "with itself"),
    ({"families": [_family(task=3)]}, "families[0].comparisons[0].task", "expected a string"),
    ({"families": [_family(tsak="ant")]}, "families[0].comparisons[0].tsak", "unknown key"),
    ({"families": [{"name": "p", "comparisons": [{"task": "ant", "a": "roska"}]}]},
     "families[0].comparisons[0].b", "missing"),
    ({"families": [{"name": "p", "comparisons": [{"task": "ant", "a": "roska", "b": "eureka"},
                                                 {"task": "ant", "a": "roska", "b": "eureka"}]}]},
     "families[0].comparisons[1]", "registered twice"),
    ({"alhpa": 0.05}, "alhpa", "unknown key"),
])
def test_a_bad_file_names_the_file_and_the_key(tmp_path, changes, key, what):
    path = _write_prereg(tmp_path, **changes)
    with pytest.raises(PreregError) as err:
        Preregistration.load(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: key '{key}': ") and what in msg, msg


def test_missing_keys_and_files_that_are_not_json(tmp_path):
    path = tmp_path / "preregistration.json"
    for key in ("registered_at", "endpoint", "alpha", "families"):
        path.write_text(json.dumps({k: v for k, v in PREREG.items() if k != key}))
        with pytest.raises(PreregError, match=rf"^{path}: key '{key}': missing$"):
            Preregistration.load(path)
    path.write_text('{"alpha": 0.05,')
    with pytest.raises(PreregError, match=rf"^{path}: not valid JSON"):
        Preregistration.load(path)
    path.write_text("[]")
    with pytest.raises(PreregError, match=r"key '\(top level\)': expected an object, got a list"):
        Preregistration.load(path)


def test_a_good_file_reads_into_its_dataclass(tmp_path):
    obj = {**PREREG, "registered_at": "abc1234", "families": [_family(scale="cpu")]}
    p = Preregistration.load(_write_prereg(tmp_path, obj))
    assert (p.registered_at, p.endpoint, p.alpha) == ("abc1234", "held-out evaluation", 0.05)
    assert [f.name for f in p.families] == ["primary"]
    assert p.families[0].comparisons == (Comparison("ant", "roska", "eureka", "cpu"),)


def test_the_pre_registration_is_looked_for_in_each_root(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    assert find_preregistration([a, b]) is None
    _write_prereg(b)
    assert find_preregistration([a, b]).path == b / "preregistration.json"
    assert find_preregistration([b, b / ".." / "b"]) is not None  # the same file twice
    _write_prereg(a)
    with pytest.raises(PreregError, match="more than one pre-registration"):
        find_preregistration([a, b])


@pytest.fixture
def no_figures(monkeypatch):
    """The report's plot functions replaced by stubs writing a placeholder (speed)."""

    def stub(*args, **kwargs):
        next(a for a in args if isinstance(a, Path)).write_bytes(b"placeholder")

    for name in ("plot_alpha_trials", "plot_budget", "plot_curves", "plot_hns",
                 "plot_learning_curves"):
        monkeypatch.setattr(build_module, name, stub)


def test_a_bad_file_is_exit_code_2_before_anything_is_written(tmp_path, capsys, no_figures):
    study = _study(tmp_path / "study")
    path = _write_prereg(study, alpha=2)
    out = tmp_path / "out"
    assert report_main([str(study), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"error: {path}: key 'alpha': 2 is not a number in (0, 1)"
    assert not out.exists()


# -- the section in the report ----------------------------------------------------------------
def test_the_section_comes_first_and_the_rest_is_the_report_without_it(tmp_path, no_figures):
    study = _study(tmp_path / "proj" / "results" / "cpu")
    out = tmp_path / "out"
    runs, skipped = find_runs([study])
    write_report(runs, skipped, [study], out)
    before = {n: (out / n).read_text() for n in ("report.md", "results.md")}
    assert all("Pre-registered" not in t and EXPLORATORY not in t for t in before.values())
    _write_prereg(study)
    (study / "PREREGISTRATION.md").write_text("# what we will test\n")
    write_report(runs, skipped, [study], out)
    after = {n: (out / n).read_text() for n in ("report.md", "results.md")}
    assert after["report.md"].startswith("# Pre-registered comparisons\n")
    assert after["results.md"].startswith("### Pre-registered comparisons\n")
    for name, text in after.items():
        head, sep, rest = text.partition(EXPLORATORY + "\n\n")
        assert sep and rest == before[name], name  # the exploratory part is the old report
        assert text.count(EXPLORATORY) == 1
        assert ("Pre-registration: [`../proj/results/cpu/preregistration.json`]"
                "(../proj/results/cpu/preregistration.json) (in words: "
                "[`../proj/results/cpu/PREREGISTRATION.md`](../proj/results/cpu/"
                "PREREGISTRATION.md)), its commit not recorded yet (`registered_at` is empty). "
                "Endpoint: "
                "`held-out evaluation`; alpha = 0.05 per family; families: primary (2 "
                "comparisons), secondary (2 comparisons).") in head
        assert "**A better than B** where p (Holm) < 0.05 and the mean difference > 0" in head
        fam = "#" if name == "report.md" else "###"
        primary = head[head.index(f"{fam}# primary\n"):head.index(f"{fam}# secondary\n")]
        assert ("| ant | cpu | roska − eureka | 3 | +1.00 ± 0.25 | 0.003 | 0.007 | roska "
                "better than eureka |") in primary
        assert ("| humanoid | cpu | roska − eureka | 3 | +2.00 ± 2.48 | 0.074 | 0.074 | no "
                "difference resolved |") in primary
        secondary = head[head.index(f"{fam}# secondary\n"):]
        assert ("| ant | cpu | roska_frozen − eureka | 3 | -1.00 ± 0.25 | 0.003 | 0.007 | "
                "roska_frozen worse than eureka |") in secondary
        assert "| humanoid | cpu | roska_frozen − eureka | 1 | +4.00 | — | — | missing: " \
               in secondary
        # 4 comparisons with pairs x 2 runs, humanoid roska_frozen's seed 0 pair: 16 runs
        assert ("16 runs enter these comparisons (both runs of every seed pair); each is "
                "checked by the commit its first process ran (`summary.json`'s `commits`): "
                "not checked: `registered_at` is empty") in head


def test_readme_section_with_a_pre_registration_checks_clean(tmp_path, capsys, no_figures):
    proj = tmp_path / "proj"
    study = _study(proj / "results" / "cpu")
    _write_prereg(study)
    readme = proj / "README.md"
    readme.write_text("# p\n\n<!-- roska.report results: begin -->\n"
                      "<!-- roska.report results: end -->\n")
    args = [str(study), "--out", str(study / "figures")]
    assert report_main([*args, "--readme", str(readme)]) == 0
    text = readme.read_text()
    # links relative to the README's folder, as the figures' are
    assert "[`results/cpu/preregistration.json`](results/cpu/preregistration.json)" in text
    assert text.index("### Pre-registered comparisons") < text.index(EXPLORATORY) \
        < text.index("Generated by `python -m roska.report`")
    capsys.readouterr()
    assert report_main([*args, "--check", str(readme)]) == 0
    # the registration changes: the check sees it
    _write_prereg(study, alpha=0.001)
    assert report_main([*args, "--check", str(readme)]) == 1
    diff = capsys.readouterr().out
    assert "alpha = 0.05 per family" in diff and "alpha = 0.001 per family" in diff
    assert "| ant | cpu | roska − eureka | 3 | +1.00 ± 0.25 | 0.003 | 0.007 | no difference " \
           "resolved |" in diff  # 0.007 is not below 0.001


# -- provenance ------------------------------------------------------------------------------
def _git(repo, *args):
    return subprocess.run(["git", "-C", str(repo), "-c", "user.email=t@t", "-c", "user.name=t",
                           "-c", "commit.gpgsign=false", *args], capture_output=True, text=True,
                          check=True).stdout.strip()


def _commit(repo, name):
    (repo / name).write_text(name)
    _git(repo, "add", name)
    _git(repo, "commit", "-q", "-m", name)
    return _git(repo, "rev-parse", "HEAD")


@pytest.fixture
def repo(tmp_path, monkeypatch):
    """A git repository: c0, then c1 (the registration), then c2; and ``side``, a child of c0
    on no branch (not a descendant of c1)."""
    if shutil.which("git") is None:
        pytest.skip("git not installed")
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))
    repo = tmp_path / "proj"
    repo.mkdir()
    _git(repo, "init", "-q")
    c0 = _commit(repo, "a")
    c1 = _commit(repo, "b")
    c2 = _commit(repo, "c")
    side = _git(repo, "commit-tree", f"{c0}^{{tree}}", "-p", c0, "-m", "side")
    return repo, {"c0": c0, "c1": c1, "c2": c2, "side": side}


def test_provenance_counts_descendants_dirty_and_unknown_commits(repo, tmp_path):
    root, c = repo
    study = root / "results" / "cpu"
    cases = {  # seed: commits
        0: [c["c2"]],  # descends
        1: [c["c1"]],  # the registered commit itself descends from it
        2: [c["c2"] + "+dirty"],  # descends, with local changes
        3: [c["c0"]],  # before the registration
        4: [c["side"]],  # another branch
        5: [c["c0"], c["c2"]],  # resumed after the registration: its first process counts
        6: [],  # no commits recorded
        7: [""],  # an installed wheel
        8: ["0123abcd" * 5],  # not in the repository
        9: ["--output=x"],  # not a commit hash: never handed to git
        10: [c["c2"][:10]],  # abbreviated
    }
    for seed, commits in cases.items():
        _run(study, "ant", "roska", seed, 1.0, commits=commits)
    prereg = Preregistration.load(_write_prereg(study, registered_at=c["c1"]))
    runs, _ = find_runs([study])
    check = provenance(prereg, runs)
    label = {r.seed: r.label for r in runs}
    assert check.checked == ""
    assert check.descend == tuple(label[s] for s in (0, 1, 2, 10))
    assert check.dirty == (label[2],)
    assert check.not_descend == tuple(label[s] for s in (3, 4, 5))
    assert check.unknown == (
        (label[6], "no commits recorded"), (label[7], "its first commit is unknown"),
        (label[8], "commit 0123abcd0123 is not in the repository"),
        (label[9], "'--output=x' is not a commit hash"))
    assert not (root / "x").exists()


def test_provenance_in_the_report_of_the_runs_compared(repo, no_figures, tmp_path):
    root, c = repo
    study = _study(root / "results" / "cpu", commits=[c["c2"] + "+dirty"])
    # one eureka seed of ant started before the registration, one humanoid run unknown
    _run(study, "ant", "eureka", 1, 1.0, commits=[c["c0"], c["c2"]])
    _run(study, "humanoid", "eureka", 2, 1.0, commits=[])
    # a run no registered comparison reads is not counted
    _run(study, "ant", "sparse", 0, 0.0, commits=[c["side"]])
    _write_prereg(study, registered_at=c["c1"])
    runs, skipped = find_runs([study])
    md = write_report(runs, skipped, [study], tmp_path / "out")
    head = md.read_text().partition(EXPLORATORY)[0]
    assert f", registered at commit `{c['c1']}`. Endpoint: `held-out evaluation`" in head
    assert (f"16 runs enter these comparisons (both runs of every seed pair); each is checked "
            f"by the commit its first process ran (`summary.json`'s `commits`) against "
            f"`registered_at` {c['c1']}: **14** descend from it (14 of them with local changes, "
            f"`+dirty`), **1** do not, **1** unknown.") in head
    assert "- do not descend (started before the registration, or on another branch): " \
           "ant_eureka_cpu_s1\n" in head
    assert "- unknown: humanoid_eureka_cpu_s2 (no commits recorded)" in head
    assert "sparse" not in head


def test_provenance_not_checked_without_a_commit_git_or_repository(repo, tmp_path,
                                                                   monkeypatch):
    root, c = repo
    study = _study(root / "results" / "cpu", commits=[c["c2"]])
    runs, _ = find_runs([study])
    prereg = Preregistration.load(_write_prereg(study, registered_at="0123abcd" * 5))
    assert provenance(prereg, runs).checked.startswith(
        "not checked: `registered_at` 0123abcd0123abcd0123abcd0123abcd0123abcd is not a commit")
    elsewhere = tmp_path / "elsewhere"
    shutil.copytree(study, elsewhere)  # outside any repository (GIT_CEILING_DIRECTORIES)
    moved = Preregistration.load(_write_prereg(elsewhere, registered_at=c["c1"]))
    assert provenance(moved, runs).checked == (
        "not checked: the folder of `preregistration.json` is not in a git repository")
    prereg = Preregistration.load(_write_prereg(study, registered_at=c["c1"]))
    assert provenance(prereg, runs).checked == ""
    monkeypatch.setenv("PATH", str(tmp_path / "no-bin"))  # git cannot be found
    assert provenance(prereg, runs).checked == "not checked: git is not available"
    # and the report is written all the same
    lines = prereg_section(prereg, runs, group_runs(runs), study)
    assert any("not checked: git is not available." in line for line in lines)


def test_a_sensitivity_re_tests_a_family_on_its_seeds_without_verdicts(tmp_path):
    root = _study(tmp_path / "study")
    sens = [{"name": "unseen seeds", "family": "primary", "seeds": [2, 1]}]
    prereg = Preregistration.load(_write_prereg(root, sensitivity=sens))
    assert prereg.sensitivity[0].seeds == (1, 2)
    runs, _ = find_runs([root])
    text = "\n".join(prereg_section(prereg, runs, group_runs(runs), root))
    part = text[text.index("#### Sensitivity: unseen seeds"):text.index("#### Provenance")]
    # ant, seeds 1 and 2: differences 1.0, 1.1: mean 1.05, s = 0.1 / sqrt 2, t = 21 with one
    # degree of freedom (Cauchy): p = 1 - (2 / pi) atan 21 = 0.030; half-width
    # 12.706 x (0.1 / sqrt 2) / sqrt 2 = 0.64. humanoid: 2, 3: mean 2.5, t = 5,
    # p = 1 - (2 / pi) atan 5 = 0.126, half-width 12.706 x 0.5 = 6.35
    assert (1 - 2 / math.pi * math.atan(21)) == pytest.approx(0.0303, abs=1e-4)
    assert "| ant | cpu | roska − eureka | 2 | +1.05 ± 0.64 | 0.030 |" in part
    assert "| humanoid | cpu | roska − eureka | 2 | +2.50 ± 6.35 | 0.126 |" in part
    assert "verdict" not in part.splitlines()[4]  # the table's header: no verdict column
    # the families' own verdicts are unchanged
    assert text.index("### primary") < text.index("#### Sensitivity")


@pytest.mark.parametrize("sens, key", [
    ([{"name": "x", "family": "tertiary", "seeds": [1]}], "sensitivity[0].family"),
    ([{"name": "x", "family": "primary", "seeds": []}], "sensitivity[0].seeds"),
    ([{"name": "x", "family": "primary", "seeds": [True]}], "sensitivity[0].seeds"),
    ([{"name": "x", "family": "primary"}], "sensitivity[0].seeds"),
    ({"name": "x"}, "sensitivity"),
])
def test_a_bad_sensitivity_names_its_key(tmp_path, sens, key):
    with pytest.raises(PreregError, match=re.escape(f"key '{key}'")):
        Preregistration.load(_write_prereg(tmp_path, sensitivity=sens))
