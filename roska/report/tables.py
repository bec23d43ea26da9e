"""Aggregation over seeds and the markdown formatting of numbers and tables.

The report's layers, each importing only those below it: :mod:`~roska.report.runs` (reading)
-> this module (statistics over seeds, the paired differences, HNS, cell formats) ->
:mod:`~roska.report.plots` (figures and their file names) -> :mod:`~roska.report.readme` (the
README's section) -> :mod:`~roska.report.build` (``report.md`` and ``results.md``) ->
:mod:`~roska.report.__main__` (the command line). :mod:`~roska.report.prereg` (the
pre-registered comparisons) sits between this module and the build: it imports only the
reading and this module.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, NamedTuple

from scipy.stats import t as student_t

from roska.metrics import hns as hns_score
from roska.report.runs import Run, finite, order_methods, order_tasks

DASH = "—"

#: Runs by ``(task, method, scale)``: the seeds of one configuration together.
Groups = dict[tuple[str, str, str], list[Run]]
#: What a score column reads from a run.
Score = Callable[[Run], float]
#: The score columns of every table: (heading, what it reads from a run).
SCORES: tuple[tuple[str, Score], ...] = (
    ("MTS", lambda r: r.mts),
    ("held-out evaluation", lambda r: r.eval_score),
)
#: Table 1's columns: :data:`SCORES` with the final window between them (in-sample maximum,
#: in-sample end of training, held-out test).
TABLE1_SCORES: tuple[tuple[str, Score], ...] = (
    SCORES[0],
    ("final window", lambda r: r.final_window),
    SCORES[1],
)
#: The primary endpoint of every paired table: the held-out test of the kept policy.
PRIMARY = "held-out evaluation"
#: The reference rows other methods are compared with first, paired by seed (where they ran).
REFERENCES = ("eureka", "roska_frozen")
#: The family-wise error rate of the Holm-adjusted verdicts.
ALPHA = 0.05

def group_runs(runs: Iterable[Run]) -> Groups:
    """Runs grouped by ``(task, method, scale)`` (seeds of one configuration together).

    Args:
        runs: the runs, in the order each group keeps.

    Returns:
        The groups, in the order their first runs come.
    """
    groups: Groups = {}
    for r in runs:
        groups.setdefault((r.task, r.method, r.scale), []).append(r)
    return groups


def scales(runs: Iterable[Run]) -> list[str]:
    """The scales of ``runs``, sorted.

    Args:
        runs: the runs.

    Returns:
        Each scale once, in sorted order.
    """
    return sorted({r.scale for r in runs})


def mean_std(values: Iterable[float]) -> tuple[float, float, int]:
    """Mean and sample standard deviation (``ddof=1``) of the finite ``values``.

    Returns:
        ``(mean, std, n)``: ``n`` finite values; ``std`` is NaN for ``n < 2``, both NaN for 0.
    """
    xs = [float(v) for v in values if finite(v)]
    n = len(xs)
    if n == 0:
        return math.nan, math.nan, 0
    mean = sum(xs) / n
    if n < 2:
        return mean, math.nan, n
    var = sum((x - mean) ** 2 for x in xs) / (n - 1)
    return mean, math.sqrt(var), n


#: fewer seeds than this are marked anecdotal in the tables
MIN_SEEDS = 3


def t_quantile(df: int, level: float = 0.95) -> float:
    """The two-sided Student-t critical value for ``df`` degrees of freedom.

    Args:
        df: degrees of freedom (at least 1).
        level: the interval's coverage.

    Returns:
        The ``0.5 + level / 2`` quantile of Student's t with ``df`` degrees of freedom.
    """
    return float(student_t.ppf(0.5 + level / 2, df))


def mean_ci(values: Iterable[float], level: float = 0.95) -> tuple[float, float, int]:
    """Mean and the half-width of its t-interval over the finite ``values``.

    Returns:
        ``(mean, half_width, n)``: the interval is ``mean ± half_width`` with ``n - 1``
        degrees of freedom; ``half_width`` is NaN for ``n < 2``, both NaN for 0.
    """
    mean, std, n = mean_std(values)
    if n < 2:
        return mean, math.nan, n
    return mean, t_quantile(n - 1, level) * std / math.sqrt(n), n


def paired_differences(a: Mapping[int, float], b: Mapping[int, float]) -> list[float]:
    """``a[k] - b[k]`` for the keys (seeds) both have with finite values, in key order.

    Args:
        a: values by key (seed).
        b: values by the same keys.

    Returns:
        The differences, in sorted key order.
    """
    keys = sorted(k for k in a.keys() & b.keys() if finite(a[k]) and finite(b[k]))
    return [a[k] - b[k] for k in keys]


def paired_difference(
    a: Sequence[Run], b: Sequence[Run], score: Score, level: float = 0.95
) -> tuple[float, float, int]:
    """``score`` of the runs ``a`` minus that of ``b``, paired by seed, with its t-interval.

    The one paired comparison of the report and the README's section: only seeds both
    ran with a finite ``score`` pair (:func:`paired_differences`); the interval is
    :func:`mean_ci`'s over the differences.

    Args:
        a: the runs of one setting (one per seed).
        b: the runs of the setting ``a`` is compared with.
        score: what is compared (an entry of :data:`SCORES`).
        level: the interval's coverage.

    Returns:
        ``(mean, half_width, n)`` of the ``n`` paired differences (see :func:`mean_ci`).
    """
    da = {r.seed: score(r) for r in by_seed(a)}
    db = {r.seed: score(r) for r in by_seed(b)}
    return mean_ci(paired_differences(da, db), level)


class Paired(NamedTuple):
    """A paired comparison over seeds: the mean difference, its interval and its t-test.

    Attributes:
        mean: the mean of the ``n`` paired differences.
        half: the half-width of its 95% t-interval (NaN for ``n < 2``).
        n: the number of pairs.
        p: the two-sided paired t-test's p-value (:func:`paired_t_p`; NaN for ``n < 2``).
    """

    mean: float
    half: float
    n: int
    p: float

    @property
    def ci(self) -> tuple[float, float, int]:
        """tuple[float, float, int]: ``(mean, half, n)``, as :func:`mean_ci` gives them."""
        return self.mean, self.half, self.n


def paired_t_p(differences: Sequence[float]) -> float:
    """The two-sided p-value of the paired t-test of ``differences`` against 0.

    With ``n`` differences of mean ``d`` and sample standard deviation ``s`` (``ddof=1``),
    ``t = d / (s / sqrt(n))`` and ``p = 2 * (1 - F_{n-1}(|t|))``, ``F_{n-1}`` the Student-t
    distribution function with ``n - 1`` degrees of freedom. ``p < 0.05`` exactly when the 95%
    t-interval of :func:`mean_ci` excludes 0.

    Args:
        differences: the paired differences (non-finite ones are dropped).

    Returns:
        The p-value; NaN for fewer than 2 differences; for ``s = 0``, 0 when ``d != 0`` and 1
        when every difference is 0.
    """
    mean, std, n = mean_std(differences)
    if n < 2:
        return math.nan
    if std == 0:
        return 0.0 if mean != 0 else 1.0
    t = mean / (std / math.sqrt(n))
    return float(min(1.0, 2.0 * student_t.sf(abs(t), n - 1)))


def paired_test(a: Sequence[Run], b: Sequence[Run], score: Score, level: float = 0.95) -> Paired:
    """:func:`paired_difference` with the paired t-test's p-value (:func:`paired_t_p`).

    Args:
        a: the runs of one setting (one per seed).
        b: the runs of the setting ``a`` is compared with.
        score: what is compared.
        level: the interval's coverage.

    Returns:
        The comparison.
    """
    da = {r.seed: score(r) for r in by_seed(a)}
    db = {r.seed: score(r) for r in by_seed(b)}
    diffs = paired_differences(da, db)
    return Paired(*mean_ci(diffs, level), paired_t_p(diffs))


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment of a family of p-values (in their order).

    With the ``m`` finite p-values sorted, ``p_(1) <= ... <= p_(m)``, the adjusted value of
    the ``i``-th is ``p~_(i) = max_{j <= i} min(1, (m - j + 1) * p_(j))``; rejecting where
    ``p~ < alpha`` keeps the family-wise error rate at ``alpha``. Ties keep their order.
    For example ``[0.01, 0.04, 0.03, 0.005]`` (m = 4): sorted 0.005 x 4 = 0.02, 0.01 x 3 =
    0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04, running maximum 0.02, 0.03, 0.06, 0.06, so
    ``[0.03, 0.06, 0.06, 0.02]``.

    Args:
        pvalues: the family's p-values; NaN ones (no test) are not counted in ``m``.

    Returns:
        The adjusted p-values, NaN where the input is not finite.
    """
    idx = sorted((i for i, p in enumerate(pvalues) if finite(p)), key=lambda i: pvalues[i])
    m = len(idx)
    out = [math.nan] * len(pvalues)
    running = 0.0
    for j, i in enumerate(idx):
        running = max(running, min(1.0, (m - j) * float(pvalues[i])))
        out[i] = running
    return out


