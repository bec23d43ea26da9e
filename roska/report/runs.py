"""Reading run directories: summaries, rounds, job results, and the best-so-far curve.

Nothing here writes, and every file is read through :mod:`roska.records` (typed, versioned):
what cannot be read (a missing file, another schema version) and what does not add up (a job
whose epochs disagree with its records, a TTS that is not the sum of its jobs) is collected as
a note for the report rather than corrected.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, cast

from omegaconf import OmegaConf

from roska.metrics import final_window
from roska.records import BatchRecord, JobResult, RecordError, RoundsFile, Summary
from roska.rundir import RunLayout

#: Row order of the tables (the paper's Table 1 order, the budget-matched baselines after the
#: paper's); other methods follow, sorted.
METHOD_ORDER = ("sparse", "human", "sparse_seq", "human_seq", "sparse_tts", "human_tts",
                "eureka", "roska_u", "roska_fixed", "roska_frozen", "roska_tts056",
                "roska_tts074", "roska")
#: Single-policy baselines trained for a budget matched to a co-evolution row's
#: (``method.epochs: sequential|tts``): compared with ROSKA, paired by seed.
MATCHED_BASELINES = ("sparse_seq", "human_seq", "sparse_tts", "human_tts")
#: Column order of the tables (the paper's Table 1 order); other tasks follow, sorted.
TASK_ORDER = (
    "ant",
    "humanoid",
    "shadow_hand",
    "allegro_hand",
    "franka_cabinet",
    "shadow_hand_upside_down",
)
#: Files whose presence (without ``summary.json``) marks an unfinished run directory.
_RUN_MARKERS = ("config.yaml", "rounds.json", "candidates.json", ".hydra")


def _order(values: Iterable[str], preferred: Sequence[str]) -> list[str]:
    vals = set(values)
    return [v for v in preferred if v in vals] + sorted(vals - set(preferred))


def order_methods(methods: Iterable[str]) -> list[str]:
    """``methods`` in the paper's row order (by the name before a ``(``; unknown ones last)."""
    rank = {m: i for i, m in enumerate(METHOD_ORDER)}
    return sorted(set(methods), key=lambda m: (rank.get(m.split("(")[0], len(rank)), m))


def base_method(method: str) -> str:
    """A report name's method row (``roska_fixed(alpha=0.5)`` -> ``roska_fixed``)."""
    return method.split("(")[0]


def is_matched_baseline(method: str) -> bool:
    """Whether the report name ``method`` is a budget-matched single-policy baseline."""
    params = method.partition("(")[2]
    return base_method(method) in MATCHED_BASELINES or any(
        p.strip().startswith(("epochs=sequential", "epochs=tts")) for p in params.split(",")
    )


def order_tasks(tasks: Iterable[str]) -> list[str]:
    """``tasks`` in the paper's column order (unknown ones last, sorted)."""
    return _order(tasks, TASK_ORDER)


