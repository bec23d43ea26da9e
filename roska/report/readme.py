"""The README's results section: compact tables, paired verdicts and findings from the records.

:func:`results_section` is a pure function of the runs' records (no dates, no absolute paths,
no timings of the report itself, sorted orders, fixed float formats): the same records give
byte-identical text, so ``python -m roska.report RUNS --check README.md`` can tell whether the
README's section still says what the records say. The section sits between the lines
:data:`BEGIN` and :data:`END` of the README; :func:`splice` puts it there.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Sequence
from pathlib import Path

from roska.report.plots import budget_file, curve_file, curve_runs
from roska.report.runs import (
    Run,
    base_method,
    finite,
    is_matched_baseline,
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
    alpha_table,
    by_seed,
    family_note,
    fmt_count,
    fmt_diff,
    fmt_mean_ci,
    fmt_p,
    fmt_seconds,
    hns_table,
    holm_columns,
    holm_verdict,
    md_table,
    mean_ci,
    mean_std,
    paired_test,
    probe_table,
    replacement_table,
)

#: The README line after which the generated section starts.
BEGIN = "<!-- roska.report results: begin -->"
#: The README line before which the generated section ends.
END = "<!-- roska.report results: end -->"
#: Rows whose fusion ratio is fixed instead of searched, a variant per ``method.alpha``: Table
#: 2's rows. ROSKA is compared with :data:`~roska.report.tables.REFERENCES` first, then with
#: each of these, then with every budget-matched baseline present.
FIXED_RATIO_ROWS = ("roska_fixed",)
#: Other paired comparisons, after ROSKA's: its control without reward revisions against
#: Eureka (what policy evolution gains without the designer's revisions).
CONTROLS = (("roska_frozen", "eureka"),)
#: Rows that change one budget of ROSKA's (the probes of ``results/cpu2/PREREGISTRATION.md``:
#: batch 0 trained for T_eureka, SC-BO's evaluations 4x longer), each compared with ROSKA:
#: ``<probe> − roska``, after the controls.
PROBES = ("roska_tinit_eureka", "roska_bo4x")
#: Names of rows in sentences.
DISPLAY = {"roska": "ROSKA", "eureka": "Eureka"}
#: Table 2's rows besides the fixed ratios, with what they search.
TABLE2_OTHERS = (("roska_u", "roska_u (uniform)"), ("roska", "roska (SC-BO)"))
#: Table 3's reduced-budget rows (its other rows: eureka and roska).
TTS_ROWS = ("roska_tts074", "roska_tts056")


class ReadmeError(ValueError):
    """A README without exactly one pair of :data:`BEGIN` / :data:`END` marker lines."""


def display(method: str) -> str:
    """``method``'s name in sentences (``ROSKA``, ``Eureka``; else the report name)."""
    return DISPLAY.get(method, method)


def _cell(groups: Groups, key: tuple[str, str, str], score: Score) -> str:
    return fmt_mean_ci(*mean_ci(score(r) for r in by_seed(groups.get(key, []))))


def comparisons(methods: Sequence[str]) -> list[tuple[str, str]]:
    """The paired comparisons of one task: ROSKA minus Eureka, roska_frozen, each fixed-ratio
    variant and each matched baseline (those of ``methods``, in table order), then
    :data:`CONTROLS`, then each of :data:`PROBES` minus ROSKA.

    >>> comparisons(["roska_bo4x", "eureka", "roska", "human_tts", "roska_frozen"])
    [('roska', 'eureka'), ('roska', 'roska_frozen'), ('roska', 'human_tts'), \
('roska_frozen', 'eureka'), ('roska_bo4x', 'roska')]
    """
    pairs = []
    if "roska" in methods:
        refs = [m for m in REFERENCES if m in methods]
        refs += [m for m in order_methods(methods) if base_method(m) in FIXED_RATIO_ROWS]
        refs += [m for m in order_methods(methods) if is_matched_baseline(m)]
        pairs = [("roska", ref) for ref in refs]
    pairs += [(a, b) for a, b in CONTROLS if a in methods and b in methods]
    return pairs + [(p, "roska") for p in PROBES if p in methods and "roska" in methods]


def _score_table(
    groups: Groups, rows: Sequence[tuple[str, str]], tasks: Sequence[str], scale: str,
    scores: Sequence[tuple[str, Score]] = SCORES,
) -> list[str]:
    """Rows ``(method, shown name)`` by columns ``<task> <score>``, mean ± 95% CI (n)."""
    headers = ["method"] + [f"{t} {h}" for t in tasks for h, _ in scores]
    body = [
        [shown] + [_cell(groups, (t, m, scale), score) for t in tasks for _, score in scores]
        for m, shown in rows
    ]
    return md_table(headers, body)


