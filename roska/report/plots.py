"""The report's figures, drawn with matplotlib's object API (no pyplot, no global backend).

Each ``plot_*`` function draws one figure and writes it as a PNG; none returns anything or
keeps state. The figures' file names and which runs a figure draws are here too, for the
report (:mod:`~roska.report.build`) and the README's section (:mod:`~roska.report.readme`)
to name the same files.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from roska.records import CandidateRecord
from roska.report.runs import Curve, Run, finite, has_curve
from roska.report.tables import mean_ci

#: Colour of each method row in every figure (others cycle through :data:`_SPARE_COLORS`).
_METHOD_COLORS = {
    "roska": "tab:red",
    "eureka": "tab:blue",
    "roska_u": "tab:green",
    "roska_fixed": "tab:orange",
    "roska_frozen": "tab:purple",
    "human": "tab:gray",
    "sparse": "tab:brown",
    "sparse_seq": "tab:olive",
    "human_seq": "tab:cyan",
    "sparse_tts": "goldenrod",
    "human_tts": "darkslategray",
}
_SPARE_COLORS = ("tab:pink", "navy", "lime", "teal", "magenta", "salmon", "black", "khaki")
#: Marker of each kind of alpha trial.
_TRIAL_MARKERS = {
    "initial": ("o", "initial design"),
    "acquisition": ("^", "acquisition (log-EI)"),
    "grid": ("v", "acquisition (grid)"),
    "gap": ("D", "acquisition (gap)"),
    "uniform": ("s", "uniform"),
    "fixed": ("P", "fixed"),
}


def curve_file(task: str) -> str:
    """The file name of ``task``'s Fig. 5 figure (:func:`plot_curves`).

    Args:
        task: the task.

    Returns:
        ``curves_<task>.png``.
    """
    return f"curves_{task}.png"


def curve_runs(runs: Sequence[Run]) -> list[Run]:
    """The runs drawn in Fig. 5: co-evolution runs with ``rounds.json``, baselines with jobs.

    Args:
        runs: the runs.

    Returns:
        Those with a best-so-far curve, in their order.
    """
    return [r for r in runs if has_curve(r)]


def budget_file(task: str, scale: str) -> str:
    """The file name of the matched-budget figure of ``task`` at ``scale`` (:func:`plot_budget`).

    Args:
        task: the task.
        scale: the scale.

    Returns:
        ``budget_<task>_<scale>.png``.
    """
    return f"budget_{task}_{scale}.png"


def _own_color(method: str, methods: Sequence[str]) -> str | None:
    """The colour of ``method``'s row when no other name in ``methods`` shares that row."""
    base = method.split("(")[0]
    if base not in _METHOD_COLORS:
        return None
    if any(m != method and m.split("(")[0] == base for m in methods):
        return None  # e.g. roska_fixed(alpha=0) and roska_fixed(alpha=1): spare colours
    return _METHOD_COLORS[base]


def method_color(method: str, methods: Sequence[str] = ()) -> str:
    """The colour of ``method`` (by its row, ``roska_fixed(alpha=0.5)`` -> ``roska_fixed``).

    Unknown rows, and rows with several report names in ``methods`` (fixed ratios of
    different alphas), take a spare colour by their position among those in ``methods``.
    """
    own = _own_color(method, methods)
    if own is not None:
        return own
    others = [m for m in methods if _own_color(m, methods) is None]
    i = others.index(method) if method in others else 0
    return _SPARE_COLORS[i % len(_SPARE_COLORS)]


def _save(fig: Figure, path: Path) -> None:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=110)


