"""Assembling the markdown report: one function per section, each returning its lines."""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from roska.metrics import hns as hns_score
from roska.report.plots import plot_alpha_trials, plot_curves, plot_hns
from roska.report.runs import (
    Curve,
    Run,
    best_so_far_curve,
    find_runs,
    finite,
    group_differences,
    label_runs,
    order_methods,
    order_tasks,
)
from roska.report.tables import (
    DASH,
    first_line,
    fmt_count,
    fmt_mean_std,
    fmt_num,
    fmt_seconds,
    group_runs,
    md_table,
    mean_std,
)

Groups = dict[tuple[str, str, str], list[Run]]


def _scales(runs: Sequence[Run]) -> list[str]:
    return sorted({r.scale for r in runs})


def _mts_stats(groups: Groups, key: tuple[str, str, str]) -> tuple[float, float, int]:
    return mean_std(r.mts for r in groups.get(key, []))


# -- header ----------------------------------------------------------------------------------
def section_runs(runs: Sequence[Run], skipped: Sequence[str], roots: Sequence[str]) -> list[str]:
    """The report's title, the table of runs included, what was skipped, notes on the records."""
    n_co = sum(r.coevolution for r in runs)
    lines = [
        "# roska report",
        "",
        f"{len(runs)} run(s) ({n_co} co-evolution, {len(runs) - n_co} baseline) found under "
        + ", ".join(f"`{p}`" for p in roots) + ".",
        "",
        "## Runs",
        "",
    ]
    rows = []
    for r in runs:
        llm = r.summary.get("llm") or {}
        tokens = (
            f"{fmt_count(llm.get('prompt_tokens'))} + {fmt_count(llm.get('completion_tokens'))}"
            if llm else DASH
        )
        cost = f"${llm['cost_usd']:.4f}" if finite(llm.get("cost_usd")) else DASH
        rows.append([
            r.label, f"`{r.path}`", r.task, r.method, r.scale, r.seed, fmt_num(r.mts),
            fmt_count(r.tts_epochs), fmt_seconds(r.summary.get("wall_s")),
            llm.get("calls", DASH) if llm else DASH, tokens, cost,
        ])
    lines += md_table(
        ["run", "path", "task", "method", "scale", "seed", "MTS", "TTS epochs", "wall time",
         "LLM calls", "LLM tokens (prompt + completion)", "LLM cost"],
        rows,
    )
    if skipped:
        lines += ["", "Skipped:", ""] + [f"- {s}" for s in skipped]
    group_notes = []
    for (task, method, scale), g in sorted(group_runs(runs).items()):
        diffs = group_differences(g) if len(g) > 1 else []
        group_notes += [f"**{task} / {method} / scale={scale}** ({len(g)} runs): {d}" for d in diffs]
    if group_notes:
        lines += ["", "### Runs grouped as seeds of one setting whose configs differ", "",
                  "Tables and plots average these runs together; check they are comparable:", ""]
        lines += [f"- {n}" for n in group_notes]
    noted = [r for r in runs if r.notes]
    if noted:
        lines += ["", "### Notes on the records", "",
                  "What in the runs' files does not add up (reported as found, not corrected):", ""]
        for r in noted:
            lines += [f"- **{r.label}**: {n}" for n in r.notes]
    return lines + [""]


# -- Table 1 ---------------------------------------------------------------------------------
def section_mts(runs: Sequence[Run], groups: Groups) -> list[str]:
    """Table 1: MTS mean ± std per method (rows) and task (columns), one table per scale."""
    lines = [
        "## MTS (Table 1)",
        "",
        "Max training success of each run (`summary.json`'s `mts`: the highest per-epoch mean "
        "task score of theta_best's training), as mean ± sample standard deviation (ddof = 1) "
        "over seeds; n is the number of seeds, a single seed has no ±; — means no runs.",
        "",
    ]
    for scale in _scales(runs):
        sub = [r for r in runs if r.scale == scale]
        tasks = order_tasks({r.task for r in sub})
        rows = [
            [m] + [fmt_mean_std(*_mts_stats(groups, (t, m, scale))) for t in tasks]
            for m in order_methods({r.method for r in sub})
        ]
        lines += [f"### scale={scale}", ""] + md_table(["method", *tasks], rows) + [""]
    return lines


