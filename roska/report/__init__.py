"""Markdown report with tables and plots from finished run directories.

Usage::

    python -m roska.report RUN_DIR... [--out DIR] [--readme README | --check README]

Each ``RUN_DIR`` is a run directory (one holding ``summary.json``) or any folder above some, such
as a Hydra multirun sweep (``multirun/<date>/``) or the committed records of a study
(``results/cpu/``: summaries, rounds, job results and reward code, without checkpoints or logs):
it is searched recursively, and directories that look like runs but have no ``summary.json``
(killed or still running) are skipped with a note. The report goes to ``DIR/report.md``
(default ``./report/``), its PNGs next to it, and the path of the markdown file is printed. It
holds: the runs included (path, task, method, scale, seed, MTS, TTS, wall time, LLM tokens and
cost) and what in their records does not add up; Table 1 (MTS, the final window: the mean
task score of the kept policy's last 10 % of epochs, and the held-out evaluation, mean ± 95%
t-interval over seeds, per scale); paired differences against Eureka and roska_frozen, each
with its paired t-test and the p-value Holm-adjusted over its table's column; Table 3 (TTS
epochs and frames and their ratio to Eureka's); the HNS of Eq. 11 from mean MTS (``hns.png``,
where human and sparse runs exist; ``undefined`` where human − sparse is not resolved from
zero); each method's MTS and evaluation against its TTS and sequential epochs
(``budget_<task>_<scale>.png``, the matched baselines); the best-so-far score against
cumulative epochs of every run, co-evolution runs and single-policy baselines
(``curves_<task>.png``, Fig. 5); each evolved candidate's alpha trials with the GP posterior
(``alpha_<run>_b<NN>.png``) and the alphas chosen per batch; and per co-evolution run the
batch outcomes and the diffs between consecutive best rewards.

``DIR/results.md`` is the README's compact results section (:mod:`roska.report.readme`), a pure
function of the records: Table 1, ROSKA's paired differences with a Holm-adjusted verdict
(against Eureka, roska_frozen and each matched baseline), Table 2, the alphas chosen per batch
and Table 3 where such runs exist, HNS, the wall time
per method, the figures, and the findings in words. ``--readme README`` rewrites the lines
between README's ``<!-- roska.report results: begin -->`` and ``<!-- roska.report results:
end -->`` with it (figure links relative to README's folder); ``--check README`` writes nothing
into README and exits 1 with a unified diff when that section differs from the records (give it
the ``--out`` that ``--readme`` had).

Where a folder given holds ``preregistration.json`` (a study's pre-registration:
:mod:`roska.report.prereg`), ``report.md`` and ``results.md`` start with the pre-registered
comparisons (each family's paired tests, Holm-adjusted within the family, the verdicts by a
fixed rule, and whether the runs' first commits descend from the registered one), then a line
saying that everything below is exploratory; a bad file is an error (exit code 2). For example::

    python -m roska.main -m task=ant method=roska,eureka,human,sparse seed=0,1,2
    python -m roska.report multirun/2026-12-13_10-00-00 --out report/ant
    python -m roska.report results/cpu --out results/cpu/figures --readme README.md
"""

from roska.report.build import build_report, write_report
from roska.report.runs import Run, best_so_far_curve, find_runs, load_run

__all__ = ["Run", "best_so_far_curve", "build_report", "find_runs", "load_run", "write_report"]