def finite(x: Any) -> bool:
    """Whether ``x`` is a finite number (``None``, NaN, inf and non-numbers are not)."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@dataclasses.dataclass
class Run:
    """One finished run directory, as read from disk.

    Attributes:
        path: the run directory.
        summary: ``summary.json``.
        rounds: ``rounds.json``'s batches (empty if unreadable).
        jobs: ``jobs/<key>/result.json`` by key.
        config: the resolved config (``config.yaml``, else ``.hydra/config.yaml``; ``None``
            if neither is readable).
        notes: problems found while reading (missing or unreadable files, inconsistencies).
        label: a short, file-name-safe name, unique within a report (set by :func:`label_runs`).
    """

    path: Path
    summary: Summary
    rounds: list[BatchRecord] = dataclasses.field(default_factory=list)
    jobs: dict[str, JobResult] = dataclasses.field(default_factory=dict)
    config: dict[str, Any] | None = None
    notes: list[str] = dataclasses.field(default_factory=list)
    label: str = ""

    @property
    def task(self) -> str:
        """str: the task name."""
        return self.summary.task

    @property
    def method(self) -> str:
        """str: the method row's report name (``roska_fixed(alpha=0.5)``; else its name).

        A summary without a label (written before labels were recorded) of a fixed-ratio row
        takes its alpha from the config, so runs of different alphas are separate rows.
        """
        if self.summary.label:
            return self.summary.label
        method = (self.config or {}).get("method")
        if isinstance(method, dict) and method.get("search") == "fixed" and finite(
            method.get("alpha")
        ):
            return f"{self.summary.method}(alpha={float(method['alpha']):g})"
        return self.summary.method

    @property
    def scale(self) -> str:
        """str: the scale name."""
        return self.summary.scale

    @property
    def seed(self) -> int:
        """int: the seed."""
        return self.summary.seed

    @property
    def mts(self) -> float:
        """float: the run's MTS (NaN if not finite)."""
        return float(self.summary.mts)

    @property
    def eval_score(self) -> float:
        """float: the held-out evaluation score (NaN without one)."""
        return float(self.summary.eval_score)

    @property
    def final_window(self) -> float:
        """float: the mean task score of the kept policy's last 10 % of last-phase epochs.

        The summary's ``final_window`` where it is finite; in records from before it (NaN)
        computed by :func:`roska.metrics.final_window` over :func:`last_phase_records` when
        the run kept its last state (``keep=last``: the whole phase). NaN otherwise.
        """
        recorded = float(self.summary.final_window)
        if finite(recorded) or self.summary.keep != "last":
            return recorded
        return final_window(last_phase_records(self))

    @property
    def sequential_epochs(self) -> float:
        """float: epochs the final policy trained in sequence (NaN if not recorded)."""
        v = self.summary.sequential_epochs
        return float(v) if v else math.nan

    @property
    def coevolution(self) -> bool:
        """bool: whether the run asked a designer for rewards (it has replies and diffs)."""
        return self.summary.llm.calls > 0

    @property
    def tts_epochs(self) -> float:
        """float: total training epochs."""
        return float(self.summary.tts_epochs)

    @property
    def tts_frames(self) -> float:
        """float: total training frames."""
        return float(self.summary.tts_frames)

    @property
    def wall_s(self) -> float:
        """float: seconds the run took: every process's (``run_wall_s``, ``clock.json``) where
        known, else its last process's (``wall_s``: records from before the clock, or a run
        resumed from a directory written before it)."""
        total = float(self.summary.run_wall_s)
        return total if finite(total) else float(self.summary.wall_s)

    @property
    def wall_counts_every_process(self) -> bool | None:
        """bool | None: whether :attr:`wall_s` is the whole run's time: ``True`` when every
        process's time is known, ``False`` for a resumed run whose earlier time is not (its
        :attr:`wall_s` is a lower bound), ``None`` for records from before processes were
        counted."""
        if finite(float(self.summary.run_wall_s)):
            return True
        return None if self.summary.processes == 0 else self.summary.processes == 1

    @property
    def unstable_steps(self) -> int | None:
        """int | None: copy-steps whose simulation diverged (reset, scored 0) in the epochs
        its job records keep (a search job keeps its best trial's); ``None`` for runs made
        before epochs recorded them."""
        counts = [r["unstable"] for j in self.jobs.values() for r in j.records if "unstable" in r]
        return int(sum(counts)) if counts else None

    def resolve(self, path: str | None) -> Path | None:
        """Where a path recorded by the run is now.

        Runs record paths relative to their directory (read back under it); older runs recorded
        absolute paths, which a moved or copied run directory keeps. The longest tail of ``path``
        that exists under :attr:`path` wins (so a copy reads its own files, not the
        original's); else ``path`` itself if it exists; else ``None``.
        """
        if not path:
            return None
        p = Path(path)
        parts = p.parts[1:] if p.is_absolute() else p.parts
        for i in range(len(parts)):
            cand = self.path.joinpath(*parts[i:])
            if cand.is_file():
                return cand
        return p if p.is_file() else None


def _load(cls: Any, path: Path, notes: list[str], what: str) -> Any:
    try:
        return cls.load(path)
    except RecordError as err:
        msg = str(err).replace(str(path), f"`{path.name}`")
        notes.append(f"{what}: {msg}" if "missing" not in msg else f"{what}: `{path.name}` missing")
    return None


def _read_config(layout: RunLayout, notes: list[str]) -> dict[str, Any] | None:
    for p in (layout.config_file, layout.hydra_config_file):
        if p.is_file():
            try:
                cfg = OmegaConf.to_container(OmegaConf.load(p), resolve=False)
            except Exception as err:  # a truncated or hand-edited file
                notes.append(f"`{p.name}` unreadable ({type(err).__name__})")
                return None
            return cast(dict[str, Any], cfg) if isinstance(cfg, dict) else None
    return None


