"""Aggregation over seeds and the markdown formatting of numbers and tables."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from roska.report.runs import Run, finite

DASH = "—"


def group_runs(runs: Iterable[Run]) -> dict[tuple[str, str, str], list[Run]]:
    """Runs grouped by ``(task, method, scale)`` (seeds of one configuration together)."""
    groups: dict[tuple[str, str, str], list[Run]] = {}
    for r in runs:
        groups.setdefault((r.task, r.method, r.scale), []).append(r)
    return groups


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
    """The two-sided Student-t critical value for ``df`` degrees of freedom."""
    from scipy.stats import t

    return float(t.ppf(0.5 + level / 2, df))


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


def paired_differences(a: dict[Any, float], b: dict[Any, float]) -> list[float]:
    """``a[k] - b[k]`` for the keys (seeds) both have with finite values, in key order."""
    keys = sorted(k for k in a.keys() & b.keys() if finite(a[k]) and finite(b[k]))
    return [a[k] - b[k] for k in keys]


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
