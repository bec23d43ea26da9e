"""A finished run's small records, copied out of its run directory (``results_dir``).

A study commits what a reader needs to check and re-tabulate a run without its checkpoints
or logs: the run layout's :meth:`~roska.rundir.RunLayout.record_files` (config, summary, the
batch records with their candidates, the best reward and its evaluation, every reward's code,
check and the designer's raw replies), and each training job's ``result.json`` with the per-epoch records cut to :data:`EPOCH_KEYS` (the learning
curve), one record per line (the losses, per-term means and frame counts stay in the run
directory: frames are ``epoch x frames_per_epoch``). Checkpoints
(``*.pt``), TorchScript files, logs and prompts are left out: they are large and re-made by
re-running the same seed.

The copy is written beside the destination and renamed into place, so a reader never sees a
half-written one; a run whose destination already holds its finished records is skipped by
``roska.main`` (:func:`published_summary`).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from roska.config import Config
from roska.records import CorruptRecord, RecordError, Summary, read_json, strict
from roska.rundir import IGNORED_KEYS, RunDirError, RunLayout, config_diff, load_saved_config

#: the keys each per-epoch record of a job's ``result.json`` keeps
EPOCH_KEYS = ("epoch", "task_score", "reward", "wall_s", "unstable")


def _trimmed_result(src: Path, dst: Path) -> None:
    """``src``'s job result with each epoch record cut to :data:`EPOCH_KEYS`, one per line."""
    data = read_json(src)
    records = data.pop("records", []) if isinstance(data, dict) else []
    if not isinstance(records, list):
        records = []
    rows = [
        json.dumps(strict({k: r[k] for k in EPOCH_KEYS if k in r}), allow_nan=False,
                   separators=(",", ":"))
        for r in records if isinstance(r, dict)
    ]
    head = json.dumps(strict(data), allow_nan=False, separators=(",", ":"))[:-1]
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_text(head + ',"records":[\n' + ",\n".join(rows) + "\n]}\n")


def publish(run_dir: str | os.PathLike[str], dest: str | os.PathLike[str]) -> Path:
    """Copy the small records of the finished run in ``run_dir`` to ``dest`` (replaced whole).

    Args:
        run_dir: a run directory holding a finished run's ``summary.json``.
        dest: the folder to write (e.g. ``results/cpu/ant_roska_seed0``).

    Returns:
        ``dest``.

    Raises:
        RecordError: ``run_dir`` holds no finished run.
    """
    run_dir, dest = Path(run_dir), Path(dest)
    layout = RunLayout(run_dir)
    summary = layout.summary_file
    if not summary.exists() or Summary.load(summary).status != "finished":
        raise RecordError(f"{run_dir}: no finished run to publish (summary.json status)")
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", dir=dest.parent))
    try:
        for f in layout.record_files():
            out = tmp / f.relative_to(layout.root)
            out.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, out)
        for job in layout.job_dirs():
            res = layout.result_file(job)
            if res.is_file():
                _trimmed_result(res, tmp / res.relative_to(layout.root))
        os.chmod(tmp, 0o755)
        old = None
        if dest.exists():
            old = dest.with_name(f".{dest.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            dest.rename(old)
        tmp.rename(dest)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return dest


def published_summary(dest: str | os.PathLike[str], cfg: Config) -> Summary | None:
    """The summary of ``cfg``'s finished run published in ``dest``, or ``None`` (not there).

    Raises:
        RunDirError: ``dest`` holds the records of another config (names the keys that differ:
            a results folder holds one experiment per name).
        RecordError: its ``summary.json`` or ``config.yaml`` is damaged (names the file).
    """
    dest = Path(dest)
    path = dest / "summary.json"
    if not path.exists():
        return None
    try:
        summary = Summary.load(path)
    except CorruptRecord as err:
        raise RecordError(f"{err}; or delete {dest} to run it again") from None
    if not (dest / "config.yaml").exists():
        raise RecordError(f"{dest}: summary.json without config.yaml; delete {dest} to run it "
                          "again")
    diff = config_diff(load_saved_config(dest), cfg, ignore=IGNORED_KEYS)
    if diff:
        raise RunDirError(
            f"{dest} holds the records of another config, which differs in: {'; '.join(diff)}."
            f" Delete it to run this config, or choose another results_dir"
        )
    return summary if summary.status == "finished" else None


__all__ = ["EPOCH_KEYS", "publish", "published_summary"]