def holm_columns(tests: Sequence[Sequence[Paired]]) -> list[list[float]]:
    """Holm-adjusted p-values of a table of comparisons, each score column its own family.

    Args:
        tests: a row per comparison, a :class:`Paired` per score column.

    Returns:
        The same shape: row ``i``, column ``j`` is :func:`holm` over column ``j``'s p-values,
        at row ``i``.
    """
    if not tests:
        return []
    columns = [holm([row[j].p for row in tests]) for j in range(len(tests[0]))]
    return [[col[i] for col in columns] for i in range(len(tests))]


def family_note(n: int) -> str:
    """The sentence naming a paired table's families and its primary endpoint.

    Args:
        n: the number of comparisons (rows) in the table.

    Returns:
        The sentence.
    """
    return (
        f"p is the two-sided paired t-test of the seed-paired differences; **p (Holm)** is "
        f"adjusted by Holm's step-down over this table's {n} comparisons, each score column "
        f"a family of its own, and a verdict names a difference only where p (Holm) < {ALPHA:g}. "
        f"The **primary endpoint** is the held-out test of the kept policy (`{PRIMARY}`, "
        "`eval_score`); MTS, an in-sample maximum, is secondary."
    )


def fmt_p(p: float) -> str:
    """A p-value with 3 decimals (``"< 0.001"`` below); :data:`DASH` if not finite."""
    if not finite(p):
        return DASH
    return "< 0.001" if p < 0.0005 else f"{p:.3f}"