def load_run(path: Path, skipped: list[str] | None = None) -> Run | None:
    """Read one run directory; ``None`` if it has no readable ``summary.json``.

    Args:
        path: a directory holding ``summary.json``.
        skipped: where to say why a run was not read (another schema version, a corrupt file).

    Returns:
        The run with what could be read; :attr:`Run.notes` says what could not.
    """
    notes: list[str] = []
    layout = RunLayout(path)
    try:
        summary = Summary.load(layout.summary_file)
    except RecordError as err:
        if skipped is not None:
            msg = str(err).replace(str(layout.summary_file), "`summary.json`")
            skipped.append(f"`{path}`: {msg.replace(str(path / 'summary.json'), '`summary.json`')}")
        return None
    run = Run(path=path, summary=summary, notes=notes, config=_read_config(layout, notes))
    rounds = _load(RoundsFile, layout.rounds_file, notes, "rounds")
    run.rounds = rounds.batches if rounds is not None else []
    if layout.jobs_dir.is_dir():
        for d in layout.job_dirs():
            if layout.result_file(d).exists():
                res = _load(JobResult, layout.result_file(d), notes, f"job {d.name}")
                if res is not None:
                    run.jobs[d.name] = res
    else:
        notes.append("no `jobs/` directory")
    run.notes += check_run(run)
    return run


def find_runs(paths: Iterable[str | Path]) -> tuple[list[Run], list[str]]:
    """Finished runs under ``paths`` (each a run dir or a folder of them, searched recursively).

    A directory holding ``summary.json`` is a run (its own subfolders are not searched); one that
    looks like a run (``config.yaml``, ``rounds.json``, ``.hydra``, ...) but has no
    ``summary.json`` is skipped with a note (a killed or still running run).

    Args:
        paths: run directories or sweep directories.

    Returns:
        The runs (ordered by path, each once, and one per task, method, scale and seed: a
        later run of a seed is skipped with a note, so ``n`` counts seeds) and the notes on
        what was skipped.
    """
    runs: dict[Path, Run] = {}
    skipped: list[str] = []
    for root in paths:
        root = Path(root)
        if not root.is_dir():
            skipped.append(f"`{root}`: not a directory")
            continue
        found = False
        for dirpath, dirnames, filenames in os.walk(root):
            d = Path(dirpath)
            if "summary.json" in filenames:
                dirnames[:] = []
                found = True
                key = d.resolve()
                if key in runs:
                    continue
                run = load_run(d, skipped)
                if run is not None:
                    runs[key] = run
            elif any(m in filenames or m in dirnames for m in _RUN_MARKERS):
                dirnames[:] = []
                found = True
                skipped.append(f"`{d}`: no `summary.json` (killed or still running?)")
            else:
                dirnames[:] = [x for x in dirnames if not x.startswith(".")]
        if not found:
            skipped.append(f"`{root}`: no run directories found")
    ordered: list[Run] = []
    first: dict[tuple[str, str, str, int], Run] = {}
    for k in sorted(runs):
        run = runs[k]
        setting = (run.task, run.method, run.scale, run.seed)
        if setting in first:  # a seed is one sample, however often it ran
            skipped.append(
                f"`{run.path}`: another run of {run.task} {run.method} {run.scale} seed "
                f"{run.seed}; `{first[setting].path}` (the first by path) is the one counted"
            )
            continue
        first[setting] = run
        ordered.append(run)
    label_runs(ordered)
    return ordered, skipped


def label_runs(runs: Sequence[Run]) -> None:
    """Give each run a unique, file-name-safe label ``<task>_<method>_<scale>_s<seed>``."""
    seen: dict[str, int] = {}
    for run in runs:
        method = "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in run.method)
        method = "-".join(p for p in method.split("-") if p)  # roska_fixed-alpha-0.5
        base = f"{run.task}_{method}_{run.scale}_s{run.seed}"
        base = "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in base)
        seen[base] = seen.get(base, 0) + 1
        run.label = base if seen[base] == 1 else f"{base}_{seen[base]}"


#: Config keys that do not change what a run computes (or are expected to differ between seeds).
_IGNORED_KEYS = ("seed", "resume", "progress", "logger", "executor", "mujoco_threads",
                 "torch_threads", "ppo.update_threads", "llm.cache_dir", "llm.api_key_env",
                 "llm.api_base", "llm.timeout_s", "llm.max_retries", "llm.price")


def _flatten(obj: Any, prefix: str = "") -> dict[str, str]:
    if isinstance(obj, dict):
        out: dict[str, str] = {}
        for k, v in obj.items():
            out.update(_flatten(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1]: json.dumps(obj, sort_keys=True)}