# -- Table 3 ---------------------------------------------------------------------------------
def _count_cell(values: Sequence[float]) -> str:
    mean, _, n = mean_std(values)
    if n == 0:
        return DASH
    vals = [v for v in values if finite(v)]
    lo, hi = min(vals), max(vals)
    return fmt_count(mean) + ("" if lo == hi else f" ({fmt_count(lo)}–{fmt_count(hi)})")


def section_tts(runs: Sequence[Run], groups: Groups) -> list[str]:
    """Table 3: TTS (epochs, frames), its ratio to Eureka's, and MTS, per task and method."""
    lines = [
        "## TTS (Table 3)",
        "",
        "Total training samples of each run (co-evolution: `tts_epochs`/`tts_frames`, every "
        "training job counted; baselines: their one training run), mean over seeds (range in "
        "parentheses when seeds differ). The ratio is the mean TTS epochs over Eureka's mean for "
        "the same task and scale (— without Eureka runs). MTS as in Table 1.",
        "",
    ]
    for scale in _scales(runs):
        sub = [r for r in runs if r.scale == scale]
        rows = []
        for t in order_tasks({r.task for r in sub}):
            eureka, _, n_eu = mean_std(r.tts_epochs for r in groups.get((t, "eureka", scale), []))
            for m in order_methods({r.method for r in sub if r.task == t}):
                g = groups[(t, m, scale)]
                epochs, _, _ = mean_std(r.tts_epochs for r in g)
                ratio = (
                    f"{epochs / eureka:.2f}"
                    if n_eu and eureka > 0 and math.isfinite(epochs) else DASH
                )
                rows.append([
                    t, m, len(g), _count_cell([r.tts_epochs for r in g]),
                    _count_cell([r.tts_frames for r in g]), ratio,
                    fmt_mean_std(*_mts_stats(groups, (t, m, scale)), show_n=False),
                ])
        lines += [f"### scale={scale}", ""]
        lines += md_table(
            ["task", "method", "n", "TTS epochs", "TTS frames", "TTS ratio (Eureka = 1)", "MTS"],
            rows,
        )
        lines.append("")
    return lines


# -- Fig. 4 ----------------------------------------------------------------------------------
def hns_table(
    runs: Sequence[Run], groups: Groups
) -> tuple[dict[str, dict[str, dict[str, float]]], list[str]]:
    """HNS of each method's mean MTS per scale and task, and why it is missing where it is.

    Returns:
        ``({scale: {task: {method: HNS}}}`` for the tasks with human and sparse runs, and one
        sentence per task without an HNS.
    """
    values: dict[str, dict[str, dict[str, float]]] = {}
    why: list[str] = []
    for scale in _scales(runs):
        sub = [r for r in runs if r.scale == scale]
        for t in order_tasks({r.task for r in sub}):
            h, _, nh = _mts_stats(groups, (t, "human", scale))
            s, _, ns = _mts_stats(groups, (t, "sparse", scale))
            missing = [name for name, n in (("human", nh), ("sparse", ns)) if n == 0]
            if missing:
                why.append(f"{t} (scale={scale}): not computed, no {' or '.join(missing)} runs "
                           "with a finite MTS")
                continue
            row: dict[str, float] = {}
            for m in order_methods({r.method for r in sub if r.task == t}):
                mean, _, n = _mts_stats(groups, (t, m, scale))
                try:
                    row[m] = hns_score(mean, s, h) if n else math.nan
                except ValueError as err:
                    why.append(f"{t} (scale={scale}): {err}")
                    break
            else:
                values.setdefault(scale, {})[t] = row
    return values, why


