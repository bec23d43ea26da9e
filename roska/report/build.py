"""Assembling the markdown report: one function per section, each returning its lines."""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from roska.records import BestEntry
from roska.report.plots import (
    budget_file,
    curve_file,
    curve_runs,
    plot_alpha_trials,
    plot_budget,
    plot_curves,
    plot_hns,
    plot_learning_curves,
)
from roska.report.prereg import find_preregistration, prereg_section
from roska.report.readme import (
    alpha_lines,
    link_prefix,
    probe_lines,
    replacement_lines,
    results_section,
)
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
    MIN_SEEDS,
    REFERENCES,
    SCORES,
    TABLE1_SCORES,
    Groups,
    Paired,
    Score,
    family_note,
    first_line,
    fmt_count,
    fmt_diff,
    fmt_mean_ci,
    fmt_num,
    fmt_p,
    fmt_seconds,
    group_runs,
    hns_table,
    holm_columns,
    holm_verdict,
    md_table,
    mean_ci,
    mean_std,
    paired_test,
    scales,
)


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
        llm = r.summary.llm
        asked = llm.calls > 0
        tokens = (
            f"{fmt_count(llm.prompt_tokens)} + {fmt_count(llm.completion_tokens)}"
            if asked else DASH
        )
        cost = f"${llm.cost_usd:.4f}" if asked and finite(llm.cost_usd) else DASH
        diverged = r.unstable_steps
        rows.append([
            r.label, f"`{r.path}`", r.task, r.method, r.scale, r.seed, fmt_num(r.mts),
            fmt_count(r.tts_epochs), ("≥ " if r.wall_counts_every_process is False else "") + fmt_seconds(r.wall_s),
            DASH if diverged is None else fmt_count(diverged),
            llm.calls if asked else DASH, tokens, cost,
        ])
    lines += md_table(
        ["run", "path", "task", "method", "scale", "seed", "MTS", "TTS epochs", "wall time",
         "diverged copy-steps", "LLM calls", "LLM tokens (prompt + completion)", "LLM cost"],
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
def _score_cell(groups: Groups, key: tuple[str, str, str], score: Score, show_n: bool = True) -> str:
    return fmt_mean_ci(*mean_ci(score(r) for r in groups.get(key, [])), show_n=show_n)


def section_mts(runs: Sequence[Run], groups: Groups) -> list[str]:
    """Table 1: MTS, the final window and the held-out evaluation, mean ± 95% t-interval over
    seeds, per scale."""
    lines = [
        "## MTS and held-out evaluation (Table 1)",
        "",
        "**MTS** is each run's max training success (`summary.json`'s `mts`: the highest "
        "per-epoch mean task score of the final policy's training, an in-sample maximum). "
        "The **final window** is the mean task score of the kept policy's last 10 % of epochs "
        "(at least one) of its last training phase (`final_window`; in records from before it, "
        "computed from the winner's job and its extension). "
        "**Evaluation** is the final policy's mean episode fitness on held-out episodes "
        "(deterministic actions, env seeds no training job used; `eval_score`). Cells are the "
        "mean over seeds ± the half-width of its 95% t-interval; n is the number of seeds, and "
        f"n < {MIN_SEEDS} is marked anecdotal (a single seed has no interval); — means no runs.",
        "",
    ]
    for scale in scales(runs):
        sub = [r for r in runs if r.scale == scale]
        tasks = order_tasks({r.task for r in sub})
        for heading, score in TABLE1_SCORES:
            rows = [
                [m] + [_score_cell(groups, (t, m, scale), score) for t in tasks]
                for m in order_methods({r.method for r in sub})
            ]
            lines += [f"### {heading}, scale={scale}", ""]
            lines += md_table(["method", *tasks], rows) + [""]
    return lines


def section_paired(runs: Sequence[Run], groups: Groups) -> list[str]:
    """Per scale and task: each method minus a reference row, paired by seed, with its test.

    Args:
        runs: the runs.
        groups: ``runs`` by ``(task, method, scale)``.

    Returns:
        The section's lines: per scale a table, a row per task and (method, reference) pair,
        per score the difference's 95% t-interval, its p-value and its Holm-adjusted p-value
        over the table's column (:func:`~roska.report.tables.holm_columns`) and the verdict.
    """
    lines = [
        "## Paired differences",
        "",
        "Per task and scale, each method's score minus the reference's, paired by seed (only "
        "seeds both ran), as mean ± 95% t-interval half-width over the pairs. References: "
        + ", ".join(f"`{r}`" for r in REFERENCES) + ".",
        "",
    ]
    any_rows = False
    for scale in scales(runs):
        sub = [r for r in runs if r.scale == scale]
        names: list[tuple[str, str, str]] = []
        tests: list[list[Paired]] = []
        for t in order_tasks({r.task for r in sub}):
            methods = order_methods({r.method for r in sub if r.task == t})
            for ref in REFERENCES:
                if ref not in methods:
                    continue
                for m in methods:
                    if m == ref:
                        continue
                    names.append((t, m, ref))
                    tests.append([paired_test(groups[(t, m, scale)], groups[(t, ref, scale)],
                                              score) for _, score in SCORES])
        if not tests:
            continue
        any_rows = True
        rows = []
        for (t, m, ref), row, adjusted in zip(names, tests, holm_columns(tests), strict=True):
            cells: list[str] = []
            for test, p_holm in zip(row, adjusted, strict=True):
                cells += [fmt_diff(*test.ci), fmt_p(test.p), fmt_p(p_holm),
                          holm_verdict(test, p_holm, m)]
            rows.append([t, f"{m} − {ref}", *cells])
        headers = ["task", "difference"]
        for h, _ in SCORES:
            headers += [f"{h} (mean ± 95% CI)", f"{h} p", f"{h} p (Holm)", f"{h}: verdict"]
        lines += [f"### scale={scale}", "", family_note(len(rows)), ""]
        lines += md_table(headers, rows) + [""]
    if not any_rows:
        return lines + ["No task has runs of a reference row and another method.", ""]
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
        "the same task and scale (— without Eureka runs); sequential epochs are those of the "
        "final policy's own lineage. MTS and evaluation as in Table 1. Runs whose fitness "
        "validated policies (`fitness=validation`) add the env steps of those rounds "
        "(`validation_frames`), which TTS frames do not count.",
        "",
    ]
    for scale in scales(runs):
        sub = [r for r in runs if r.scale == scale]
        validated = any(r.summary.validation_frames for r in sub)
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
                frames = [_count_cell([r.tts_frames for r in g])]
                if validated:
                    frames.append(_count_cell([r.summary.validation_frames for r in g]))
                rows.append([
                    t, m, len(g), _count_cell([r.tts_epochs for r in g]), *frames, ratio,
                    _count_cell([r.sequential_epochs for r in g]),
                    *(_score_cell(groups, (t, m, scale), score, show_n=False)
                      for _, score in SCORES),
                ])
        lines += [f"### scale={scale}", ""]
        lines += md_table(
            ["task", "method", "n", "TTS epochs", "TTS frames",
             *(["validation frames"] if validated else []), "TTS ratio (Eureka = 1)",
             "sequential epochs", *(h for h, _ in SCORES)],
            rows,
        )
        lines.append("")
    return lines