def fmt_diff(mean: float, half: float, n: int, show_n: bool = True) -> str:
    """A paired difference as ``"+0.12 ± 0.30 (n=3)"`` (signed; :data:`DASH` without pairs;
    a mean that rounds to 0 is ``0.00``, never ``-0.00``; without ``(n=...)`` unless
    ``show_n``)."""
    if n == 0 or not math.isfinite(mean):
        return DASH
    if round(mean, _decimals(mean, half)) == 0:
        mean = 0.0
    text = fmt_mean_ci(mean + 0.0, half, n, show_n=show_n)
    return text if text.startswith("-") or mean == 0 else "+" + text


def holm_verdict(test: Paired, p_holm: float, who: str = "ROSKA") -> str:
    """What a paired difference ``who − other`` says once its family is Holm-adjusted.

    Args:
        test: the comparison.
        p_holm: its Holm-adjusted p-value (:func:`holm` over its table's column).
        who: the name of the row the difference is of.

    Returns:
        ``"<who> higher"`` / ``"<who> lower"`` when ``p_holm <`` :data:`ALPHA`, ``"no
        difference resolved"`` when not, ``"one seed, no test"`` for a single pair, ``"no
        paired seeds"`` for none.
    """
    if test.n == 0 or not math.isfinite(test.mean):
        return "no paired seeds"
    if test.n < 2 or not finite(p_holm):
        return "one seed, no test"
    if p_holm < ALPHA:
        return f"{who} higher" if test.mean > 0 else f"{who} lower"
    return "no difference resolved"


def by_seed(runs: Iterable[Run]) -> list[Run]:
    """``runs`` sorted by seed (then label): the fixed order of every sum over seeds.

    Args:
        runs: the runs.

    Returns:
        A new list.
    """
    return sorted(runs, key=lambda r: (r.seed, r.label))