def section_hns(runs: Sequence[Run], groups: Groups, out: Path) -> list[str]:
    """Fig. 4: the HNS table per scale, the bar chart ``hns.png``, and where HNS is undefined."""
    lines = [
        "## HNS (Eq. 11, Fig. 4)",
        "",
        "HNS = (MTS_method − MTS_sparse) / |MTS_human − MTS_sparse|, each MTS the **mean over "
        "seeds** of that task, method and scale (the HNS of the mean MTS, not a mean of per-seed "
        "HNS). 1 is the human reward's level, 0 the sparse reward's.",
        "",
    ]
    values, why = hns_table(runs, groups)
    if values:
        plot_hns(values, out / "hns.png")
        lines += ["![HNS per task and method](hns.png)", ""]
        for scale, per_task in values.items():
            tasks = list(per_task)
            methods = order_methods({m for row in per_task.values() for m in row})
            rows = [[m] + [fmt_num(per_task[t].get(m), 2) for t in tasks] for m in methods]
            lines += [f"### scale={scale}", ""] + md_table(["method", *tasks], rows) + [""]
    else:
        lines += ["No task has both human and sparse runs at the same scale: no HNS.", ""]
    if why:
        lines += [f"- {w}" for w in why] + [""]
    return lines


# -- Fig. 5 ----------------------------------------------------------------------------------
def section_curves(runs: Sequence[Run], out: Path) -> list[str]:
    """Fig. 5: ``curves_<task>.png`` per task (panels per scale), and a table of the curves."""
    co = [r for r in runs if r.coevolution and r.rounds]
    lines = [
        "## Best score vs. training epochs (Fig. 5)",
        "",
        "For each co-evolution run: the running maximum of the per-epoch task score of every "
        "policy the run trained, against the cumulative epochs of its jobs in execution order "
        "(batch by batch; within a batch the candidates by index, although they may have trained "
        "in parallel, then the winner's extension). SC-BO/uniform searches keep per-epoch "
        "records only for the best alpha's trial and the post-training, so each other trial "
        "counts its epochs and adds its score (the window mean `s(alpha)`) at its last epoch. "
        "Failed jobs take their epochs but add no score. One thin line per seed, a thick line for "
        "the mean over seeds (over the epochs all seeds reached) when there are several; dots "
        "mark batch ends.",
        "",
    ]
    if not co:
        return lines + ["No co-evolution runs with `rounds.json`.", ""]
    curves = {r.label: best_so_far_curve(r) for r in co}
    for t in order_tasks({r.task for r in co}):
        data: dict[str, dict[str, list[tuple[str, Curve]]]] = {}
        for scale in _scales([r for r in co if r.task == t]):
            for m in order_methods({r.method for r in co if r.task == t and r.scale == scale}):
                data.setdefault(scale, {})[m] = [
                    (r.label, curves[r.label]) for r in co
                    if (r.task, r.method, r.scale) == (t, m, scale)
                ]
        name = f"curves_{t}.png"
        plot_curves(t, data, out / name)
        lines += [f"### {t}", "", f"![best score vs epochs, {t}]({name})", ""]
        rows = []
        for r in co:
            if r.task != t:
                continue
            c = curves[r.label]
            ends = ", ".join(fmt_count(e) for e in c.batch_ends)
            rows.append([r.label, r.method, r.scale, len(c.batch_ends), ends,
                         fmt_count(c.total_epochs), fmt_num(c.y[-1] if c.y else math.nan)])
        lines += md_table(
            ["run", "method", "scale", "batches", "batch ends (epochs)", "epochs", "best score"],
            rows,
        )
        lines.append("")
    return lines