def group_differences(runs: Sequence[Run]) -> list[str]:
    """How runs meant to be seeds of one setting differ (one sentence each).

    Names runs without a config, and every config key whose value differs (except seeds,
    resumption, logging, executors and thread counts). A seed occurs once per setting:
    :func:`find_runs` keeps the first run of each.
    """
    with_cfg = [r for r in runs if r.config is not None]
    notes = []
    if 0 < len(with_cfg) < len(runs):
        missing = ", ".join(r.label for r in runs if r.config is None)
        notes.append(f"no `config.yaml` in {missing}: its budget cannot be compared")
    flat = [_flatten(r.config) for r in with_cfg]
    keys = sorted({k for f in flat for k in f})
    for k in keys:
        if any(k == i or k.startswith(i + ".") for i in _IGNORED_KEYS):
            continue
        vals = list(dict.fromkeys(f.get(k, "(absent)") for f in flat))
        if len(vals) > 1:
            notes.append(f"`{k}` differs: " + " vs ".join(vals))
    return notes


# -- the best-so-far curve ------------------------------------------------------------------------
@dataclasses.dataclass
class Curve:
    """Best-so-far task score against cumulative training epochs of one co-evolution run.

    Attributes:
        x: cumulative epochs at each scored point (increasing).
        y: running maximum of the task score at ``x`` (NaN before the first finite score).
        batch_ends: cumulative epochs at the end of each batch.
        total_epochs: epochs of all jobs read (compare with the summary's ``tts_epochs``).
    """

    x: list[float]
    y: list[float]
    batch_ends: list[float]
    total_epochs: float

    def value_at(self, x: float) -> float:
        """The step function's value at ``x`` (last point at or before ``x``; NaN before)."""
        val = math.nan
        for xi, yi in zip(self.x, self.y, strict=True):
            if xi > x:
                break
            val = yi
        return val


def _job_points(job: JobResult, use_scores: bool) -> tuple[list[tuple[int, float]], int]:
    """(epoch offset within the job, score) points of one job, and the job's epochs.

    A search job's records hold only the best trial's epochs and the post-training ones; the
    other trials are placed by their ``epochs`` with their (window-mean) score at their last
    epoch.
    """
    epochs = int(job.epochs)
    points: list[tuple[int, Any]] = []  # scores as recorded: None or NaN are dropped below
    scores: list[Any] = [r.get("task_score") for r in job.records] if use_scores else []
    search = job.search
    x = 0
    if search and search.trials:
        n_post = max(0, epochs - int(search.total_epochs))
        best_recs = scores[: max(0, len(scores) - n_post)] if scores else []
        best = search.best_trial()
        for t in search.trials:
            te = int(t.epochs)
            if best is not None and t.index == best.index and len(best_recs) == te and te > 0:
                points += [(x + k + 1, s) for k, s in enumerate(best_recs)]
            elif use_scores:
                points.append((x + te, t.score))
            x += te
        for s in scores[len(scores) - n_post :] if n_post else []:
            x += 1
            points.append((x, s))
    else:
        for s in scores:
            x += 1
            points.append((x, s))
    return [(px, float(s)) for px, s in points if finite(s)], max(epochs, x)


def execution_order(run: Run) -> list[tuple[int, str, JobResult | None]]:
    """``(batch, job key, result or None)`` in the order the run trained them.

    Batch by batch; within a batch the candidates by index (they may have run in parallel),
    then the winner's extension ``bNN_winner`` if there is one. A baseline without
    ``rounds.json`` gives its jobs in key order, as batch 0.
    """
    out: list[tuple[int, str, JobResult | None]] = []
    if not run.rounds and not run.coevolution:
        return [(0, key, run.jobs[key]) for key in sorted(run.jobs)]
    for entry in sorted(run.rounds, key=lambda e: e.batch):
        b = entry.batch
        for c in sorted(entry.candidates, key=lambda c: c.index):
            if c.job:
                out.append((b, c.job, run.jobs.get(c.job)))
        key = f"b{b:02d}_winner"
        if key in run.jobs:
            out.append((b, key, run.jobs[key]))
    return out


def last_phase_records(run: Run) -> list[dict[str, Any]]:
    """The epoch records of the final policy's last training phase, as the orchestrator kept them.

    The final policy is the winner of batch ``summary.best_batch``: its candidate job's records
    (a search job's: the best trial's epochs, then the training after it), followed by those of
    the winner's extension ``bNN_winner`` when that job exists and finished ``ok`` (what
    ``CoEvolution._extend`` appends). A baseline's one candidate without an extension is its
    one job.

    Args:
        run: the run.

    Returns:
        The records (empty when the batch, its winner or the winner's job result is missing).
    """
    entry = next((e for e in run.rounds if e.batch == run.summary.best_batch), None)
    if entry is None or not entry.winner:
        return []
    winner = next((c for c in entry.candidates if c.name == entry.winner and c.job), None)
    job = run.jobs.get(winner.job) if winner is not None and winner.job else None
    if job is None or job.status != "ok":
        return []
    records = list(job.records)
    ext = run.jobs.get(f"b{entry.batch:02d}_winner")
    if ext is not None and ext.status == "ok":
        records += ext.records
    return records