# -- Fig. 4 ----------------------------------------------------------------------------------
def section_hns(runs: Sequence[Run], groups: Groups, out: Path) -> list[str]:
    """Fig. 4: the HNS table per scale, the bar chart ``hns.png``, and where HNS is undefined."""
    lines = [
        "## HNS (Eq. 11, Fig. 4)",
        "",
        "HNS = (MTS_method − MTS_sparse) / |MTS_human − MTS_sparse|, each MTS the **mean over "
        "seeds** of that task, method and scale (the HNS of the mean MTS, not a mean of per-seed "
        "HNS). 0 is the sparse reward's level and each unit is |MTS_human − MTS_sparse|: the "
        "human reward sits at +1 where it beats the sparse reward, and at −1 where it does not "
        "(listed below the table). A task's HNS is *undefined* where the human − sparse MTS "
        "difference, paired by seed, has a 95% t-interval that includes 0: its denominator is "
        "not resolved from zero, and a ratio to it is noise (also listed below).",
        "",
    ]
    table = hns_table(runs, groups)
    if table.values:
        plot_hns(table.values, out / "hns.png")
        lines += ["![HNS per task and method](hns.png)", ""]
    shown = sorted({*table.values, *table.undefined})
    for scale in shown:
        tasks, rows = table.rows(scale)
        lines += [f"### scale={scale}", ""] + md_table(["method", *tasks], rows) + [""]
    if not shown:
        lines += ["No task has both human and sparse runs at the same scale: no HNS.", ""]
    if table.why:
        lines += [f"- {w}" for w in table.why] + [""]
    return lines