def plot_hns(hns: Mapping[str, Mapping[str, Mapping[str, float]]], path: Path) -> None:
    """Fig. 4: HNS bars per task, one bar per method, one panel per scale.

    Args:
        hns: ``{scale: {task: {method: HNS}}}`` (tasks and methods in display order; a missing
            or non-finite HNS leaves a gap).
        path: the PNG to write.
    """
    scales = list(hns)
    fig = Figure(figsize=(8.0, 3.6 * max(1, len(scales))), layout="constrained")
    axes = fig.subplots(max(1, len(scales)), 1, squeeze=False)[:, 0]
    for ax, scale in zip(axes, scales, strict=False):
        tasks = list(hns[scale])
        methods: list[str] = []
        for t in tasks:
            methods += [m for m in hns[scale][t] if m not in methods]
        width = 0.8 / max(1, len(methods))
        for j, m in enumerate(methods):
            xs = [i - 0.4 + width * (j + 0.5) for i in range(len(tasks))]
            vals = [hns[scale][t].get(m, math.nan) for t in tasks]
            bars = ax.bar(xs, [v if finite(v) else 0.0 for v in vals], width,
                          label=m, color=method_color(m, methods))
            for b, v in zip(bars, vals, strict=True):
                if finite(v):
                    ax.annotate(f"{v:.2f}", (b.get_x() + b.get_width() / 2, v),
                                ha="center", va="bottom" if v >= 0 else "top", fontsize=7)
                else:
                    b.set_visible(False)
        ax.axhline(1.0, color="k", lw=0.8, ls="--", label="HNS = 1")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xticks(range(len(tasks)), tasks)
        ax.set_ylabel("HNS")
        ax.set_title(f"Human normalised score (Eq. 11) from mean MTS, scale={scale}")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    _save(fig, path)


def _mean_curve(curves: Sequence[Curve]) -> tuple[list[float], list[float]]:
    """Mean over ``curves`` of the step functions, where every curve has started and not ended."""
    started = [c for c in curves if c.x]
    if len(started) < 2:
        return [], []
    lo = max(c.x[0] for c in started)
    hi = min(c.x[-1] for c in started)
    grid = sorted({x for c in started for x in c.x if lo <= x <= hi})
    return grid, [sum(c.value_at(x) for c in started) / len(started) for x in grid]


