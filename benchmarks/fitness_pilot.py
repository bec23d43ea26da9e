"""The fitness pilot: runs of one fitness against the same runs of another, paired by seed.

Each run under ``PILOT`` (e.g. ``results/cpu_fitness``: ``fitness=smoothed``, the scored state
kept) is paired with the run of the same task, method row, scale and seed under ``REFERENCE``
(e.g. ``results/cpu``: ``fitness=mts``, the end state kept). Same designer, budgets, PPO
settings and seeds, so a pair differs only in the fitness and the kept-state rule (and in the
commit, which every summary names). It prints:

* per run: the fitness and kept state of each side, the held-out test of the kept policy
  (64 episodes; mean [95 % interval over episodes]), MTS, the final window (mean task score of
  the kept policy's last 10 % of epochs), the kept state's epoch and the wall time;
* per task x method and over all pairs: the paired difference pilot − reference of each score
  (held-out, MTS, final window, and the inflation: the number the decisions compared for the
  final policy, its fitness value V, minus its held-out test),
  mean ± the half-width of its 95 % t-interval over the pairs and the paired t-test's p
  (unadjusted: the pilot is descriptive, its comparisons were not registered).

A last JSON line holds every figure. Usage::

    python benchmarks/fitness_pilot.py results/cpu_fitness results/cpu
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path

from roska.report.runs import Run, find_runs
from roska.report.tables import fmt_diff, fmt_p, md_table, paired_test


def decided_on(r: Run) -> float:
    """The number the run's decisions compared for its final policy: its fitness value (V),
    or, in a summary written before the fitness option, its MTS (the fitness then)."""
    v = r.summary.fitness_value
    return v if isinstance(v, float) and math.isfinite(v) else r.mts


#: the scores compared (heading, what it reads from a run); "inflation" is how far the number
#: the decisions used lies above what the kept policy then scores on held-out episodes
SCORES: tuple[tuple[str, Callable[[Run], float]], ...] = (
    ("held-out", lambda r: r.eval_score),
    ("MTS", lambda r: r.mts),
    ("final window", lambda r: r.final_window),
    ("inflation", lambda r: decided_on(r) - r.eval_score),
)


def key(r: Run) -> tuple[str, str, str, int]:
    """The pairing key of a run: task, method (report name), scale, seed."""
    return r.task, r.method, r.scale, r.seed


def _num(x: float) -> str:
    return f"{x:.3f}" if isinstance(x, float) and math.isfinite(x) else "—"


def _held_out(r: Run) -> str:
    ci = r.summary.eval_ci95
    if ci is None or len(ci) != 2:
        return _num(r.eval_score)
    return f"{_num(r.eval_score)} [{_num(float(ci[0]))}, {_num(float(ci[1]))}]"


def compare(pilot: Sequence[Run], reference: Sequence[Run]) -> dict:
    """The pairs and their paired differences (see the module docstring)."""
    ref = {key(r): r for r in reference}
    pairs = [(p, ref[key(p)]) for p in sorted(pilot, key=key) if key(p) in ref]
    cells: dict[str, list[tuple[Run, Run]]] = {}
    for p, q in pairs:
        cells.setdefault(f"{p.task} {p.method}", []).append((p, q))
    cells["all"] = pairs
    out: dict = {"pairs": [], "differences": {}}
    for p, q in pairs:
        out["pairs"].append({
            "run": f"{p.task}_{p.method}_seed{p.seed}",
            "pilot": {"fitness": p.summary.fitness, "keep": p.summary.keep,
                      "held_out": p.eval_score, "held_out_ci95": p.summary.eval_ci95,
                      "mts": p.mts, "final_window": p.final_window,
                      "best_epoch": p.summary.best_epoch, "wall_s": p.wall_s},
            "reference": {"fitness": q.summary.fitness, "keep": q.summary.keep,
                          "held_out": q.eval_score, "held_out_ci95": q.summary.eval_ci95,
                          "mts": q.mts, "final_window": q.final_window,
                          "best_epoch": q.summary.best_epoch, "wall_s": q.wall_s},
        })
    for name, group in cells.items():
        a = [p for p, _ in group]
        b = [q for _, q in group]
        out["differences"][name] = {}
        for heading, score in SCORES:
            if name == "all":
                # seeds repeat across tasks and methods: pair by run, not by seed
                diffs = [score(p) - score(q) for p, q in group]
                test = _paired(diffs)
            else:
                test = paired_test(a, b, score)
            out["differences"][name][heading] = {"mean": test[0], "half": test[1],
                                                 "n": test[2], "p": test[3]}
    return out


def _paired(diffs: Sequence[float]) -> tuple[float, float, int, float]:
    from roska.report.tables import mean_ci, paired_t_p

    mean, half, n = mean_ci(diffs)
    return mean, half, n, paired_t_p(diffs)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pilot", type=Path)
    ap.add_argument("reference", type=Path)
    args = ap.parse_args(argv)
    pilot, _ = find_runs([args.pilot])
    reference, _ = find_runs([args.reference])
    res = compare(pilot, reference)
    by_run = {(p.task, p.method, p.seed): (p, q)
              for p in pilot for q in reference if key(p) == key(q)}
    rows = []
    for (task, method, seed), (p, q) in sorted(by_run.items()):
        rows.append([f"{task} {method} s{seed}",
                     f"{p.summary.fitness}/{p.summary.keep}", _held_out(p), _num(p.mts),
                     _num(p.final_window), p.summary.best_epoch,
                     f"{q.summary.fitness}/{q.summary.keep}", _held_out(q), _num(q.mts),
                     _num(q.final_window), f"{p.wall_s / 60:.1f} / {q.wall_s / 60:.1f}"])
    print("\n".join(md_table(
        ["run", "pilot fitness/kept", "pilot held-out [95% CI]", "MTS", "final window",
         "kept epoch", "reference fitness/kept", "reference held-out [95% CI]", "MTS",
         "final window", "wall min (pilot / ref)"], rows)))
    print()
    diff_rows = []
    for name, d in res["differences"].items():
        diff_rows.append([name] + [
            f"{fmt_diff(d[h]['mean'], d[h]['half'], d[h]['n'])}, p {fmt_p(d[h]['p'])}"
            for h, _ in SCORES])
    print("\n".join(md_table(["pilot − reference"] + [h for h, _ in SCORES], diff_rows)))
    print(json.dumps(res, default=float))


if __name__ == "__main__":
    main()