# -- alpha searches --------------------------------------------------------------------------
def section_alpha(runs: Sequence[Run], out: Path) -> list[str]:
    """The alpha trials and GP posterior of every evolved candidate, one PNG per run and batch."""
    lines = [
        "## Fusion-ratio searches",
        "",
        "Per evolved candidate: its alpha trials (score s(alpha) = mean task score over the "
        "trial's last epochs; hollow circles: initial design, filled markers: chosen by the "
        "acquisition, numbered in evaluation order), the GP posterior mean ± 2 std of the latent "
        "function on the grid when the search fitted one, and the best alpha (star). Uniform "
        "and fixed searches show points only.",
        "",
    ]
    any_search = False
    for r in runs:
        if not r.coevolution:
            continue
        for entry in sorted(r.rounds, key=lambda e: e.get("batch", 0)):
            cands = [c for c in entry.get("candidates") or [] if c.get("search")]
            if not cands:
                continue
            any_search = True
            b = int(entry.get("batch", 0))
            name = f"alpha_{r.label}_b{b:02d}.png"
            plot_alpha_trials(f"{r.label}: batch {b}", cands, out / name)
            lines += [f"### {r.label}, batch {b}", "", f"![alpha trials]({name})", ""]
            rows = []
            for c in cands:
                s = c["search"]
                trials = s.get("trials") or []
                kinds = sorted({str(t.get("kind")) for t in trials})
                rows.append([
                    c.get("name"), c.get("status"), len(trials), ", ".join(kinds),
                    fmt_num(s.get("best_alpha"), 3), fmt_num(s.get("best_score")),
                    "yes" if s.get("posterior") else "no", fmt_count(s.get("total_epochs")),
                    fmt_num(c.get("score")),
                ])
            lines += md_table(
                ["candidate", "status", "trials", "kinds", "best alpha", "best s(alpha)",
                 "GP posterior", "search epochs", "candidate MTS"],
                rows,
            )
            others = [c for c in entry.get("candidates") or [] if not c.get("search")]
            if others:
                lines += ["", "Without a search: " + "; ".join(
                    f"{c.get('name')} ({c.get('status')}"
                    + (f": {first_line(c.get('error'), 100)}" if c.get("error") else "") + ")"
                    for c in others)]
            lines.append("")
    if not any_search:
        lines += ["No run recorded an alpha search (Eureka, or a single batch).", ""]
    return lines