def plot_curves(
    task: str,
    curves: Mapping[str, Mapping[str, Sequence[tuple[str, Curve]]]],
    path: Path,
    baselines: Collection[str] = (),
) -> None:
    """Fig. 5: best-so-far task score against cumulative epochs, per method, one panel per scale.

    One thin line per run (seed), its batch ends marked with dots; with several seeds, a thick
    line for their mean (over the epochs that every seed reached). Single-policy baselines
    are dashed, without batch ends.

    Args:
        task: the task (for the title).
        curves: ``{scale: {method: [(run label, curve), ...]}}``.
        path: the PNG to write.
        baselines: the methods drawn as single-policy baselines.
    """
    scales = list(curves)
    fig = Figure(figsize=(8.0, 3.8 * max(1, len(scales))), layout="constrained")
    axes = fig.subplots(max(1, len(scales)), 1, squeeze=False)[:, 0]
    for ax, scale in zip(axes, scales, strict=False):
        methods = list(curves[scale])
        for m in methods:
            color = method_color(m, methods)
            ls = "--" if m in baselines else "-"
            runs = curves[scale][m]
            several = len(runs) > 1
            for i, (_label, c) in enumerate(runs):
                if not c.x:
                    continue
                ax.step([0.0, *c.x], [c.y[0], *c.y], where="post", color=color, ls=ls,
                        lw=0.9 if several else 1.8, alpha=0.45 if several else 1.0,
                        label=None if several or i else f"{m} (1 run)")
                if m in baselines:
                    continue
                ends = [(e, c.value_at(e)) for e in c.batch_ends]
                ends = [(e, v) for e, v in ends if finite(v)]
                if ends:
                    ax.plot(*zip(*ends, strict=True), "o", color=color, ms=4,
                            alpha=0.6 if several else 1.0)
            if several:
                gx, gy = _mean_curve([c for _, c in runs])
                if gx:
                    ax.step(gx, gy, where="post", color=color, lw=2.2, ls=ls,
                            label=f"{m} (mean of {len(runs)} runs)")
                else:
                    ax.plot([], [], color=color, ls=ls, label=f"{m} ({len(runs)} runs)")
        ax.plot([], [], "o", color="k", ms=4, label="end of a batch")
        ax.set_xlabel("cumulative training epochs")
        ax.set_ylabel("best task score so far")
        ax.set_title(f"{task}: best-so-far score over training, scale={scale}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    _save(fig, path)


#: The budget axes of :func:`plot_budget`: (key in a point, axis label).
BUDGET_AXES = (
    ("tts_epochs", "TTS epochs (every epoch the run trained)"),
    ("sequential_epochs", "sequential epochs of the final policy"),
)
#: The score axes of :func:`plot_budget`: (key in a point, axis label).
BUDGET_SCORES = (("mts", "MTS"), ("eval_score", "held-out evaluation"))


def plot_budget(
    title: str,
    points: Mapping[str, Sequence[Mapping[str, float]]],
    path: Path,
    baselines: Collection[str] = (),
) -> None:
    """Matched budgets: each method's score against its training budget, one marker per method.

    A 2 x 2 grid: rows MTS and held-out evaluation, columns TTS epochs and the final policy's
    sequential epochs. Per method, faint points for the seeds and a marker at the mean over
    seeds (of budget and score) with the score's 95% t-interval as error bar; squares for
    single-policy baselines, circles for co-evolution rows. An axis whose budgets span more
    than 10x is logarithmic.

    Args:
        title: the figure title.
        points: ``{method: [{"tts_epochs": .., "sequential_epochs": .., "mts": ..,
            "eval_score": ..}, ...]}``, one mapping per seed (non-finite values are left out).
        path: the PNG to write.
        baselines: the methods drawn as single-policy baselines.
    """
    methods = list(points)
    fig = Figure(figsize=(10.5, 7.2), layout="constrained")
    axes = fig.subplots(len(BUDGET_SCORES), len(BUDGET_AXES), squeeze=False)
    for row, (ykey, ylabel) in enumerate(BUDGET_SCORES):
        for col, (xkey, xlabel) in enumerate(BUDGET_AXES):
            ax = axes[row][col]
            xs_all: list[float] = []
            for m in methods:
                pts = [(float(p[xkey]), float(p[ykey])) for p in points[m]
                       if finite(p.get(xkey)) and finite(p.get(ykey))]
                if not pts:
                    continue
                color = method_color(m, methods)
                marker = "s" if m in baselines else "o"
                xs, ys = zip(*pts, strict=True)
                xs_all += xs
                ax.plot(xs, ys, marker, ls="none", color=color, alpha=0.3, ms=4)
                mx = sum(xs) / len(xs)
                my, half, _ = mean_ci(ys)
                ax.errorbar([mx], [my], yerr=[half] if finite(half) else None, fmt=marker,
                            color=color, ms=7, mec="k", capsize=3, label=m)
            pos = [x for x in xs_all if x > 0]
            if pos and max(pos) > 10 * min(pos):
                ax.set_xscale("log")
                ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
                ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:,.0f}"))
                ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            if not xs_all:
                ax.text(0.5, 0.5, "no finite values", ha="center", va="center",
                        transform=ax.transAxes)
    handles, labels = axes[0][0].get_legend_handles_labels()
    for ax in axes.ravel()[1:]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if handles:
        fig.legend(handles, labels, fontsize=7, loc="outside right upper")
    fig.suptitle(title, fontsize=11)
    _save(fig, path)