def has_curve(run: Run) -> bool:
    """Whether :func:`best_so_far_curve` has jobs to follow (a co-evolution run's
    ``rounds.json``, or a baseline's job results)."""
    return bool(run.rounds) or (not run.coevolution and bool(run.jobs))


def best_so_far_curve(run: Run) -> Curve:
    """The run's Fig. 5 curve: running max of every policy's per-epoch score over epochs.

    For a single-policy baseline this is the running max of its one job's per-epoch score.

    x counts the epochs of every job in :func:`execution_order`; y is the running maximum of the
    task scores of the ``ok`` jobs' epochs (failed jobs take epochs but add no score, as they add
    none to the MTS). A job whose result is missing takes the candidate's recorded epochs.
    """
    cand_epochs = {c.job: int(c.epochs) for e in run.rounds for c in e.candidates if c.job}
    xs: list[float] = []
    ys: list[float] = []
    ends: list[float] = []
    best = math.nan
    offset = 0
    last_batch = None
    for batch, key, job in execution_order(run):
        if last_batch is not None and batch != last_batch:
            ends.append(offset)
        last_batch = batch
        if job is None:
            offset += cand_epochs.get(key, 0)
            continue
        points, n = _job_points(job, job.status == "ok")
        for px, s in points:
            best = s if not math.isfinite(best) else max(best, s)
            xs.append(offset + px)
            ys.append(best)
        offset += n
    if last_batch is not None:
        ends.append(offset)
    return Curve(xs, ys, ends, offset)


# -- consistency checks -------------------------------------------------------------------------
def check_run(run: Run) -> list[str]:
    """What in a run's records does not add up (each a sentence; empty when all agree)."""
    notes: list[str] = []
    s = run.summary
    if not run.rounds:
        return notes
    if s.batches != len(run.rounds):
        notes.append(f"summary says {s.batches} batches, `rounds.json` has {len(run.rounds)}")
    fpe = s.frames_per_epoch
    total = 0
    for entry in run.rounds:
        for c in entry.candidates:
            total += int(c.epochs)
            if not c.job:
                continue
            job = run.jobs.get(c.job)
            if job is None:
                notes.append(f"job `{c.job}`: no `result.json`")
                continue
            if job.epochs != c.epochs:
                notes.append(f"job `{c.job}`: {job.epochs} epochs, its candidate says {c.epochs}")
            notes += _check_job(c.job, job, fpe)
    for key, job in run.jobs.items():
        if key.endswith("_winner"):
            total += int(job.epochs)
            notes += _check_job(key, job, fpe)
    if total != s.tts_epochs:
        notes.append(f"`tts_epochs` = {s.tts_epochs} but the jobs' epochs sum to {total}")
    curve = best_so_far_curve(run)
    top = max(curve.y) if curve.y else math.nan
    if math.isfinite(top) and finite(s.mts) and not math.isclose(top, s.mts):
        notes.append(
            f"summary MTS {s.mts:.6g} != best task score over all jobs {top:.6g} "
            "(a non-winner policy or search trial scored higher than theta_best's lineage)"
        )
    return notes


def _check_job(key: str, job: JobResult, fpe: int) -> list[str]:
    notes = []
    n = len(job.records)
    if fpe and job.frames != job.epochs * fpe:
        notes.append(f"job `{key}`: {job.frames} frames != {job.epochs} epochs x {fpe}")
    if job.status != "ok":
        return notes
    epochs: list[Any] = [r.get("epoch") for r in job.records]
    if epochs != sorted(set(epochs)) and not job.search:
        notes.append(f"job `{key}`: its records' epochs are not strictly increasing")
    if job.search:
        n_post = job.epochs - int(job.search.total_epochs)
        best = job.search.best_trial()
        if best is not None and n != best.epochs + n_post:
            notes.append(
                f"job `{key}`: {n} records, expected best trial's {best.epochs} + {n_post} "
                "post epochs"
            )
    elif n != job.epochs:
        notes.append(f"job `{key}`: {n} records for {job.epochs} epochs")
    return notes
