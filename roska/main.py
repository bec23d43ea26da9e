"""Entry point: ``python -m roska.main task=humanoid method=roska scale=small seed=3``.

``python -m roska.main resume=<run dir>`` continues an interrupted run in its own directory;
``resume=auto`` continues the run in Hydra's own directory when it holds one of the same config
(the study: ``python -m roska.main -m +study=cpu``, README). With ``results_dir`` a finished
run copies its small records there (:mod:`roska.publish`), and a run already there is skipped.
Every method, baselines included, is a schedule (``conf/method/*.yaml``) run by the same
:class:`~roska.evolution.orchestrator.CoEvolution`; this module builds its components once
(task card, designer, executor, run-level logger) and injects them.

A run owns its directory (:mod:`roska.rundir`): it holds the directory's lock while it runs; a
new run starts only in an empty directory; ``resume=DIR`` runs DIR's own config with only the
overrides that do not change the experiment, and a finished run's resume reports its summary.
"""

from __future__ import annotations

import logging
import math
import multiprocessing as mp
import os
import secrets
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from roska.config import (
    CONF_DIR,
    Config,
    ConfigError,
    check_config_keys,
    check_override_keys,
    register_configs,
    row_dir_name,
    to_dataclass,
)
from roska.envs import task_card, task_class
from roska.evolution.executors import make_executor
from roska.evolution.orchestrator import CoEvolution, RoundFailed, designer_for
from roska.evolution.store import RunStore
from roska.evolution.workers import WorkerLimits
from roska.llm.base import LLMError
from roska.procs import die_with_parent, fix_torch_threads
from roska.publish import publish, published_summary
from roska.records import CorruptRecord, RecordError, Summary
from roska.rl.loggers import close_logger, make_logger_for
from roska.rl.update import BF16_FLAGS, native_bfloat16
from roska.rundir import (
    RunLayout,
    RunLock,
    check_new_run_dir,
    describe_run_dir,
    holds_run_of,
    resume_config,
)

log = logging.getLogger(__name__)


def finished_summary(run_dir: Path) -> Summary | None:
    """The summary of a run in ``run_dir`` that finished (``None``: unfinished or stopped)."""
    path = RunLayout(run_dir).summary_file
    if not path.exists():
        return None
    try:
        s = Summary.load(path)
    except CorruptRecord as err:
        log.warning("%s: the run's records are read again and it is written anew", err)
        return None
    return s if s.status == "finished" else None


def run(cfg: Config, run_dir: Path, resumed: bool = False) -> Summary:
    """Run ``cfg`` with outputs under ``run_dir``, holding its lock; returns the summary.

    A new run (``resumed=False``) needs an empty directory; a resumed run that had finished
    returns its summary and runs nothing. The process's torch threads are fixed first
    (``cfg.torch_threads``; the workers fix theirs alike), whatever the launcher left. With
    ``cfg.results_dir``, a run published there already is skipped, and a finished run is
    published there (also one that had finished before).
    """
    fix_torch_threads(cfg.torch_threads)
    if cfg.ppo.update_precision == "bfloat16" and native_bfloat16() is False:
        log.warning(
            "ppo.update_precision=bfloat16 on a CPU without bfloat16 instructions (none of %s "
            "in /proc/cpuinfo): the update runs slower than in float32",
            ", ".join(BF16_FLAGS),
        )
    try:
        task_class(cfg.task.name, cfg.task.module)  # imports task.module; an unknown task fails here
    except KeyError as err:
        raise ConfigError(f"task.name: {err.args[0] if err.args else err}") from None
    dest = Path(cfg.results_dir) / run_dir.name if cfg.results_dir else None
    if dest is not None:
        present = published_summary(dest, cfg)
        if present is not None:
            log.info("%s holds this run's finished records: skipped", dest)
            return present
    summary = _run_locked(cfg, run_dir, resumed)
    if dest is not None and summary.status == "finished":
        publish(run_dir, dest)
        log.info("records published to %s", dest)
    return summary