def plot_alpha_trials(title: str, candidates: Sequence[CandidateRecord], path: Path) -> None:
    """Alpha trials of one batch: one panel per candidate with a search.

    Each panel: the observed trials (alpha vs score, marker by kind), the GP posterior mean and
    a ±2 std band of the latent function when the search recorded one, the best alpha (dashed
    line, star). Trials whose score is not finite are marked ``x`` on the bottom axis.

    Args:
        title: the figure title.
        candidates: ``rounds.json``'s candidates whose ``search`` is not ``None``.
        path: the PNG to write.
    """
    n = max(1, len(candidates))
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(4.2 * ncols, 3.3 * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax in axes[len(candidates):]:
        ax.set_visible(False)
    for ax, cand in zip(axes, candidates, strict=False):
        search = cand.search
        post = search.posterior if search else None
        if post and post.get("alpha") and post.get("mean") and post.get("std"):
            a, mu, sd = post["alpha"], post["mean"], post["std"]
            ax.plot(a, mu, color="tab:blue", lw=1.4, label="GP mean")
            ax.fill_between(a, [m - 2 * s for m, s in zip(mu, sd, strict=True)],
                            [m + 2 * s for m, s in zip(mu, sd, strict=True)],
                            color="tab:blue", alpha=0.18, label="GP mean ± 2 std")
        trials = search.trials if search else []
        kinds = list(dict.fromkeys(str(t.kind or "") for t in trials))
        for kind in kinds:
            pts = [t for t in trials if str(t.kind or "") == kind and finite(t.score)]
            if not pts:
                continue
            marker, name = _TRIAL_MARKERS.get(kind, ("o", kind or "trial"))
            ax.plot([t.alpha for t in pts], [t.score for t in pts], marker, ls="none",
                    ms=6, mfc="none" if kind == "initial" else "tab:orange",
                    mec="k", label=name)
            if kind not in ("initial", "uniform", "fixed"):
                for t in pts:
                    ax.annotate(str(t.index), (t.alpha, t.score),
                                textcoords="offset points", xytext=(4, 3), fontsize=6)
        bad = [t.alpha for t in trials if finite(t.alpha) and not finite(t.score)]
        if bad:
            ax.plot(bad, [0.02] * len(bad), "x", color="tab:red", ms=7,
                    transform=ax.get_xaxis_transform(), label="non-finite score")
        best_a = search.best_alpha if search else None
        best_s = search.best_score if search else None
        if finite(best_a):
            ax.axvline(best_a, color="tab:green", ls="--", lw=1)
            if finite(best_s):
                ax.plot([best_a], [best_s], "*", color="tab:green", ms=13, mec="k",
                        label=f"best alpha {best_a:.3f}")
        noise = post.get("noise_std") if post else None
        sub = f"noise std {noise:.3g}" if finite(noise) else ("no GP posterior" if not post else "")
        ax.set_title(f"{cand.name} ({cand.status})\n{sub}", fontsize=9)
        ax.set_xlim(-0.03, 1.03)
        ax.set_xlabel("alpha (share of theta_best)")
        ax.set_ylabel("trial score s(alpha)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="best")
    fig.suptitle(title, fontsize=11)
    _save(fig, path)


def plot_learning_curves(
    task: str, curves: Sequence[tuple[str, Sequence[tuple[int, float]]]], path: Path,
    window: int,
) -> None:
    """Learning curves of single-policy runs: the mean task score of each ``window`` epochs.

    Args:
        task: the task (for the title).
        curves: ``(run label, [(epoch, per-epoch mean task score), ...])`` per run.
        path: the PNG to write.
        window: epochs per plotted mean (the curve's x is each window's last epoch).
    """
    fig = Figure(figsize=(8.0, 3.8), layout="constrained")
    ax = fig.subplots()
    labels = [label for label, _ in curves]
    for label, points in curves:
        xs, ys = [], []
        for i in range(0, len(points) - window + 1, window):
            chunk = points[i:i + window]
            xs.append(chunk[-1][0] + 1)
            ys.append(sum(s for _, s in chunk) / len(chunk))
        ax.plot(xs, ys, "-o", ms=3, color=method_color(label, labels), label=label)
    ax.set_xlabel("training epochs")
    ax.set_ylabel(f"mean task score over {window} epochs")
    ax.set_title(f"{task}: learning curves")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)