# -- reward evolution ------------------------------------------------------------------------
def fenced(lang: str, text: str) -> list[str]:
    """``text`` in a fenced code block whose fence is longer than any backtick run inside."""
    longest = max((len(m) for m in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return [fence + lang, *text.rstrip("\n").splitlines(), fence]


def _outcome_rows(run: Run) -> list[list[Any]]:
    rows = []
    for e in sorted(run.rounds, key=lambda e: e.get("batch", 0)):
        failed = [
            f"{c.get('name')} ({c.get('status')}: {first_line(c.get('error'))})"
            for c in e.get("candidates") or []
            if c.get("status") != "ok"
        ]
        rows.append([
            e.get("batch"), e.get("dp_round"), e.get("winner") or DASH,
            fmt_num(e.get("winner_score")), fmt_num(e.get("best_score_before")),
            e.get("outcome") or DASH, "; ".join(failed) or DASH,
        ])
    return rows


def _reward_diffs(run: Run) -> list[str]:
    history = run.summary.get("best_history") or []
    steps: list[dict[str, Any]] = []
    for h in history:
        if steps and steps[-1].get("code") == h.get("code"):
            continue
        steps.append(h)
    if not steps:
        return ["No `best_history` in the summary."]
    texts: list[str | None] = []
    lines: list[str] = []
    for h in steps:
        p = run.resolve(h.get("code"))
        texts.append(p.read_text() if p else None)
        if p is None:
            lines.append(f"- batch {h.get('batch')}: best reward `{h.get('code')}` not found")
    first = steps[0]
    lines += [
        f"Best reward after batch {first.get('batch')} (score {fmt_num(first.get('score'))}): "
        f"`{Path(str(first.get('code'))).name}`.",
        "",
    ]
    if texts[0] is not None:
        lines += ["<details><summary>code</summary>", "", *fenced("python", texts[0]), "",
                  "</details>", ""]
    if len(steps) == 1:
        lines.append("The best reward did not change after that batch.")
    for prev, cur, a, b in zip(steps, steps[1:], texts, texts[1:], strict=False):
        head = (
            f"Batch {prev.get('batch')} → batch {cur.get('batch')}: new best reward "
            f"`{Path(str(cur.get('code'))).name}` (score {fmt_num(prev.get('score'))} → "
            f"{fmt_num(cur.get('score'))})"
        )
        if a is None or b is None:
            lines += [head + ": no diff, a file is missing.", ""]
            continue
        diff = list(difflib.unified_diff(
            a.splitlines(), b.splitlines(),
            fromfile=f"b{int(prev.get('batch', 0)):02d}/{Path(str(prev.get('code'))).name}",
            tofile=f"b{int(cur.get('batch', 0)):02d}/{Path(str(cur.get('code'))).name}",
            lineterm="",
        ))
        if not diff:
            lines += [head + ": identical code.", ""]
            continue
        lines += [head + ":", "", *fenced("diff", "\n".join(diff)), ""]
    return lines


def section_rewards(runs: Sequence[Run]) -> list[str]:
    """Per co-evolution run: the per-batch outcomes and the diffs between consecutive bests."""
    co = [r for r in runs if r.coevolution]
    lines = [
        "## Reward evolution",
        "",
        "Per co-evolution run: each batch's winner and outcome (`rounds.json`), then the unified "
        "diff between consecutive best rewards (`best_history`, repeated entries merged).",
        "",
    ]
    if not co:
        return lines + ["No co-evolution runs.", ""]
    for r in co:
        lines += [f"### {r.label}", ""]
        if r.rounds:
            lines += md_table(
                ["batch", "dp_round", "winner", "winner score", "best before", "outcome",
                 "failed candidates (first line of the error)"],
                _outcome_rows(r),
            )
        else:
            lines.append("No `rounds.json`.")
        lines += [""] + _reward_diffs(r) + [""]
    return lines


# -- the report ------------------------------------------------------------------------------
def write_report(
    runs: Sequence[Run], skipped: Sequence[str], roots: Sequence[str | Path], out: str | Path
) -> Path:
    """Write ``report.md`` and its PNGs into ``out`` for runs already found.

    Args:
        runs: the runs (labelled, as :func:`~roska.report.runs.find_runs` returns them).
        skipped: notes on what was skipped while searching.
        roots: the paths searched (for the header).
        out: the output folder (created if missing).

    Returns:
        The path of the markdown file.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if any(not r.label for r in runs):
        label_runs(runs)
    groups = group_runs(runs)
    lines = section_runs(runs, skipped, [str(p) for p in roots])
    if runs:
        lines += section_mts(runs, groups)
        lines += section_tts(runs, groups)
        lines += section_hns(runs, groups, out)
        if any(r.coevolution for r in runs):
            lines += section_curves(runs, out)
            lines += section_alpha(runs, out)
            lines += section_rewards(runs)
    else:
        lines += ["No finished runs found: nothing to report.", ""]
    md = out / "report.md"
    md.write_text("\n".join(lines).rstrip() + "\n")
    return md


def build_report(paths: Sequence[str | Path], out: str | Path = "report") -> Path:
    """Write ``report.md`` and its PNGs into ``out`` from the runs under ``paths``.

    Args:
        paths: run directories, or folders (e.g. a Hydra multirun sweep) searched recursively
            for directories holding ``summary.json``.
        out: the output folder (created if missing).

    Returns:
        The path of the markdown file.
    """
    runs, skipped = find_runs(paths)
    return write_report(runs, skipped, paths, out)