def _run_locked(cfg: Config, run_dir: Path, resumed: bool) -> Summary:
    lock = RunLock(run_dir)
    with lock:
        if not resumed:
            check_new_run_dir(run_dir, cfg)
        else:
            done = finished_summary(run_dir)
            if done is not None:
                return done
        RunStore(run_dir, lock).save_config(cfg)
        card = task_card(cfg.task.name, cfg.task.kwargs, cfg.task.description)
        designer = designer_for(cfg, run_dir, lazy=resumed)
        logger = make_logger_for(cfg.logger, run_dir)
        e = cfg.executor
        limits = WorkerLimits(e.memory_gb, e.stall_timeout_s, e.stall_factor)
        executor = make_executor(e.kind, e.workers, e.address, limits,
                                 threads=cfg.torch_threads)
        total = cfg.method.num_rounds(cfg.scale) * cfg.method.num_samples(cfg.scale)
        try:
            with tqdm(total=total, desc=f"{cfg.task.name}/{cfg.method.name}", unit="cand",
                      disable=not cfg.progress) as bar:
                runner = CoEvolution(cfg, run_dir, designer=designer, executor=executor,
                                     card=card, logger=logger, progress=bar, lock=lock)
                return runner.run()
        finally:
            executor.close()
            close_logger(logger)


def resolve(
    dcfg: DictConfig, overrides: Sequence[str] | None = None
) -> tuple[Config, Path, bool]:
    """The config, the run directory and whether the run resumes.

    Hydra's output directory for a new run; for ``resume=DIR``, DIR and its own config with
    the command line's safe overrides (:func:`roska.rundir.resume_config`); for
    ``resume=auto``, Hydra's output directory, resumed when it holds a run of this config.

    Args:
        dcfg: the composed config.
        overrides: the command line's overrides (default: Hydra's).
    """
    cfg = to_dataclass(dcfg)
    if cfg.resume is None:
        return cfg, Path(HydraConfig.get().runtime.output_dir), False
    if cfg.resume == "auto":
        run_dir = Path(HydraConfig.get().runtime.output_dir)
        cfg.resume = None
        return cfg, run_dir, holds_run_of(run_dir, cfg)
    run_dir = Path(cfg.resume).expanduser().resolve()
    if overrides is None:
        overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    return resume_config(run_dir, dcfg, overrides), run_dir, True


class RunFailedError(RuntimeError):
    """A job of a sweep failed with one of :data:`REPORTED` (its message)."""


#: errors that are the user's to act on: one message (it says what to do), exit status 1
REPORTED = (ConfigError, RecordError, RoundFailed, LLMError)


def stop_with_launcher() -> bool:
    """Make a job that a launcher runs in a worker process stop with the launcher's process.

    Hydra's joblib launcher trains each job in a loky worker, which goes on with its job when
    only the Hydra process is stopped (a ``kill``, a scheduler's SIGTERM to the PID it
    started): the run stopped by the user would train on, holding its directory's lock. A job
    in a child that :mod:`multiprocessing` started gets ``PR_SET_PDEATHSIG`` instead (its
    training workers have theirs), so it ends with its launcher, as the basic launcher's jobs
    do; a checkpoint or record is never half written (each is renamed into place).

    Returns:
        Whether this process is such a worker and the kernel took the request.
    """
    launcher = mp.parent_process()
    if launcher is None or launcher.pid != os.getppid():
        return False
    return die_with_parent(launcher.pid)


def announce(cfg: Config, run_dir: Path, resumed: bool) -> str:
    """The first line a run prints: what runs, and where (for a resume: what it holds)."""
    what = f"{cfg.task.name} {cfg.method.name} scale={cfg.scale.name} seed={cfg.seed}"
    if not resumed:
        return f"roska: {what} -> {run_dir}"
    return f"roska: resuming {what} in {run_dir} ({describe_run_dir(run_dir)})"