# -- Fig. 5 ----------------------------------------------------------------------------------
def section_curves(runs: Sequence[Run], out: Path) -> list[str]:
    """Fig. 5: ``curves_<task>.png`` per task (panels per scale), and a table of the curves."""
    drawn = curve_runs(runs)
    lines = [
        "## Best score vs. training epochs (Fig. 5)",
        "",
        "For each co-evolution run: the running maximum of the per-epoch task score of every "
        "policy the run trained, against the cumulative epochs of its jobs in execution order "
        "(batch by batch; within a batch the candidates by index, although they may have trained "
        "in parallel, then the winner's extension). SC-BO/uniform searches keep per-epoch "
        "records only for the best alpha's trial and the post-training, so each other trial "
        "counts its epochs and adds its score (the window mean `s(alpha)`) at its last epoch. "
        "Failed jobs take their epochs but add no score. Single-policy baselines (sparse, human "
        "and their budget-matched versions; dashed, no batch ends) show the running maximum of "
        "their one job's per-epoch task score on the same axes. One thin line per seed, a thick "
        "line for the mean over seeds (over the epochs all seeds reached) when there are "
        "several; dots mark batch ends.",
        "",
    ]
    if not drawn:
        return lines + ["No runs with job records (`rounds.json`, `jobs/`).", ""]
    curves = {r.label: best_so_far_curve(r) for r in drawn}
    baselines = {r.method for r in drawn if not r.coevolution}
    for t in order_tasks({r.task for r in drawn}):
        data: dict[str, dict[str, list[tuple[str, Curve]]]] = {}
        for scale in scales([r for r in drawn if r.task == t]):
            for m in order_methods({r.method for r in drawn if r.task == t and r.scale == scale}):
                data.setdefault(scale, {})[m] = [
                    (r.label, curves[r.label]) for r in drawn
                    if (r.task, r.method, r.scale) == (t, m, scale)
                ]
        name = curve_file(t)
        plot_curves(t, data, out / name, baselines=baselines)
        lines += [f"### {t}", "", f"![best score vs epochs, {t}]({name})", ""]
        rows = []
        for r in drawn:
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


# -- matched budgets -------------------------------------------------------------------------
def budget_figures(runs: Sequence[Run]) -> list[tuple[str, str]]:
    """``(task, scale)`` of every matched-budget figure (every task and scale with runs)."""
    return [(t, scale) for scale in scales(runs)
            for t in order_tasks({r.task for r in runs if r.scale == scale})]


def draw_budget(runs: Sequence[Run], groups: Groups, task: str, scale: str, out: Path) -> str:
    """Draw the matched-budget figure of ``task`` at ``scale`` into ``out``; its file name."""
    sub = [r for r in runs if r.scale == scale and r.task == task]
    points = {
        m: [{"tts_epochs": r.tts_epochs, "sequential_epochs": r.sequential_epochs,
             "mts": r.mts, "eval_score": r.eval_score}
            for r in sorted(groups[(task, m, scale)], key=lambda r: (r.seed, r.label))]
        for m in order_methods({r.method for r in sub})
    }
    name = budget_file(task, scale)
    plot_budget(f"{task}, scale={scale}: score against training budget", points, out / name,
                baselines={r.method for r in sub if not r.coevolution})
    return name


