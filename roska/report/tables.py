"""Aggregation over seeds and the markdown formatting of numbers and tables.

The report's layers, each importing only those below it: :mod:`~roska.report.runs` (reading)
-> this module (statistics over seeds, the paired differences, HNS, cell formats) ->
:mod:`~roska.report.plots` (figures and their file names) -> :mod:`~roska.report.readme` (the
README's section) -> :mod:`~roska.report.build` (``report.md`` and ``results.md``) ->
:mod:`~roska.report.__main__` (the command line).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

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
#: The reference rows other methods are compared with first, paired by seed (where they ran).
REFERENCES = ("eureka", "roska_frozen")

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


def by_seed(runs: Iterable[Run]) -> list[Run]:
    """``runs`` sorted by seed (then label): the fixed order of every sum over seeds.

    Args:
        runs: the runs.

    Returns:
        A new list.
    """
    return sorted(runs, key=lambda r: (r.seed, r.label))


def hns_table(
    runs: Sequence[Run], groups: Groups
) -> tuple[dict[str, dict[str, dict[str, float]]], list[str]]:
    """HNS of each method's mean MTS per scale and task, and why it is missing where it is.

    Args:
        runs: the runs.
        groups: ``runs`` by ``(task, method, scale)`` (:func:`group_runs`).

    Returns:
        ``({scale: {task: {method: HNS}}}`` for the tasks with human and sparse runs, and one
        sentence per task without an HNS.
    """
    values: dict[str, dict[str, dict[str, float]]] = {}
    why: list[str] = []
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
            if h < s:
                why.append(f"{t} (scale={scale}): the human reward's MTS ({fmt_num(h)}) is below "
                           f"the sparse reward's ({fmt_num(s)}): human reads −1, not +1")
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