def _paired_block(
    groups: Groups, sub: Sequence[Run], scale: str
) -> tuple[list[str], list[str]]:
    """The paired-differences table and the findings bullets of one scale.

    Args:
        groups: the runs by ``(task, method, scale)``.
        sub: the runs of this scale.
        scale: the scale.

    Returns:
        ``(table lines, findings)``: a row per task and :func:`comparisons` pair, each score's
        :func:`~roska.report.tables.paired_test`, its p-value Holm-adjusted over the table's
        column (:func:`~roska.report.tables.holm_columns`) and
        :func:`~roska.report.tables.holm_verdict`; no table and one sentence when nothing is
        compared.
    """
    names: list[tuple[str, str, str]] = []
    tests: list[list[Paired]] = []
    for t in order_tasks({r.task for r in sub}):
        methods = order_methods({r.method for r in sub if r.task == t})
        for a, b in comparisons(methods):
            names.append((t, a, b))
            tests.append([paired_test(groups.get((t, a, scale), []),
                                      groups.get((t, b, scale), []), score)
                          for _, score in SCORES])
    if not tests:
        return [], ["No task has ROSKA runs and runs of Eureka, roska_frozen or a matched "
                    "baseline at this scale: nothing to compare."]
    rows: list[list[str]] = []
    findings: list[str] = []
    for (t, a, b), row, adjusted in zip(names, tests, holm_columns(tests), strict=True):
        cells: list[str] = []
        words: list[str] = []
        for (heading, _), test, p_holm in zip(SCORES, row, adjusted, strict=True):
            diff, word = fmt_diff(*test.ci), holm_verdict(test, p_holm, display(a))
            cells += [diff, fmt_p(test.p), fmt_p(p_holm), word]
            if not test.n:
                words.append(f"{heading}: {word}")
            elif finite(test.p):
                words.append(f"{heading} {diff}, p (Holm) {fmt_p(p_holm)}: {word}")
            else:
                words.append(f"{heading} {diff}: {word}")
        rows.append([t, f"{a} − {b}", *cells])
        findings.append(f"{t}: {display(a)} − {display(b)} " + "; ".join(words) + ".")
    headers = ["task", "difference"]
    for h, _ in SCORES:
        headers += [f"{h} (mean ± 95% CI)", f"{h} p", f"{h} p (Holm)", f"{h}: verdict"]
    return md_table(headers, rows), findings


def _table2(groups: Groups, sub: Sequence[Run], scale: str) -> list[str]:
    methods = order_methods({r.method for r in sub})
    fixed = [m for m in methods if base_method(m) in FIXED_RATIO_ROWS]
    if not fixed:
        return []
    rows = [(m, m) for m in fixed] + [(m, shown) for m, shown in TABLE2_OTHERS if m in methods]
    return [
        "#### Table 2: fixed fusion ratios",
        "",
        "`roska_fixed` runs grouped by their `method.alpha` (the share of theta_best in the "
        "fused start), next to the searched ratio; cells as in Table 1.",
        "",
        *_score_table(groups, rows, order_tasks({r.task for r in sub}), scale),
        "",
    ]


def _table3(groups: Groups, sub: Sequence[Run], scale: str) -> list[str]:
    methods = order_methods({r.method for r in sub})
    if not any(base_method(m) in TTS_ROWS for m in methods):
        return []
    shown = [m for m in methods
             if m in ("eureka", "roska") or base_method(m) in TTS_ROWS]
    rows = []
    for t in order_tasks({r.task for r in sub}):
        ref = by_seed(groups.get((t, "eureka", scale), []))
        eureka, _, n_eu = mean_std(r.tts_epochs for r in ref)
        for m in shown:
            g = by_seed(groups.get((t, m, scale), []))
            if not g:
                continue
            epochs, _, _ = mean_std(r.tts_epochs for r in g)
            ratio = f"{epochs / eureka:.2f}" if n_eu and eureka > 0 and finite(epochs) else DASH
            rows.append([t, m, len(g), fmt_count(epochs), ratio,
                         *(_cell(groups, (t, m, scale), score) for _, score in SCORES)])
    return [
        "#### Table 3: TTS against Eureka's",
        "",
        "Mean TTS epochs over seeds and their ratio to Eureka's mean for the task; scores as "
        "in Table 1.",
        "",
        *md_table(["task", "method", "n", "TTS epochs", "TTS ratio (Eureka = 1)",
                   *(h for h, _ in SCORES)], rows),
        "",
    ]