def section_budget(runs: Sequence[Run], groups: Groups, out: Path) -> list[str]:
    """Matched budgets: ``budget_<task>_<scale>.png``, MTS and evaluation against budgets."""
    lines = [
        "## Score against training budget (matched baselines)",
        "",
        "Per task and scale: each method's MTS (top) and held-out evaluation (bottom) against "
        "its TTS epochs (left: every epoch the run trained) and the sequential epochs of its "
        "final policy (right: `sequential_epochs`, the policy's own lineage). One marker per "
        "method at the mean over seeds with the 95% t-interval of the score; faint points are "
        "the seeds; squares are single-policy baselines (the budget-matched `*_seq` / `*_tts` "
        "rows train as long as ROSKA's final policy / ROSKA's whole TTS). An axis spanning more "
        "than 10x is logarithmic.",
        "",
    ]
    for t, scale in budget_figures(runs):
        name = draw_budget(runs, groups, t, scale, out)
        lines += [f"### {t}, scale={scale}", "", f"![score vs budget, {t}, scale={scale}]({name})",
                  ""]
    return lines


# -- learning curves of single-policy runs ----------------------------------------------------
#: epochs per point of the learning curves
LEARNING_WINDOW = 50


def learning_points(run: Run) -> list[tuple[int, float]]:
    """``(epoch, task score)`` of a single-policy run's one job (empty if it has not one)."""
    if run.coevolution or len(run.jobs) != 1:
        return []
    (job,) = run.jobs.values()
    return [(int(r["epoch"]), float(r["task_score"])) for r in job.records
            if finite(r.get("task_score")) and r.get("epoch") is not None]


def section_learning(runs: Sequence[Run], out: Path) -> list[str]:
    """Per task: ``learning_<task>.png``, the single-policy runs' mean task score per
    :data:`LEARNING_WINDOW` epochs (how the study's budgets were chosen), and its table."""
    single = [(r, learning_points(r)) for r in runs]
    single = [(r, p) for r, p in single if len(p) >= LEARNING_WINDOW]
    if not single:
        return []
    w = LEARNING_WINDOW
    lines = [
        "## Learning curves of single-policy runs",
        "",
        f"The mean of the per-epoch task score over each {w} epochs of a baseline's one "
        "training job (not a running maximum: where the policy is, not its best epoch).",
        "",
    ]
    for t in order_tasks({r.task for r, _ in single}):
        these = [(r.label, p) for r, p in single if r.task == t]
        name = f"learning_{t}.png"
        plot_learning_curves(t, these, out / name, w)
        lines += [f"### {t}", "", f"![learning curves, {t}]({name})", ""]
        rows = []
        for label, points in these:
            marks = [(points[i + w - 1][0] + 1, sum(s for _, s in points[i:i + w]) / w)
                     for i in range(0, len(points) - w + 1, w)]
            rows.append([label, ", ".join(f"{e}: {fmt_num(v)}" for e, v in marks)])
        lines += md_table(["run", f"epochs: mean task score of the {w} epochs before"], rows)
        lines.append("")
    return lines


