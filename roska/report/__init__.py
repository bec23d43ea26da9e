"""Markdown report with tables and plots from finished run directories.

Usage::

    python -m roska.report RUN_DIR... [--out DIR]

Each ``RUN_DIR`` is a run directory (one holding ``summary.json``) or any folder above some, such
as a Hydra multirun sweep (``multirun/<date>/``): it is searched recursively, and directories that
look like runs but have no ``summary.json`` (killed or still running) are skipped with a note. The
report goes to ``DIR/report.md`` (default ``./report/``), its PNGs next to it, and the path of the
markdown file is printed. It holds: the runs included (path, task, method, scale, seed, MTS, TTS,
wall time, LLM tokens and cost) and what in their records does not add up; Table 1 (MTS, mean ±
sample std over seeds, per scale); Table 3 (TTS epochs and frames and their ratio to Eureka's);
the HNS of Eq. 11 from mean MTS (``hns.png``, where human and sparse runs exist); the
best-so-far score against cumulative epochs of the co-evolution runs (``curves_<task>.png``,
Fig. 5); each evolved candidate's alpha trials with the GP posterior
(``alpha_<run>_b<NN>.png``); and per co-evolution run the batch outcomes and the diffs between
consecutive best rewards. For example::

    python -m roska.main -m task=ant method=roska,eureka,human,sparse seed=0,1,2
    python -m roska.report multirun/2026-12-13_10-00-00 --out report/ant
"""

from roska.report.build import build_report, write_report
from roska.report.runs import Run, best_so_far_curve, find_runs, load_run

__all__ = ["Run", "best_so_far_curve", "build_report", "find_runs", "load_run", "write_report"]