def _hns(runs: Sequence[Run], groups: Groups, scale: str) -> list[str]:
    table = hns_table(runs, groups)
    notes = [w for w in table.why if f"(scale={scale})" in w]
    if scale not in table.values and scale not in table.undefined:
        return []
    tasks, rows = table.rows(scale)
    return [
        "#### HNS",
        "",
        "HNS = (MTS − MTS_sparse) / |MTS_human − MTS_sparse| of the mean MTS over seeds "
        "(Eq. 11): 0 is the sparse reward's level, ±1 the human reward's. A task's HNS is "
        "*undefined* where the human − sparse MTS difference, paired by seed, has a 95% "
        "interval that includes 0 (the denominator is not resolved from zero).",
        "",
        *md_table(["method", *tasks], rows),
        "",
        *[f"- {w}" for w in notes],
        *([""] if notes else []),
    ]


def _titled_table(title: str, scale: str, level: str, text: str, headers: Sequence[str],
                  rows: Sequence[Sequence[str]]) -> list[str]:
    """A heading (with the scale where ``level`` is ``###``), a paragraph and a table; no lines
    without rows."""
    if not rows:
        return []
    return [f"{level} {title}" + (f", scale={scale}" if level == "###" else ""), "", text, "",
            *md_table(headers, rows), ""]


def replacement_lines(runs: Sequence[Run], scale: str, level: str = "####") -> list[str]:
    """The table of theta_best's replacements (:func:`~roska.report.tables.replacement_table`).

    Args:
        runs: the runs.
        scale: the scale tabulated.
        level: the markdown heading level of its title (``###`` adds the scale to it).

    Returns:
        The lines (none when no row of this scale compares its later batches with V).
    """
    headers, rows = replacement_table(runs, scale)
    return _titled_table(
        "Replacements of theta_best", scale, level,
        "Batches after the first whose winner beat V (the best fitness before it), over every "
        "seed; the margin is (winner's fitness − V) in the winner's standard error (below 1 or "
        "2: within what one fitness's noise makes); the kept epoch is where, in the winner's "
        "job (its chosen trial's epochs, then its training after it), the state its fitness "
        "scored lies.", headers, rows)


def probe_lines(runs: Sequence[Run], scale: str, level: str = "####") -> list[str]:
    """The table of the probes against ROSKA (:func:`~roska.report.tables.probe_table`).

    Args:
        runs: the runs.
        scale: the scale tabulated.
        level: the markdown heading level of its title (``###`` adds the scale to it).

    Returns:
        The lines (none when no probe row of :data:`PROBES` has seeds ROSKA also ran).
    """
    headers, rows = probe_table(runs, scale, PROBES)
    return _titled_table(
        "Probes against ROSKA", scale, level,
        "Each probe changes one budget of ROSKA's row (`roska_tinit_eureka`: batch 0 trained "
        "for T_eureka; `roska_bo4x`: every alpha evaluation 4x T_BO), compared on the seeds "
        "both ran: V after each batch (mean over those seeds), the alphas every evolved "
        "candidate chose (median, range, share in the official runs' 0.34–0.8), and how "
        "often batch 0 picked ROSKA's reward. Their held-out differences are in the paired "
        "table.", headers, rows)


def alpha_lines(runs: Sequence[Run], scale: str, level: str = "####") -> list[str]:
    """The table of the alphas chosen per batch (:func:`~roska.report.tables.alpha_table`).

    Args:
        runs: the runs.
        scale: the scale tabulated.
        level: the markdown heading level of its title (``###`` adds the scale to it).

    Returns:
        The lines (none when no row of this scale searched a fusion ratio).
    """
    headers, rows, fixed = alpha_table(runs, scale)
    lines = _titled_table(
        "Alphas chosen per batch", scale, level,
        "The batch winner's chosen fusion ratio (its candidate's `search.best_alpha`), mean over "
        "seeds, and in parentheses the range of the chosen alphas of every candidate of that "
        "batch in every seed (batch 0 trains from scratch).", headers, rows)
    if lines and fixed:
        lines += ["One alpha per candidate, not tabulated: " + ", ".join(fixed) + ".", ""]
    return lines


