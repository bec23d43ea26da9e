"""How well each fitness picks a batch's best reward, measured on a study's committed records.

The ``eureka`` runs train every candidate of a batch from scratch for T_eureka epochs, so each
batch is a small natural experiment: K rewards, each with a long learning curve. A decision
made at horizon T (ROSKA's batch 0 picks after T_init epochs; Eureka after T_eureka) sees the
epochs ``[0, T)``. It is judged against the candidates' *final window*, the mean task score of
their last 10 % of epochs, which the decision did not see (at the full horizon the decision
sees all but that window: ``[0, 0.9 T_eureka)``).

Per fitness (``mts``; ``smoothed`` over several windows) and horizon it prints, over every batch
of every ``eureka`` run found:

* ``regret``: final window of the batch's best candidate minus that of the candidate picked
  (0 = the right pick), mean and its standard error over batches;
* ``top1``: how often the pick is the best candidate;
* ``spearman``: the rank correlation of the fitness with the final window, mean over batches;
* ``inflation``: the picked candidate's fitness minus its own final window (how far the
  number a decision compares lies above what the policy goes on to score).

A last JSON line holds every figure. Usage::

    python benchmarks/fitness_selection.py results/cpu [--horizons 50 270] [--windows 5 10 20]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from roska.config import FitnessConfig
from roska.fitness import series_fitness
from roska.metrics import final_window


def _spearman(a: list[float], b: list[float]) -> float:
    def ranks(x: list[float]) -> list[float]:
        order = sorted(range(len(x)), key=lambda i: x[i])
        r = [0.0] * len(x)
        for pos, i in enumerate(order):
            r[i] = float(pos)
        return r

    ra, rb = ranks(a), ranks(b)
    ma, mb = statistics.fmean(ra), statistics.fmean(rb)
    num = sum((x - ma) * (y - mb) for x, y in zip(ra, rb, strict=True))
    den = math.sqrt(sum((x - ma) ** 2 for x in ra) * sum((y - mb) ** 2 for y in rb))
    return num / den if den else math.nan


def batches(root: Path) -> dict[str, list[list[list[float]]]]:
    """Per task, every eureka batch's candidates' task-score series (job order)."""
    out: dict[str, list[list[list[float]]]] = {}
    for run in sorted(root.glob("*_eureka_seed*")):
        task = run.name.split("_eureka_")[0]
        by_batch: dict[str, list[list[float]]] = {}
        for res in sorted((run / "jobs").glob("b*_reward_*/result.json")):
            rec = json.loads(res.read_text())
            if rec.get("status") != "ok":
                continue
            scores = [math.nan if r["task_score"] is None else float(r["task_score"])
                      for r in rec["records"]]
            by_batch.setdefault(res.parent.name[:3], []).append(scores)
        out.setdefault(task, []).extend(b for b in by_batch.values() if len(b) > 1)
    return out


def judge(cands: list[list[float]], cfg: FitnessConfig, horizon: int) -> dict[str, float]:
    """One batch, one fitness, one horizon: regret, top-1, rank correlation, inflation."""
    truth = [final_window([{"task_score": s} for s in c]) for c in cands]
    fit = [series_fitness(c[:horizon], cfg).value for c in cands]
    pick = max(range(len(cands)), key=lambda i: (fit[i], -i))
    best = max(range(len(cands)), key=lambda i: (truth[i], -i))
    return {"regret": truth[best] - truth[pick], "top1": float(pick == best),
            "spearman": _spearman(fit, truth), "inflation": fit[pick] - truth[pick]}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("root", type=Path, help="a study's records (e.g. results/cpu)")
    p.add_argument("--horizons", type=int, nargs="+", default=[50, 270],
                   help="epochs a decision sees (default: ROSKA's T_init, 0.9 x T_eureka)")
    p.add_argument("--windows", type=int, nargs="+", default=[5, 10, 20])
    args = p.parse_args()
    fitnesses = {"mts": FitnessConfig(name="mts")}
    fitnesses.update({f"smoothed{w}": FitnessConfig(name="smoothed", window=w)
                      for w in args.windows})
    results: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for task, bs in batches(args.root).items():
        print(f"{task}: {len(bs)} batches of {len(bs[0])} candidates")
        print(f"  {'fitness':<11} {'T':>4} {'regret':>16} {'top1':>6} {'spearman':>9} "
              f"{'inflation':>10}")
        for h in args.horizons:
            for name, cfg in fitnesses.items():
                rows = [judge(c, cfg, h) for c in bs]
                agg = {k: statistics.fmean(r[k] for r in rows) for k in rows[0]}
                agg["regret_se"] = statistics.stdev(r["regret"] for r in rows) / math.sqrt(len(rows))
                results.setdefault(task, {}).setdefault(str(h), {})[name] = agg
                print(f"  {name:<11} {h:>4} {agg['regret']:>8.3f} ± {agg['regret_se']:.3f} "
                      f"{agg['top1']:>6.2f} {agg['spearman']:>9.2f} {agg['inflation']:>10.3f}")
    print(json.dumps({"results": results}))


if __name__ == "__main__":
    main()