@dataclasses.dataclass
class HnsTable:
    """HNS per scale, task and method, the tasks where it is undefined, and why.

    Attributes:
        values: ``{scale: {task: {method: HNS}}}`` for the tasks where HNS is defined.
        undefined: ``{scale: {task: [method, ...]}}`` for the tasks with human and sparse runs
            whose denominator is not resolved from zero (printed ``undefined``).
        why: one sentence per task without a number (and per task whose human reward reads
            −1).
    """

    values: dict[str, dict[str, dict[str, float]]] = dataclasses.field(default_factory=dict)
    undefined: dict[str, dict[str, list[str]]] = dataclasses.field(default_factory=dict)
    why: list[str] = dataclasses.field(default_factory=list)

    def rows(self, scale: str) -> tuple[list[str], list[list[str]]]:
        """The markdown table of one scale: its task columns and a row per method.

        Args:
            scale: the scale.

        Returns:
            ``(tasks, rows)``: tasks in the paper's order, each row the method then its HNS
            per task (2 decimals), ``undefined`` in an undefined task's column.
        """
        defined = self.values.get(scale, {})
        undefined = self.undefined.get(scale, {})
        tasks = order_tasks([*defined, *undefined])
        methods = order_methods({m for row in defined.values() for m in row}
                                | {m for ms in undefined.values() for m in ms})
        rows = []
        for m in methods:
            cells = [m]
            for t in tasks:
                if t in undefined:
                    cells.append("undefined" if m in undefined[t] else DASH)
                else:
                    cells.append(fmt_num(defined[t].get(m), 2))
            rows.append(cells)
        return tasks, rows


def hns_table(runs: Sequence[Run], groups: Groups) -> HnsTable:
    """HNS of each method's mean MTS per scale and task, and why it is missing where it is.

    HNS (Eq. 11) divides by ``|MTS_human − MTS_sparse|``. It is printed ``undefined`` where
    that denominator is not resolved from zero: where the human − sparse MTS difference,
    paired by seed, has a 95% t-interval that includes 0 (:func:`paired_test`; with a single
    paired seed there is no interval and the number is given), or is exactly 0.

    Args:
        runs: the runs.
        groups: ``runs`` by ``(task, method, scale)`` (:func:`group_runs`).

    Returns:
        The table.
    """
    table = HnsTable()
    why = table.why
    for scale in scales(runs):
        sub = [r for r in runs if r.scale == scale]
        for t in order_tasks({r.task for r in sub}):
            h, _, nh = _mts_stats(groups, (t, "human", scale))
            s, _, ns = _mts_stats(groups, (t, "sparse", scale))
            missing = [name for name, n in (("human", nh), ("sparse", ns)) if n == 0]
            if missing:
                why.append(f"{t} (scale={scale}): not computed, no {' or '.join(missing)} runs "
                           "with a finite MTS")
                continue
            methods = order_methods({r.method for r in sub if r.task == t})
            gap = paired_test(groups.get((t, "human", scale), []),
                              groups.get((t, "sparse", scale), []), lambda r: r.mts)
            if gap.n >= 2 and finite(gap.half) and abs(gap.mean) <= gap.half:
                why.append(
                    f"{t} (scale={scale}): HNS undefined: human − sparse MTS, paired by seed, is "
                    f"{fmt_diff(*gap.ci)}, an interval that includes 0: the denominator "
                    "|MTS_human − MTS_sparse| is not resolved from zero "
                    f"(mean MTS {fmt_num(h)} human, {fmt_num(s)} sparse)")
                table.undefined.setdefault(scale, {})[t] = methods
                continue
            if h < s:
                why.append(f"{t} (scale={scale}): the human reward's MTS ({fmt_num(h)}) is below "
                           f"the sparse reward's ({fmt_num(s)}): human reads −1, not +1")
            row: dict[str, float] = {}
            for m in methods:
                mean, _, n = _mts_stats(groups, (t, m, scale))
                try:
                    row[m] = hns_score(mean, s, h) if n else math.nan
                except ValueError as err:
                    why.append(f"{t} (scale={scale}): {err}")
                    break
            else:
                table.values.setdefault(scale, {})[t] = row
    return table


