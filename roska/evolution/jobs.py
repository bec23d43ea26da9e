"""Training jobs: the unit of work the orchestrator hands to an executor.

A :class:`TrainJob` is plain data (configs, a reward given by name or by its check record, the
path of a start state, the task's sizes), so it can run in this process, a process pool or a Ray
worker, and its result does not depend on where: every job is seeded by its own ``seed``.
Results are written next to the job (``result.json`` + ``state.pt``), which is also what makes a
killed run resumable: a job whose result exists is loaded, not run again, and a killed job
continues from its last checkpoint (:data:`CHECKPOINT`, every ``checkpoint_s`` seconds): in its
final training phase it trains the epochs it had left exactly as it would have, in its alpha
search it replays the trials it had finished and trains the rest.

A reward is loaded once per job, from the :class:`~roska.records.RewardCheck` the orchestrator
wrote when it checked it (hashes verified, the saved TorchScript function loaded): no static
checks, compile or dry run again, however many alpha trials the job runs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch
from tensorboard.compat.proto.event_pb2 import Event, SessionLog
from torchrl.record.loggers import TensorboardLogger

from roska.config import FitnessConfig, MethodConfig, PPOConfig, TaskConfig
from roska.envs import task_class
from roska.envs.card import TaskCard
from roska.evolution.keep import Keeper, Validate, validator
from roska.evolution.policy import (
    Objective,
    TrainedPolicy,
    evolve_policy,
    fitness_objective,
    fresh_init_state,
    window_objective,
)
from roska.evolution.search import EvalResult, Evaluate, search_for
from roska.fitness import Fitness, beats
from roska.records import (
    JobResult,
    PhaseCheckpoint,
    RewardSpec,
    SearchCheckpoint,
    SearchRecord,
    checkpoint_from_dict,
)
from roska.reward.builtin import builtin_reward
from roska.reward.pipeline import load_checked_reward
from roska.rl.loggers import make_logger_for
from roska.rl.trainer import EpochRecord, PPOTrainer, TrainingFailed
from roska.rl.transforms import RewardFunction
from roska.torch_state import clean_torch_state, torch_threads

log = logging.getLogger(__name__)


@dataclasses.dataclass
class SearchPlan:
    """A policy-evolution search: fuse theta_best with theta_0, search alpha, then train on.

    Attributes:
        method: the method row (its search, J, initial points, score window).
        epochs: the budget of each alpha evaluation.
        init_seed: seed of ``theta_0``.
    """

    method: MethodConfig
    epochs: int
    init_seed: int


@dataclasses.dataclass
class TrainJob:
    """One policy to train (from scratch, from a state, or through an alpha search).

    Attributes:
        key: unique name within the run (also its directory name).
        task, ppo: configs; ``num_envs``/``mujoco_threads`` size the env.
        reward: what to train on.
        seed: seeds env copies, network init and sampling of this job.
        epochs: epochs to train after the start (or after the search, for ``search`` jobs).
        out_dir: where ``result.json`` and ``state.pt`` go.
        card: the task's card (its sizes for ``theta_0``, its reward-state spec for the
            reward's signature).
        start_state: path of a trainer state to start from (``None``: from scratch).
        search: ``None``, or the policy-evolution search (``start_state`` is theta_best).
        torch_threads: intra-op threads for this job's updates (0: leave as is).
        logger: ``csv`` | ``tensorboard`` | ``both`` | ``none``: torchrl loggers of the job's
            final training phase, under ``out_dir``.
        reward_max_step_ms: the reward's time limit per env step (``reward.max_step_ms``;
            0: none).
        checkpoint_s: while the job trains (its alpha search, after a trial; its final
            phase, after an epoch), a checkpoint (:data:`CHECKPOINT`) is written every this
            many seconds (0: none); a job started again in the same directory continues from
            it (:func:`run_job`).
        fitness: the fitness its epochs are scored by (:mod:`roska.fitness`).
        keep: ``best`` keeps the state the fitness scored (``state.pt``; the end state is
            ``last.pt``), ``last`` the end state (:class:`~roska.config.PolicyConfig`).
        history: task scores of the phase this job continues (a winner's extension continues
            its candidate's records): windows and noise run over them.
        validation_seed: the run's seed, which picks the validation episodes.
    """

    key: str
    task: TaskConfig
    ppo: PPOConfig
    num_envs: int
    mujoco_threads: int
    reward: RewardSpec
    seed: int
    epochs: int
    out_dir: str
    card: TaskCard | None = None
    start_state: str | None = None
    search: SearchPlan | None = None
    torch_threads: int = 0
    logger: str = "none"
    reward_max_step_ms: float = 0.0
    checkpoint_s: float = 0.0
    fitness: FitnessConfig = dataclasses.field(default_factory=FitnessConfig)
    keep: str = "last"
    history: list[float] = dataclasses.field(default_factory=list)
    validation_seed: int = 0


#: a job's checkpoint (of its alpha search or its final training phase), in its directory (removed
#: when it finishes): a :class:`~roska.records.SearchCheckpoint` or
#: :class:`~roska.records.PhaseCheckpoint`
CHECKPOINT = "checkpoint.pt"
#: ``stage`` of a checkpoint written during a job's alpha search
SEARCH_STAGE = SearchCheckpoint.STAGE
#: TrainJob fields that do not change what a job trains (where it writes, how it logs, the
#: threads: MuJoCo simulates each copy alike on any number; torch may round some kernels
#: differently, so a job resumed under another executor's thread count continues with it),
#: left out of its fingerprint
_NOT_TRAINING = ("out_dir", "logger", "mujoco_threads", "checkpoint_s", "torch_threads")


class CheckpointMismatch(RuntimeError):
    """A job directory's checkpoint is not of this job, or does not load."""


def job_fingerprint(job: TrainJob) -> str:
    """SHA-256 of everything in ``job`` that decides what it trains (not where it writes)."""
    d = {k: v for k, v in dataclasses.asdict(job).items() if k not in _NOT_TRAINING}
    text = json.dumps(d, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def checkpoint_path(job: TrainJob) -> Path:
    """Where ``job``'s checkpoint is written while it trains."""
    return Path(job.out_dir) / CHECKPOINT


def load_checkpoint(job: TrainJob) -> PhaseCheckpoint | SearchCheckpoint | None:
    """``job``'s checkpoint, if its directory holds one (``None``: none).

    Raises:
        CheckpointMismatch: the file does not load, is of another layout, or was written by
            another job (another reward, seed, config or start state): the message says which.
    """
    path = checkpoint_path(job)
    if not path.is_file():
        return None
    try:
        raw = torch.load(path, weights_only=False)
    except Exception as err:  # noqa: BLE001 - any unreadable file is one to set aside
        raise CheckpointMismatch(
            f"its checkpoint {path} does not load ({type(err).__name__}: truncated or damaged?)"
        ) from err
    try:
        ckpt = checkpoint_from_dict(raw)
    except ValueError as err:
        raise CheckpointMismatch(f"its checkpoint {path} is {err}") from None
    if ckpt.job != job_fingerprint(job):
        raise CheckpointMismatch(
            f"its checkpoint {path} was written by another job (its reward, seed, configs or "
            "start state differ)"
        )
    return ckpt


def truncate_csv_scalars(log_dir: Path, last_step: int) -> None:
    """Drop the lines of steps after ``last_step`` from the CSV scalars under ``log_dir``
    (torchrl's ``CSVLogger`` appends: a resumed job would repeat the steps after its
    checkpoint)."""
    root = log_dir / "logs" / "scalars"
    if not root.is_dir():
        return
    for f in root.rglob("*.csv"):
        lines = f.read_text().splitlines(keepends=True)
        keep = []
        for line in lines:
            step, comma, _ = line.partition(",")
            if not (comma and line.endswith("\n") and step.isdigit()) or int(step) > last_step:
                break  # steps only rise: the rest is the killed attempt's (or half a line)
            keep.append(line)
        tmp = f.with_suffix(".csv.tmp")
        tmp.write_text("".join(keep))
        os.replace(tmp, f)


def purge_tensorboard_after(logger: Any, last_step: int) -> None:
    """Mark a restart at ``last_step + 1`` in a TensorBoard logger's new event file.

    TensorBoard drops the points of earlier event files from that step on (a ``SessionLog``
    ``START`` event, as ``SummaryWriter(purge_step=...)`` writes), so the killed attempt's
    steps after the checkpoint are not shown beside the resumed ones.
    """
    for lg in getattr(logger, "loggers", [logger]):
        if isinstance(lg, TensorboardLogger):
            writer = lg.experiment._get_file_writer()
            writer.add_event(Event(step=last_step + 1, session_log=SessionLog(status=SessionLog.START)))
            writer.flush()


def result_path(job: TrainJob) -> Path:
    """Where ``job``'s :class:`~roska.records.JobResult` is stored."""
    return Path(job.out_dir) / "result.json"


def load_result(job: TrainJob) -> JobResult | None:
    """The stored result of ``job`` if it completed before (resume), else ``None``.

    Raises:
        RecordError: the stored result is unreadable or of another schema version.
    """
    p = result_path(job)
    return JobResult.load(p) if p.exists() else None


def run_job(job: TrainJob, progress: Callable[[float], None] | None = None) -> JobResult:
    """Run ``job`` (or load its stored result) and return its result.

    The job starts from torch's default global state (grad mode on, float32, no anomaly
    detection or deterministic algorithms, the RNG seeded from ``job.seed``:
    :func:`roska.torch_state.clean_torch_state`), whatever an earlier job in the same worker
    left, and leaves it at the defaults. The whole job runs with ``job.torch_threads`` intra-op
    threads (0: as the process has it):
    some of torch's CPU kernels round differently with another thread count, so bitwise equal
    results across executors need the same count (the process pool uses 1).

    Args:
        job: the job.
        progress: called with each epoch's wall seconds after every epoch the job trains
            (alpha trials included): the worker pool's heartbeat.
    """
    done = load_result(job)
    if done is not None:
        return done
    with torch_threads(job.torch_threads), clean_torch_state(job.seed):
        return _run_job(job, progress)


#: exceptions that are the machine's or the run's, not the candidate's: retried on resume
INFRASTRUCTURE_ERRORS: tuple[type[BaseException], ...] = (
    MemoryError, OSError, KeyboardInterrupt, CheckpointMismatch,
)


def fault_of(err: BaseException) -> str:
    """``"infrastructure"`` for an error of the machine or the run (out of memory outside the
    reward, a full disk or a missing file, an interrupt), ``"candidate"`` for anything else a
    job raises (its reward's code, a search where every alpha failed)."""
    return "infrastructure" if isinstance(err, INFRASTRUCTURE_ERRORS) else "candidate"


def _code_reward(job: TrainJob) -> RewardFunction | None:
    """The job's checked reward, loaded once (``None`` for a built-in: it needs its task)."""
    if job.reward.kind == "builtin":
        return None
    if not job.reward.check or job.card is None:
        raise ValueError(f"job {job.key}: reward {job.reward.name!r} needs its check record and card")
    return load_checked_reward(job.reward.check, job.card.reward_state_spec)


def _run_job(job: TrainJob, progress: Callable[[float], None] | None = None) -> JobResult:
    result = _JobRun(job, progress).run()
    result.save(result_path(job))
    checkpoint_path(job).unlink(missing_ok=True)  # the result supersedes it
    return result


class _JobRun:
    """One run of a job: resume or start (alpha search, start state), train, save.

    Holds what the job's result accumulates: the records and counts before the final phase,
    the search's record and best trial, the trainer of the final phase and its keeper.
    """

    def __init__(self, job: TrainJob, progress: Callable[[float], None] | None) -> None:
        self.job, self.out = job, Path(job.out_dir)
        self.on_epoch = None if progress is None else (lambda rec: progress(rec.wall_s))
        self.records: list[dict[str, Any]] = []
        self.search: SearchRecord | None = None
        self.best_trial: TrainedPolicy | None = None
        self.epochs = self.frames = self.validation_frames = 0
        self.trainer: PPOTrainer | None = None
        self.keeper: Keeper | None = None
        self.code_reward: RewardFunction | None = None
        self._validate: Validate | None = None
        self._eval_task: Any = None

    def make_trainer(self, logger: Any = None) -> PPOTrainer:
        """A trainer of the job's task, reward, PPO config and seed."""
        job = self.job
        task = self._task(job.num_envs, job.seed)
        reward = (self.code_reward if self.code_reward is not None
                  else builtin_reward(job.reward.name, task))
        return PPOTrainer(task, reward, job.ppo, seed=job.seed, logger=logger,
                          on_epoch=self.on_epoch, reward_max_step_ms=job.reward_max_step_ms)

    def _task(self, num_envs: int, seed: int | None) -> Any:
        job = self.job
        # task_class imports task.module first: a worker process starts without your task
        return task_class(job.task.name, job.task.module)(
            num_envs=num_envs, seed=seed, nthread=job.mujoco_threads, **job.task.kwargs,
        )

    def make_keeper(self, trainer: PPOTrainer, epochs: int,
                    history: list[float] | None = None,
                    state: dict[str, Any] | None = None) -> Keeper:
        """The keeper of one training phase of this job (a trial, or the final phase)."""
        f = self.job.fitness
        if f.name == "validation" and self._validate is None:
            self._eval_task = self._task(min(f.episodes, 16), None)
            self._validate = validator(self._eval_task, self.job.ppo, f.episodes,
                                       self.job.validation_seed)
        keeper = Keeper(trainer, f, self.job.keep == "best", epochs,
                        history=self.job.history if history is None else history,
                        validate=self._validate, state=state)
        return keeper

    def run(self) -> JobResult:
        self.out.mkdir(parents=True, exist_ok=True)
        status, reason, fault = "ok", "", ""
        try:
            self.code_reward = _code_reward(self.job)
            ckpt = load_checkpoint(self.job)
            if isinstance(ckpt, PhaseCheckpoint):  # the final phase of an attempt that stopped
                phase, since = self._resume(ckpt), None
            else:
                phase, since = [], self._start(ckpt)
            status, reason = self._train(phase, since)
            fault = "candidate" if status == "failed" else ""
        except Exception as err:  # a search where every alpha failed, a reward that won't load
            status, reason, fault = "failed", f"{type(err).__name__}: {err}", fault_of(err)
            if self.search is None and hasattr(err, "trials"):
                self.epochs += sum(t.epochs for t in err.trials)
                self.frames += sum(t.frames for t in err.trials)
        result = JobResult(
            key=self.job.key, status=status, reason=reason, fault=fault, records=self.records,
            search=self.search, epochs=self.epochs, frames=self.frames,
        )
        if self.trainer is not None:
            if status == "ok":
                self._save(result)
            self.trainer.close()
        if self._eval_task is not None:
            self._eval_task.close()
        result.validation_frames = self.validation_frames + (
            self.keeper.validation_frames if self.keeper is not None else 0)
        return result

    def _save(self, result: JobResult) -> None:
        """``state.pt`` (the kept state) and, where it differs, ``last.pt`` (the end state)."""
        trainer, keeper = self.trainer, self.keeper
        assert trainer is not None and keeper is not None
        fit, kept, offset = keeper.fitness(), keeper.kept, len(self.records) - keeper.done
        trial = self.best_trial
        if trial is not None and beats(trial.fitness, fit):
            fit, kept, offset = trial.fitness, trial.kept, 0
        result.fitness, result.fitness_se = fit.value, fit.se
        result.state_path = str(self.out / "state.pt")
        if kept is None:  # policy.keep=last, or no epoch was ever picked
            trainer.save(result.state_path)
            result.best_epoch = len(self.records)
            return
        _atomic_save(kept, Path(result.state_path))
        result.best_epoch = offset + fit.state_epochs
        result.last_state_path = str(self.out / "last.pt")
        trainer.save(result.last_state_path)

    def _resume(self, ckpt: PhaseCheckpoint) -> list[dict[str, Any]]:
        """The trainer as the checkpoint left it; returns the phase's records so far."""
        if ckpt.search is not None:
            self.search = SearchRecord.from_json(ckpt.search)
        self.records = list(ckpt.records)
        self.epochs, self.frames = ckpt.epochs, ckpt.frames
        self.validation_frames = ckpt.validation_frames
        if ckpt.best_trial is not None:
            self.best_trial = _trial_from_dict(ckpt.best_trial)
        truncate_csv_scalars(self.out, ckpt.log_step)
        logger = make_logger_for(self.job.logger, self.out)
        purge_tensorboard_after(logger, ckpt.log_step)
        self.trainer = self.make_trainer(logger)
        self.trainer.load_resume_state(ckpt.trainer)
        self.keeper = self.make_keeper(self.trainer, self.job.epochs, self._history(),
                                       state=ckpt.keeper)
        return list(ckpt.phase)

    def _history(self) -> list[float]:
        """Task scores of the phase before the final training: the job's, then its best trial's."""
        return list(self.job.history) + [float(r["task_score"]) for r in self.records]

    def _start(self, searched: SearchCheckpoint | None) -> float | None:
        """The final phase's trainer, from scratch, the start state or the search's best.

        Returns when the search last wrote a checkpoint (``None``: no search).
        """
        job = self.job
        start = torch.load(job.start_state, weights_only=False) if job.start_state else None
        since = None
        if job.search is not None:
            start, since = self._search(start, searched)
        self.trainer = self.make_trainer(make_logger_for(job.logger, self.out))
        if start is not None:
            self.trainer.load_state_dict(start)
        self.keeper = self.make_keeper(self.trainer, job.epochs, self._history())
        return since

    def _objective(self) -> Objective:
        """``s(alpha)``: under ``mts`` the paper's window mean, else the trial's fitness."""
        plan = self.job.search
        assert plan is not None
        if self.job.fitness.name == "mts":
            return window_objective(plan.method.score_window or max(1, plan.epochs // 4))
        return fitness_objective

    def _search(self, start: Any, searched: SearchCheckpoint | None) -> tuple[Any, float]:
        """Run the alpha search (replaying ``searched``'s trials); returns its best state."""
        job, plan = self.job, self.job.search
        assert plan is not None
        if job.card is None:
            raise ValueError(f"job {job.key}: a search job needs the task's card")
        init = fresh_init_state(job.card.observation_dim, job.card.action_dim, job.ppo,
                                plan.init_seed)

        def keeper(trainer: PPOTrainer, epochs: int) -> Keeper:
            return self.make_keeper(trainer, epochs, history=[])

        def search(trials: _SearchCheckpointer) -> Any:
            return evolve_policy(search_for(plan.method, job.seed), self.make_trainer, start,
                                 init, plan.epochs, plan.method.score_window or None,
                                 around=trials, keeper=keeper, objective=self._objective())

        trials = _SearchCheckpointer(job, searched)
        try:
            res = search(trials)
        except _ReplayMismatch as err:  # e.g. resumed under another torch thread count
            log.warning("job %s: %s; searching again from its first trial", job.key, err)
            trials = _SearchCheckpointer(job, None)
            res = search(trials)
        self.search = SearchRecord.from_json(res.to_dict())
        self.epochs, self.frames = res.total_epochs, res.total_frames
        self.validation_frames = trials.validation_frames
        self.best_trial = res.best_state
        self.records = [r.to_dict() for r in res.best_state.records]
        return res.best_state.state, trials.last

    def _train(self, phase: list[dict[str, Any]], since: float | None) -> tuple[str, str]:
        """Train the final phase's remaining epochs; returns the status and the reason."""
        trainer, keeper = self.trainer, self.keeper
        assert trainer is not None and keeper is not None
        saver = _Checkpointer(self, phase, since)
        status, reason = "ok", ""

        def callback(rec: EpochRecord) -> None:
            keeper(rec)
            saver(rec)

        try:
            recs = trainer.learn(self.job.epochs - len(phase), callback=callback)
        except TrainingFailed as err:
            recs, status, reason = err.records, "failed", err.reason
        done = phase + [r.to_dict() for r in recs]
        self.records += done
        self.epochs += len(done)
        self.frames += len(done) * trainer.frames_per_epoch
        return status, reason


def _atomic_save(obj: Any, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def _trial_to_dict(t: TrainedPolicy) -> dict[str, Any]:
    return {"state": t.state, "records": [r.to_dict() for r in t.records], "kept": t.kept,
            "fitness": t.fitness.to_dict(), "validation_frames": t.validation_frames}


def _trial_from_dict(d: dict[str, Any]) -> TrainedPolicy:
    fit = Fitness.from_dict(d["fitness"]) if d.get("fitness") else Fitness()
    return TrainedPolicy(d["state"], [EpochRecord(**r) for r in d["records"]], d.get("kept"),
                         fit, int(d.get("validation_frames", 0)))


class _Checkpointer:
    """``learn``'s callback: every ``job.checkpoint_s`` seconds, the job's checkpoint.

    It writes what the job's result needs besides the final phase (the search and its best
    trial, the records and counts before the phase), the phase's records so far, its keeper
    and the trainer's :meth:`~roska.rl.trainer.PPOTrainer.resume_state` at the end of the
    last epoch.
    """

    def __init__(self, run: _JobRun, phase: list[dict[str, Any]],
                 since: float | None = None) -> None:
        self.run, self.job = run, run.job
        self.phase = list(phase)
        self.last = time.monotonic() if since is None else since

    def __call__(self, rec: EpochRecord) -> None:
        self.phase.append(rec.to_dict())
        if self.job.checkpoint_s <= 0 or len(self.phase) >= self.job.epochs:
            return  # none asked for, or the phase is over: the result follows
        if time.monotonic() - self.last < self.job.checkpoint_s:
            return
        r = self.run
        assert r.trainer is not None and r.keeper is not None
        _write_checkpoint(self.job, PhaseCheckpoint(
            job_fingerprint(self.job), None if r.search is None else r.search.to_json(),
            list(r.records), r.epochs, r.frames, self.phase, r.trainer.frames,
            r.trainer.resume_state(), keeper=r.keeper.state(),
            best_trial=None if r.best_trial is None else _trial_to_dict(r.best_trial),
            validation_frames=r.validation_frames))
        self.last = time.monotonic()


def _write_checkpoint(job: TrainJob, ckpt: PhaseCheckpoint | SearchCheckpoint) -> None:
    """Write ``job``'s checkpoint whole or not at all (a kill mid-write keeps the last one)."""
    path = checkpoint_path(job)
    tmp = path.with_suffix(".tmp")
    torch.save(ckpt.to_dict(), tmp)
    os.replace(tmp, path)


class _ReplayMismatch(RuntimeError):
    """The search proposed another alpha than the checkpoint's attempt at the same trial."""


class _SearchCheckpointer:
    """The alpha search's objective, wrapped (:func:`~roska.evolution.policy.evolve_policy`'s
    ``around``): every ``job.checkpoint_s`` seconds, a checkpoint of the trials so far.

    A search is deterministic given its trials (SC-BO seeds each proposal by its step, uniform
    and fixed alphas are a list) and a trial given its alpha (each trains a fresh trainer of the
    job's seed), so a resumed search is the killed one replayed: the trials the checkpoint holds
    are answered from it, in order, without training, and the search goes on from the first
    trial it lacks. A search keeps the trained state of its best trial only, so the checkpoint
    holds the best trial's state and records beside every trial's score and budget.

    Args:
        job: the search job.
        done: a checkpoint of this job's search, or ``None``.
    """

    def __init__(self, job: TrainJob, done: SearchCheckpoint | None) -> None:
        self.job = job
        self.trials: list[dict[str, Any]] = [] if done is None else list(done.trials)
        self.best: int | None = None if done is None else done.best
        self.best_policy: dict[str, Any] | None = None if done is None else done.best_policy
        self.asked = 0
        self.validation_frames = 0
        self.last = time.monotonic()

    def __call__(self, evaluate: Evaluate) -> Evaluate:
        def objective(alpha: float) -> EvalResult:
            i, self.asked = self.asked, self.asked + 1
            if i < len(self.trials):
                t = self.trials[i]
                if t["alpha"] != alpha:
                    raise _ReplayMismatch(
                        f"its search proposed alpha {alpha!r} at trial {i}, the checkpoint's "
                        f"attempt {t['alpha']!r}"
                    )
                policy = None
                if i == self.best and self.best_policy is not None:
                    policy = _trial_from_dict(self.best_policy)
                self.validation_frames += int(t.get("validation_frames", 0))
                return EvalResult(t["score"], t["epochs"], t["frames"], policy,
                                  se=float(t.get("se", math.nan)))
            res = evaluate(alpha)
            self._add(alpha, res)
            return res

        return objective

    def _add(self, alpha: float, res: EvalResult) -> None:
        score = float(res.score)
        vframes = res.state.validation_frames if res.state is not None else 0
        self.validation_frames += vframes
        self.trials.append({"alpha": alpha, "score": score, "epochs": int(res.epochs),
                            "frames": int(res.frames), "se": float(res.se),
                            "validation_frames": vframes})
        # the search's own rule (highest finite score, the first on ties)
        if math.isfinite(score) and (self.best is None or score > self.trials[self.best]["score"]):
            self.best = len(self.trials) - 1
            self.best_policy = _trial_to_dict(res.state)
        if self.job.checkpoint_s <= 0 or time.monotonic() - self.last < self.job.checkpoint_s:
            return
        _write_checkpoint(self.job, SearchCheckpoint(job_fingerprint(self.job), self.trials,
                                                     self.best, self.best_policy))
        self.last = time.monotonic()