# -- alpha searches --------------------------------------------------------------------------
def section_alpha(runs: Sequence[Run], out: Path) -> list[str]:
    """The alpha trials and GP posterior of every evolved candidate, one PNG per run and batch.

    Args:
        runs: the runs (co-evolution runs' ``rounds.json`` are read).
        out: the folder the PNGs go to.

    Returns:
        The section's lines: per run and batch with a search, its figure (when a candidate
        tried more than one alpha) and a table of its candidates' searches.
    """
    lines = [
        "## Fusion-ratio searches",
        "",
        "Per evolved candidate: its alpha trials (score s(alpha) = mean task score over the "
        "trial's last epochs; hollow circles: initial design, filled markers: chosen by the "
        "acquisition, numbered in evaluation order), the GP posterior mean ± 2 std of the latent "
        "function on the grid when the search fitted one, and the best alpha (star). Uniform "
        "searches show points only; a batch whose candidates tried one alpha each (a fixed "
        "ratio) has its table and no plot.",
        "",
    ]
    for scale in scales(runs):
        lines += alpha_lines(runs, scale, "###")
        lines += replacement_lines(runs, scale, "###")
        lines += probe_lines(runs, scale, "###")
    any_search = False
    for r in runs:
        if not r.coevolution:
            continue
        for entry in sorted(r.rounds, key=lambda e: e.batch):
            searched = [(c, c.search) for c in entry.candidates if c.search is not None]
            if not searched:
                continue
            any_search = True
            b = entry.batch
            lines += [f"### {r.label}, batch {b}", ""]
            if any(len(s.trials) > 1 for _, s in searched):
                name = f"alpha_{r.label}_b{b:02d}.png"
                plot_alpha_trials(f"{r.label}: batch {b}", [c for c, _ in searched], out / name)
                lines += [f"![alpha trials]({name})", ""]
            rows: list[list[Any]] = []
            for c, s in searched:
                kinds = sorted({str(t.kind) for t in s.trials})
                rows.append([
                    c.name, c.status, len(s.trials), ", ".join(kinds),
                    fmt_num(s.best_alpha, 3), fmt_num(s.best_score),
                    "yes" if s.posterior else "no", fmt_count(s.total_epochs),
                    fmt_num(c.score),
                ])
            lines += md_table(
                ["candidate", "status", "trials", "kinds", "best alpha", "best s(alpha)",
                 "GP posterior", "search epochs", "candidate MTS"],
                rows,
            )
            others = [c for c in entry.candidates if c.search is None]
            if others:
                lines += ["", "Without a search: " + "; ".join(
                    f"{c.name} ({c.status}"
                    + (f": {first_line(c.error, 100)}" if c.error else "") + ")"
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
    for e in sorted(run.rounds, key=lambda e: e.batch):
        failed = [
            f"{c.name} ({c.status}: {first_line(c.error)})"
            for c in e.candidates
            if c.status != "ok"
        ]
        rows.append([
            e.batch, e.dp_round, e.winner or DASH,
            fmt_num(e.winner_score), fmt_num(e.best_score_before),
            e.outcome or DASH, "; ".join(failed) or DASH,
        ])
    return rows


def _reward_diffs(run: Run) -> list[str]:
    history = run.summary.best_history
    steps: list[BestEntry] = []
    for h in history:
        if steps and steps[-1].code == h.code:
            continue
        steps.append(h)
    if not steps:
        return ["No `best_history` in the summary."]
    texts: list[str | None] = []
    lines: list[str] = []
    for h in steps:
        p = run.resolve(h.code)
        texts.append(p.read_text() if p else None)
        if p is None:
            lines.append(f"- batch {h.batch}: best reward `{h.code or h.reward}` not found")
    first = steps[0]
    lines += [
        f"Best reward after batch {first.batch} (score {fmt_num(first.score)}): "
        f"`{Path(str(first.code)).name if first.code else first.reward}`.",
        "",
    ]
    if texts[0] is not None:
        lines += ["<details><summary>code</summary>", "", *fenced("python", texts[0]), "",
                  "</details>", ""]
    if len(steps) == 1:
        lines.append("The best reward did not change after that batch.")
    for prev, cur, a, b in zip(steps, steps[1:], texts, texts[1:], strict=False):
        head = (
            f"Batch {prev.batch} → batch {cur.batch}: new best reward "
            f"`{Path(str(cur.code)).name}` (score {fmt_num(prev.score)} → "
            f"{fmt_num(cur.score)})"
        )
        if a is None or b is None:
            lines += [head + ": no diff, a file is missing.", ""]
            continue
        diff = list(difflib.unified_diff(
            a.splitlines(), b.splitlines(),
            fromfile=f"b{prev.batch:02d}/{Path(str(prev.code)).name}",
            tofile=f"b{cur.batch:02d}/{Path(str(cur.code)).name}",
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
#: frames of a policy video kept in the report's GIF strip, and their width in pixels
GIF_FRAMES, GIF_WIDTH = 24, 240


def _gif_from_video(video: Path, gif: Path) -> bool:
    """A short GIF of ``video`` (:data:`GIF_FRAMES` evenly spaced frames, :data:`GIF_WIDTH`
    wide); ``False`` when the video cannot be read (no ffmpeg reader installed, a bad file)."""
    try:
        import imageio.v2 as imageio  # optional: the video extra

        frames = list(imageio.mimread(video, memtest=False))
        if not frames:
            return False
        picks = np.linspace(0, len(frames) - 1, min(GIF_FRAMES, len(frames))).round().astype(int)
        step = max(1, frames[0].shape[1] // GIF_WIDTH)
        imageio.mimsave(gif, [frames[i][::step, ::step] for i in picks], duration=0.1, loop=0)
        return True
    except Exception:  # noqa: BLE001 - a report never fails on a video
        return False


def section_videos(runs: Sequence[Run], out: Path) -> list[str]:
    """The best policy of each run that has a video (``python -m roska.play RUN --video
    RUN/<name>.mp4``, in the run directory or ``best/``): a GIF strip of it, or a link."""
    lines: list[str] = []
    for r in runs:
        videos = sorted([*r.path.glob("*.mp4"), *(r.path / "best").glob("*.mp4")])
        if not videos:
            continue
        if not lines:
            lines += ["## The best policies", ""]
        gif = out / f"policy_{r.label}.gif"
        if _gif_from_video(videos[0], gif):
            lines += [f"![{r.label}: best policy ({videos[0].name})]({gif.name})", ""]
        else:
            lines += [f"{r.label}: [{videos[0].name}]({videos[0]})", ""]
    return lines


def write_report(
    runs: Sequence[Run],
    skipped: Sequence[str],
    roots: Sequence[str | Path],
    out: str | Path,
    readme: str | Path | None = None,
    figures_at: str | Path | None = None,
) -> Path:
    """Write ``report.md``, ``results.md`` and their PNGs into ``out`` for runs already found.

    Where a root holds ``preregistration.json``, ``report.md`` and ``results.md`` start with
    its section (:func:`~roska.report.prereg.prereg_section`) and a line saying everything
    below it is exploratory; what follows is the report as it is without one.

    Args:
        runs: the runs (labelled, as :func:`~roska.report.runs.find_runs` returns them).
        skipped: notes on what was skipped while searching.
        roots: the paths searched (for the header; each is where a
            ``preregistration.json`` is looked for).
        out: the output folder (created if missing).
        readme: the README that ``results.md`` is for: its figure links are then relative to
            the README's folder (``None``: to ``out``).
        figures_at: where ``results.md``'s figure links point (default ``out``; ``--check``
            writes into a temporary ``out`` and links to the figures' committed folder).

    Returns:
        The path of the markdown file.

    Raises:
        PreregError: a root holds a bad ``preregistration.json``, or the roots more than one
            (:func:`~roska.report.prereg.find_preregistration`); nothing is written.
    """
    prereg = find_preregistration(roots)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if any(not r.label for r in runs):
        label_runs(runs)
    groups = group_runs(runs)
    lines = section_runs(runs, skipped, [str(p) for p in roots])
    if runs:
        lines += section_mts(runs, groups)
        lines += section_paired(runs, groups)
        lines += section_tts(runs, groups)
        lines += section_hns(runs, groups, out)
        lines += section_budget(runs, groups, out)
        lines += section_videos(runs, out)
        if curve_runs(runs):
            lines += section_curves(runs, out)
        lines += section_learning(runs, out)
        if any(r.coevolution for r in runs):
            lines += section_alpha(runs, out)
            lines += section_rewards(runs)
    else:
        lines += ["No finished runs found: nothing to report.", ""]
    if prereg is not None:
        lines = prereg_section(prereg, runs, groups, out, "#") + lines
    md = out / "report.md"
    md.write_text("\n".join(lines).rstrip() + "\n")
    links = link_prefix(Path(figures_at or out), None if readme is None else Path(readme))
    section = results_section(runs, groups, links)
    if prereg is not None:  # links relative to the README's folder, as the figures' are
        at = out if readme is None else Path(readme).parent
        section = prereg_section(prereg, runs, groups, at, "###") + section
    (out / "results.md").write_text("\n".join(section) + "\n")
    return md


def build_report(
    paths: Sequence[str | Path], out: str | Path = "report", readme: str | Path | None = None
) -> Path:
    """Write ``report.md``, ``results.md`` and their PNGs into ``out`` from the runs under
    ``paths``.

    Args:
        paths: run directories, or folders (e.g. a Hydra multirun sweep) searched recursively
            for directories holding ``summary.json``.
        out: the output folder (created if missing).
        readme: the README ``results.md`` is for (see :func:`write_report`).

    Returns:
        The path of the markdown file.
    """
    runs, skipped = find_runs(paths)
    return write_report(runs, skipped, paths, out, readme)