def _mts_stats(groups: Groups, key: tuple[str, str, str]) -> tuple[float, float, int]:
    return mean_std(r.mts for r in groups.get(key, []))


def fmt_mean_ci(mean: float, half: float, n: int, show_n: bool = True) -> str:
    """``"2.00 ± 1.41 (n=3)"``: mean ± 95% t-interval half-width; n < 3 is marked anecdotal."""
    if n == 0 or not math.isfinite(mean):
        return DASH
    d = _decimals(mean, half)
    text = f"{mean:.{d}f}" + (f" ± {half:.{d}f}" if math.isfinite(half) else "")
    if not show_n:
        return text
    return text + (f" (n={n})" if n >= MIN_SEEDS else f" (n={n}, anecdotal)")


def _decimals(*values: float) -> int:
    """2 decimals, or enough to show 2 significant digits of values under 0.1 (at most 8)."""
    m = max((abs(v) for v in values if math.isfinite(v)), default=0.0)
    if m == 0 or m >= 0.1:
        return 2
    return min(8, -math.floor(math.log10(m)) + 1)


def fmt_num(x: Any, decimals: int | None = None) -> str:
    """A score with :func:`_decimals` decimals (or ``decimals``); :data:`DASH` if not finite."""
    if not finite(x):
        return DASH
    d = _decimals(x) if decimals is None else decimals
    return f"{x:.{d}f}"


def fmt_count(x: Any) -> str:
    """An epoch or frame count with thousands separators (one decimal if fractional)."""
    if not finite(x):
        return DASH
    return f"{x:,.0f}" if float(x).is_integer() else f"{x:,.1f}"


def fmt_mean_std(mean: float, std: float, n: int, show_n: bool = True) -> str:
    """``"2.00 ± 1.41 (n=2)"``; a single value has no ``±``; no values give :data:`DASH`."""
    if n == 0 or not math.isfinite(mean):
        return DASH
    d = _decimals(mean, std)
    cell = f"{mean:.{d}f}" + (f" ± {std:.{d}f}" if math.isfinite(std) else "")
    return cell + (f" (n={n})" if show_n else "")


def fmt_seconds(s: Any) -> str:
    """Wall time as ``"12.3 s"``, ``"4.5 min"`` or ``"1.2 h"``."""
    if not finite(s):
        return DASH
    if s < 120:
        return f"{s:.1f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.2f} h"


def cell(text: Any) -> str:
    """Text made safe for one markdown table cell (no newlines, escaped pipes)."""
    return " ".join(str(text).split()).replace("|", "\\|")


def md_table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """A GitHub-flavoured markdown table, as lines."""
    out = ["| " + " | ".join(cell(h) for h in headers) + " |"]
    out.append("|" + "|".join("---" for _ in headers) + "|")
    out += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return out


def first_line(text: Any, limit: int = 160) -> str:
    """The first non-empty line of ``text``, shortened to ``limit`` characters."""
    for line in str(text or "").splitlines():
        if line.strip():
            line = line.strip()
            return line if len(line) <= limit else line[: limit - 1] + "…"
    return ""