def _remove_unused(hydra_dir: Path, run_dir: Path | None) -> None:
    """Remove Hydra's output directory when no run used it: a start that failed before the run
    wrote anything, or a ``resume=DIR`` (which runs in DIR). Only a directory holding nothing
    but Hydra's own files (``.hydra/``, the job's log) and an unused lock is removed, then its
    parents while they are empty, up to the working directory."""
    if run_dir is not None and run_dir == hydra_dir and (hydra_dir / "config.yaml").exists():
        return
    if not hydra_dir.is_dir() or not set(os.listdir(hydra_dir)) <= _HYDRA_ONLY | {
        f"{HydraConfig.get().job.name}.log"
    }:
        return
    shutil.rmtree(hydra_dir, ignore_errors=True)
    cwd = Path.cwd().resolve()
    parent = hydra_dir.resolve().parent
    while parent != cwd and cwd in parent.parents and not any(parent.iterdir()):
        parent.rmdir()
        parent = parent.parent


#: what Hydra (and an unused run lock) leaves in an output directory no run wrote to
_HYDRA_ONLY = frozenset({".hydra", ".lock"})


def main() -> float:
    """``python -m roska.main`` / ``roska-train``: checks the command line's keys, then runs
    :func:`hydra_main` under Hydra."""
    try:
        check_override_keys(sys.argv[1:])
    except ConfigError as err:
        raise SystemExit(f"roska: ConfigError: {err}") from None
    return hydra_main()


@hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")
def hydra_main(dcfg: DictConfig) -> float:
    stop_with_launcher()
    hydra_dir = Path(HydraConfig.get().runtime.output_dir)
    run_dir = None
    try:
        check_config_keys(dcfg)
        cfg, run_dir, resumed = resolve(dcfg)
        outside = cfg.outside_design()
        if outside is not None:
            # a sweep's job that the study does not run: nothing written (Hydra's directory
            # is removed below)
            print(f"roska: {outside}: skipped", flush=True)
            run_dir = None
            return math.nan
        print(announce(cfg, run_dir, resumed), flush=True)
        s = run(cfg, run_dir, resumed)
    except KeyboardInterrupt:
        where = f" python -m roska.main resume={run_dir}" if run_dir is not None else ""
        print(f"\nroska: interrupted; nothing finished is lost. Continue with:{where}",
              file=sys.stderr, flush=True)
        raise SystemExit(130) from None
    except REPORTED as err:
        message = f"roska: {type(err).__name__}: {err}"
        if HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN:
            # a SystemExit in one job of a joblib sweep stops its other jobs; an exception
            # marks only this job failed (Hydra raises it once the sweep's jobs are done)
            log.error(message)
            raise RunFailedError(message) from None
        raise SystemExit(message) from None
    finally:
        _remove_unused(hydra_dir, run_dir)
    print(final_line(s, run_dir))
    return float(s.mts)


def final_line(s: Summary, run_dir: Path) -> str:
    """The last line of a run: its held-out score first (the number to read), then the MTS."""
    held = ""
    if not math.isnan(s.eval_score):
        lo, hi = s.eval_ci95 if s.eval_ci95 else (math.nan, math.nan)
        held = (f"held-out {s.eval_score:.4f} (95% CI [{lo:.4f}, {hi:.4f}], {s.eval_episodes} "
                "episodes), ")
    return (
        f"{s.task} {s.method} scale={s.scale} seed={s.seed}: {held}"
        f"MTS = {s.mts:.4f} (TTS {s.tts_epochs} epochs) -> {run_dir}"
    )


register_configs()
# the unique tail of a default run directory (conf/config.yaml's hydra.run.dir): cached, one
# value per process, and Hydra copies its resolver cache into every job of a sweep
OmegaConf.register_new_resolver("roska_unique", lambda: secrets.token_hex(3), use_cache=True,
                                replace=True)
# a method row's part of the study's run directory names (conf/study/cpu.yaml)
OmegaConf.register_new_resolver("roska_row", row_dir_name, replace=True)

if __name__ == "__main__":
    main()