def _hours(runs: Sequence[Run]) -> str:
    total = sum(r.wall_s for r in by_seed(runs) if finite(r.wall_s))
    return f"{total / 3600:.2f} h"


def _cost(sub: Sequence[Run]) -> list[str]:
    lines = ["#### Cost", "",
             "Wall time per run (`summary.json`'s `run_wall_s`: every process of a resumed run; "
             "in records from before it, `wall_s`: the last process's), by method over all "
             "tasks:", ""]
    for m in order_methods({r.method for r in sub}):
        g = by_seed([r for r in sub if r.method == m])
        mean, _, _ = mean_std(r.wall_s for r in g)
        runs = "1 run" if len(g) == 1 else f"{len(g)} runs"
        lines.append(f"- {m}: {runs}, {fmt_seconds(mean)} per run on average, "
                     f"{_hours(g)} in all")
    lines += [f"- all {len(sub)} runs: {_hours(sub)}", ""]
    low = [r for r in by_seed(sub) if r.wall_counts_every_process is False]
    if low:
        names = ", ".join(f"{r.task} {r.method} seed {r.seed}" for r in low)
        lines += [f"Resumed from a directory written before `run_wall_s` (their time is "
                  f"the last process's, a lower bound): {names}.", ""]
    return lines


def _diverged(sub: Sequence[Run]) -> list[str]:
    counted = [(n, r) for r in sub if (n := r.unstable_steps) is not None]
    if not counted:
        return []
    total = sum(n for n, _ in counted)
    most, worst = max(counted, key=lambda x: (x[0], x[1].task, x[1].method, x[1].seed))
    line = (f"Copies whose velocity left the task's `max_qvel` or that MuJoCo flagged "
            f"(reset and scored 0): {fmt_count(total)} copy-steps in the "
            f"recorded epochs of the {len(counted)} runs that count them")
    if most:
        line += (f"; most in one run: {fmt_count(most)} "
                 f"({worst.task} / {worst.method} / seed {worst.seed})")
    return ["#### Diverged simulations", "", line + ".", ""]


def _figures(runs: Sequence[Run], sub: Sequence[Run], scale: str, links: str) -> list[str]:
    drawn = {r.task for r in curve_runs(runs) if r.scale == scale}
    lines = ["#### Figures", "",
             "Fig. 5: best task score so far against cumulative training epochs (co-evolution "
             "runs solid, single-policy baselines dashed). Matched budgets: MTS and held-out "
             "evaluation against TTS epochs and the final policy's sequential epochs (mean over "
             "seeds ± 95% CI, faint points per seed).", ""]
    for t in order_tasks({r.task for r in sub}):
        if t in drawn:
            lines += [f"![{t}: best score vs epochs (Fig. 5)]({links}{curve_file(t)})", ""]
        lines += [f"![{t}, scale={scale}: score vs training budget]({links}"
                  f"{budget_file(t, scale)})", ""]
    return lines