def alpha_table(runs: Sequence[Run], scale: str) -> tuple[list[str], list[list[str]], list[str]]:
    """The fusion ratios chosen per batch by every row that searches one, over its seeds.

    A cell is the mean over seeds of the batch winner's chosen alpha (its candidate's
    ``search.best_alpha``), then in parentheses the range of the chosen alphas of every
    candidate of that batch in every seed; the last column takes every batch together.

    Args:
        runs: the runs.
        scale: the scale whose rows are tabulated.

    Returns:
        ``(headers, rows, fixed)``: a row per task and method whose candidates searched (some
        search tried more than one alpha), and the names ``<task> <method>`` of the rows whose
        every candidate tried one alpha (a fixed ratio: not tabulated).
    """
    per_row: dict[tuple[str, str], dict[int, tuple[list[float], list[float]]]] = {}
    searched: dict[tuple[str, str], bool] = {}
    for r in by_seed(x for x in runs if x.scale == scale):
        for entry in sorted(r.rounds, key=lambda e: e.batch):
            alphas = [c.search.best_alpha for c in entry.candidates
                      if c.search is not None and finite(c.search.best_alpha)]
            if not alphas:
                continue
            key = (r.task, r.method)
            winners, every = per_row.setdefault(key, {}).setdefault(entry.batch, ([], []))
            every += alphas
            winners += [c.search.best_alpha for c in entry.candidates
                        if c.name == entry.winner and c.search is not None
                        and finite(c.search.best_alpha)]
            searched[key] = searched.get(key, False) or any(
                len(c.search.trials) > 1 for c in entry.candidates if c.search is not None)
    keys = sorted(per_row, key=lambda k: (order_tasks(x for x, _ in per_row).index(k[0]),
                                          order_methods(m for _, m in per_row).index(k[1])))
    shown = [k for k in keys if searched[k]]
    batches = sorted({b for k in shown for b in per_row[k]})

    def cell(winners: list[float], every: list[float]) -> str:
        if not every:
            return DASH
        head = f"{sum(winners) / len(winners):.2f}" if winners else DASH
        return f"{head} ({min(every):.2f}–{max(every):.2f})"

    rows = []
    for k in shown:
        cells = [k[0], k[1]]
        seeds = {r.seed for r in runs if (r.task, r.method, r.scale) == (*k, scale)}
        cells.append(str(len(seeds)))
        for b in batches:
            cells.append(cell(*per_row[k].get(b, ([], []))))
        cells.append(cell([a for w, _ in per_row[k].values() for a in w],
                          [a for _, e in per_row[k].values() for a in e]))
        rows.append(cells)
    headers = ["task", "method", "n", *(f"batch {b}" for b in batches), "all batches"]
    return headers, rows, [f"{t} {m}" for t, m in keys if not searched[t, m]]


def replacement_table(runs: Sequence[Run], scale: str) -> tuple[list[str], list[list[str]]]:
    """How far each batch that replaced theta_best beat V, and where its kept state lay.

    A batch after the first replaces theta_best when its winner's fitness ``f`` beats V, the
    best fitness before it (``rounds.json``: ``winner_score``, ``best_score_before``). The
    margin is counted in the winner's standard error ``se`` (its job's ``fitness_se``):
    ``m = (f - V) / se``. A margin below 1 or 2 is a replacement the noise of one fitness
    could have made. The kept epoch is the winner's ``best_epoch``: epochs of its job's
    lineage (the chosen trial's epochs, then the training after it) trained by the state the
    fitness scored.

    Args:
        runs: the runs.
        scale: the scale whose rows are tabulated.

    Returns:
        ``(headers, rows)``: a row per task and method whose later batches record V (ROSKA's
        rows compare with it; Eureka's record its best so far) with its runs, batches after the first, replacements, the median and
        range of ``m``, replacements with ``m < 1`` and ``m < 2``, and the median and range of
        the winners' kept epochs (a dash where the records lack the standard errors or the
        epochs: a run written before the fitness option); no rows when no run records V.
    """
    per_row: dict[tuple[str, str], dict[str, Any]] = {}
    for r in by_seed(x for x in runs if x.scale == scale):
        later = [b for b in r.rounds if b.batch > 0 and finite(b.best_score_before)]
        if not later:
            continue
        row = per_row.setdefault((r.task, r.method),
                                 {"seeds": set(), "batches": 0, "margins": [], "epochs": []})
        row["seeds"].add(r.seed)
        for b in later:
            row["batches"] += 1
            won = [c for c in b.candidates if c.name == b.winner and c.job]
            score, before = b.winner_score, b.best_score_before
            if not won or score is None or before is None or not score > before:
                continue
            job = r.jobs.get(won[0].job or "")
            se = job.fitness_se if job is not None else math.nan
            row["margins"].append((score - before) / se if finite(se) and se > 0 else math.nan)
            if job is not None and job.best_epoch >= 0:
                row["epochs"].append(job.best_epoch)
    keys = sorted(per_row, key=lambda k: (order_tasks(x for x, _ in per_row).index(k[0]),
                                          order_methods(m for _, m in per_row).index(k[1])))

    def spread(values: Sequence[float], fmt: str) -> str:
        vals = sorted(v for v in values if finite(v))
        if not vals:
            return DASH
        return f"{format(statistics.median(vals), fmt)} ({format(vals[0], fmt)}–" \
               f"{format(vals[-1], fmt)})"

    rows = []
    for k in keys:
        row = per_row[k]
        margins = [m for m in row["margins"] if finite(m)]
        rows.append([k[0], k[1], str(len(row["seeds"])), str(row["batches"]),
                     str(len(row["margins"])), spread(margins, ".1f"),
                     *((str(sum(m < 1 for m in margins)), str(sum(m < 2 for m in margins)))
                       if margins else (DASH, DASH)),
                     spread(row["epochs"], ".0f")])
    headers = ["task", "method", "n", "batches after the first", "replacements",
               "margin / se: median (range)", "margin < 1 se", "margin < 2 se",
               "kept epoch of the winner: median (range)"]
    return headers, rows