def results_section(runs: Sequence[Run], groups: Groups, links: str = "") -> list[str]:
    """The README's results section, as lines (a pure function of the records).

    Args:
        runs: the runs, labelled.
        groups: the runs by ``(task, method, scale)``.
        links: what every figure link starts with (the folder of the figures relative to the
            markdown file's, with a trailing ``/``; empty for the same folder).

    Returns:
        The lines: per scale, its findings, Table 1, the paired differences, Table 2 and 3
        where such runs exist, HNS where human and sparse runs exist, the cost per method and
        the figures.
    """
    if not runs:
        return ["No finished runs: no results."]
    lines = [
        f"Generated by `python -m roska.report` from the records of {len(runs)} finished "
        f"runs ({_hours(runs)} of wall time in all); do not edit between the markers: "
        "`--readme PAGE` rewrites this section and `--check PAGE` compares it with "
        "the records. **MTS** is the highest per-epoch mean task score of the final policy's "
        "training (in-sample); **held-out evaluation** is the final policy's mean fitness on "
        "episodes no training job saw (the primary endpoint). Cells are the mean over seeds ± "
        f"the half-width of its 95% t-interval (n seeds; n < {MIN_SEEDS} marked anecdotal). "
        "Paired differences pair runs by seed (only seeds both ran); a verdict other than *no "
        "difference resolved* means the paired t-test's p-value, Holm-adjusted over its "
        "table's column, is below 0.05 (an unadjusted p below 0.05 is an interval that "
        "excludes 0).",
        "",
    ]
    for scale in sorted({r.scale for r in runs}):
        sub = by_seed([r for r in runs if r.scale == scale])
        tasks = order_tasks({r.task for r in sub})
        methods = order_methods({r.method for r in sub})
        seeds = ", ".join(str(s) for s in sorted({r.seed for r in sub}))
        table, findings = _paired_block(groups, sub, scale)
        lines += [
            f"### scale={scale}",
            "",
            f"{len(sub)} runs: tasks {', '.join(tasks)}; {len(methods)} methods; seeds {seeds}.",
            "",
            "#### Findings",
            "",
            *[f"- {f}" for f in findings],
            "",
            "#### Table 1: MTS, final window and held-out evaluation",
            "",
            "The **final window** is the mean task score of the kept policy's last 10 % of "
            "epochs (at least one) of its last training phase: where its training ended, "
            "beside the maximum that MTS takes.",
            "",
            *_score_table(groups, [(m, m) for m in methods], tasks, scale, TABLE1_SCORES),
            "",
        ]
        if table:
            lines += [
                "#### Paired differences",
                "",
                "ROSKA minus Eureka, minus its control without reward revisions "
                "(`roska_frozen`: where the gain comes from) and minus each budget-matched "
                "baseline, per task; then `roska_frozen` minus Eureka (what the policy "
                "evolution gains without the designer's revisions). "
                + family_note(len(table) - 2),
                "",
                *table,
                "",
            ]
        lines += _table2(groups, sub, scale)
        lines += alpha_lines(sub, scale)
        lines += replacement_lines(sub, scale)
        lines += probe_lines(sub, scale)
        lines += _table3(groups, sub, scale)
        lines += _hns(runs, groups, scale)
        lines += _cost(sub)
        lines += _diverged(sub)
        lines += _figures(runs, sub, scale, links)
    while lines and not lines[-1]:
        lines.pop()
    return lines


def link_prefix(figures: Path, readme: Path | None) -> str:
    """How the section's figure links start: ``figures`` relative to ``readme``'s folder.

    Args:
        figures: the folder the figures are written to.
        readme: the README the section goes into; ``None``: the section sits next to the
            figures (``results.md`` in the output folder), and links are bare file names.
    """
    if readme is None:
        return ""
    # abspath, not resolve: docs/results links to ../results, and the page's links go through it
    rel = os.path.relpath(os.path.abspath(figures), os.path.dirname(os.path.abspath(readme)))
    rel = Path(rel).as_posix()
    return "" if rel == "." else rel.rstrip("/") + "/"


def splice(text: str, section: str, name: str = "README.md") -> str:
    """``text`` with the lines between its :data:`BEGIN` and :data:`END` lines replaced.

    Args:
        text: the README's text.
        section: the new section (ends with a newline, or is empty).
        name: the README's name in the error.

    Raises:
        ReadmeError: unless ``text`` has exactly one :data:`BEGIN` line and, after it, exactly
            one :data:`END` line.
    """
    lines = text.splitlines(keepends=True)
    begins = [i for i, line in enumerate(lines) if line.strip() == BEGIN]
    ends = [i for i, line in enumerate(lines) if line.strip() == END]
    if len(begins) != 1 or len(ends) != 1 or ends[0] < begins[0]:
        raise ReadmeError(
            f"{name}: needs one line `{BEGIN}` and, below it, one line `{END}` around the "
            f"results section (found {len(begins)} and {len(ends)})"
        )
    head = "".join(lines[: begins[0] + 1])
    if not head.endswith("\n"):
        head += "\n"
    return head + section + "".join(lines[ends[0]:])


def readme_diff(readme: Path, section: str) -> list[str]:
    """The unified diff from ``readme`` to ``readme`` with ``section`` spliced in (empty if
    they are equal).

    Raises:
        ReadmeError: ``readme`` has no markers (see :func:`splice`).
    """
    old = readme.read_text()
    new = splice(old, section, readme.name)
    if new == old:
        return []
    return list(difflib.unified_diff(
        old.splitlines(keepends=True), new.splitlines(keepends=True),
        fromfile=f"{readme.name} (as it is)", tofile=f"{readme.name} (from the records)",
    ))


def write_readme(readme: Path, section: str) -> bool:
    """Rewrite ``readme``'s section in place; whether its text changed.

    Raises:
        ReadmeError: ``readme`` has no markers (see :func:`splice`); nothing is written.
    """
    old = readme.read_text()
    new = splice(old, section, readme.name)
    if new != old:
        readme.write_text(new)
    return new != old