#: The range of the fusion ratios the official ROSKA runs chose (0.34-0.8), the band the
#: probes' alphas are counted in.
OFFICIAL_ALPHAS = (0.34, 0.8)


def probe_table(runs: Sequence[Run], scale: str, probes: Sequence[str],
                reference: str = "roska") -> tuple[list[str], list[list[str]]]:
    """What each probe row changed against ``reference``, on the seeds both ran.

    Per task and probe present with ``reference`` runs of the same seeds: V after each batch
    (``summary.best_history``; mean over the paired seeds, probe / reference), the chosen
    alphas of every evolved candidate (``search.best_alpha``: median and range, and the share
    in :data:`OFFICIAL_ALPHAS`), and in how many seeds batch 0's winner is the reference's
    (the same designer gives both the same batch-0 rewards under a seed).

    Args:
        runs: the runs.
        scale: the scale tabulated.
        probes: the probe rows (report names).
        reference: the row they are compared with.

    Returns:
        ``(headers, rows)``; no rows when no probe has paired seeds.
    """
    by_key = {(r.task, r.method, r.seed): r for r in by_seed(x for x in runs if x.scale == scale)}
    lo, hi = OFFICIAL_ALPHAS

    def alphas(rs: Sequence[Run]) -> list[float]:
        return [c.search.best_alpha for r in rs for b in r.rounds if b.batch > 0
                for c in b.candidates if c.search is not None and finite(c.search.best_alpha)]

    def v_after(rs: Sequence[Run], batch: int) -> float:
        vals = [e.score for r in rs for e in r.summary.best_history
                if e.batch == batch and finite(e.score)]
        return sum(vals) / len(vals) if len(vals) == len(rs) else math.nan

    def alpha_cell(values: Sequence[float]) -> str:
        if not values:
            return DASH
        v = sorted(values)
        share = sum(lo <= a <= hi for a in v) / len(v)
        return f"{statistics.median(v):.2f} ({v[0]:.2f}–{v[-1]:.2f}; {share:.0%} in {lo}–{hi})"

    rows, batches = [], 0
    found = []
    for task in order_tasks({t for t, _, _ in by_key}):
        for probe in probes:
            seeds = sorted(s for t, m, s in by_key if (t, m) == (task, probe)
                           and (task, reference, s) in by_key)
            if seeds:
                p = [by_key[task, probe, s] for s in seeds]
                q = [by_key[task, reference, s] for s in seeds]
                found.append((task, probe, seeds, p, q))
                batches = max(batches, *(len(r.summary.best_history) for r in p + q))
    for task, probe, seeds, p, q in found:
        same = sum(bool(a.rounds) and bool(b.rounds) and a.rounds[0].winner == b.rounds[0].winner
                   for a, b in zip(p, q, strict=True))
        rows.append([task, probe, ", ".join(map(str, seeds)),
                     *(f"{fmt_num(v_after(p, b), 2)} / {fmt_num(v_after(q, b), 2)}"
                       for b in range(batches)),
                     alpha_cell(alphas(p)), alpha_cell(alphas(q)), f"{same} of {len(seeds)}"])
    headers = ["task", "probe", "seeds", *(f"V after batch {b} (probe / {reference})"
                                           for b in range(batches)),
               "alphas chosen, probe", f"alphas chosen, {reference}",
               f"batch-0 winner as {reference}'s"]
    return headers, rows
