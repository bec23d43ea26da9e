"""The co-evolution loop (Algorithm 1), run as a method's schedule on one run directory.

A method is a row of data (:class:`~roska.config.MethodConfig`); this module runs any row and
never asks for a method by name. Batch by batch:

1. **Rewards.** Batch 0 asks the designer for K rewards (or takes the row's built-in reward);
   later batches ask again with the row's feedback (``theta_best``'s reward and records, or the
   last winner's), or, for a row that does not revise, train ``R_best`` again. Every reply is
   checked, compiled and dry-run once; what passed travels to the jobs as a check record.
2. **Policies.** Each accepted reward trains one policy through the executor: from scratch for
   ``first`` epochs (batch 0, or rows that do not evolve; a baseline's ``epochs`` when set), or
   evolved from ``theta_best`` by the row's alpha search (``search_epochs`` per evaluation, then
   ``post``).
3. **Selection.** The batch's best candidate trains ``extend_first``/``extend`` more and replaces
   ``theta_best`` only if its V beats ``V(theta_best)``. With the dynamic population, a batch
   that does not is another population of the same DP-round (same feedback, same ``theta_0``).

``V(theta)`` is the MTS (max per-epoch mean task score) of the policy's last training phase:
for an evolved candidate, the best alpha's evaluation epochs, its post-training and, for a
batch's winner, its extension. Everything is written under the run directory as it happens,
through :mod:`roska.records`; running again on the same directory loads what is done (LLM
replies, check records, job results) and continues.

A run holds its directory's lock (:class:`~roska.rundir.RunLock`) while it runs. Every trained
state's SHA-256 is recorded in its job's result when the result comes back, and verified
before the state is used: a stored result whose state is missing or damaged, whose
``result.json`` does not parse, or that failed through no fault of its candidate
(``fault == "infrastructure"``), and a job killed before its result, is trained again (jobs are
seeded by their key, so it trains the same; the earlier attempt is kept under ``retried/``); a
state that changes while the run uses it is a :class:`CheckpointError`. A batch
whose rewards all fail their checks for good stops the run with a summary of the best so far
(``status: stopped``); resuming asks that batch afresh.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import shutil
import time
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import torch

from roska.config import Config
from roska.envs import make_task
from roska.envs.card import TaskCard, task_card
from roska.evolution.clock import RunClock
from roska.evolution.executors import Executor, InProcessExecutor
from roska.evolution.jobs import (
    SEARCH_STAGE,
    CheckpointMismatch,
    SearchPlan,
    TrainJob,
    load_checkpoint,
)
from roska.llm.base import Reply
from roska.llm.factory import make_designer
from roska.llm.prompts import design_request
from roska.metrics import first_epochs, method_label, mts, planned_tts
from roska.records import (
    BatchRecord,
    BestEntry,
    BestRecord,
    CandidateRecord,
    CandidatesFile,
    CorruptRecord,
    EvalRecord,
    GaveUpRecord,
    JobResult,
    LLMUsage,
    RecordError,
    RewardSpec,
    RoundsFile,
    Summary,
    sha256_file,
    write_json,
)
from roska.reward.errors import RewardError
from roska.reward.pipeline import (
    load_checked_reward,
    record_check,
    reward_from_reply,
    sample_reward_state,
)
from roska.rl.checkpoint import ACTOR_FILE, policy_meta, save_policy
from roska.rl.evaluate import evaluate_policy
from roska.rl.loggers import log_hparams, log_text
from roska.rundir import RunDirError, RunLock, config_diff, load_saved_config

log = logging.getLogger(__name__)


class RoundFailed(RuntimeError):
    """Every candidate of a batch failed, also after the bounded re-asks."""


class RunStopped(RoundFailed):
    """A later batch failed for good; ``summary`` (also in ``summary.json``) is of the best so far."""

    def __init__(self, message: str, summary: Summary) -> None:
        super().__init__(message)
        self.summary = summary


class CheckpointError(RecordError):
    """A trained state (``state.pt``) is not the one its job recorded; names it and what to do."""


def verify_state(path: str, digest: str) -> None:
    """Raise :class:`CheckpointError` unless ``path``'s SHA-256 is ``digest`` (empty: unknown)."""
    if not digest:
        return
    job_dir = Path(path).parent
    if not Path(path).is_file():
        raise CheckpointError(
            f"{path}: the trained state is missing; delete {job_dir} and resume the run to "
            "train that job again"
        )
    if sha256_file(path) != digest:
        raise CheckpointError(
            f"{path}: the trained state is damaged (its SHA-256 differs from the one recorded "
            f"when it was trained: truncated or altered); delete {job_dir} and resume the run to "
            "train that job again"
        )


def job_seed(seed: int, key: str) -> int:
    """A job's seed from the run's seed and the job's key: independent of execution order."""
    return zlib.crc32(f"{seed}:{key}".encode()) & 0x7FFFFFFF


@dataclasses.dataclass
class Best:
    """``theta_best`` and ``R_best``: the state file, the reward, its records and V."""

    state_path: str
    reward: RewardSpec
    code_path: str | None
    code: str
    records: list[dict[str, Any]]
    score: float
    batch: int
    lineage: int = 0  # epochs this policy trained in sequence, from its from-scratch start
    state_sha256: str = ""  # SHA-256 of state_path, verified before every use


class CoEvolution:
    """Runs ``cfg.method``'s schedule in ``run_dir``.

    Args:
        cfg: the run's config.
        run_dir: where everything is written (and read back on resume).
        designer: a :class:`~roska.llm.base.RewardDesigner` (default: from ``cfg.llm``, built
            only for rows whose rewards come from the designer).
        executor: where candidates train (default: in-process).
        card: the task's card (default: built from ``cfg.task``).
        logger: a torchrl logger for run-level scalars (best so far, batch winners), or ``None``.
        max_reasks: how often a batch whose candidates all failed is asked again.
        progress: a tqdm-like bar, advanced once per trained candidate.
        lock: the run directory's :class:`~roska.rundir.RunLock`, when the caller holds it
            already (``roska.main`` does); default: a new one, taken by :meth:`run`.

    Raises:
        ValueError: ``lock`` is of another directory.
    """

    def __init__(
        self,
        cfg: Config,
        run_dir: Path,
        designer: Any = None,
        executor: Executor | None = None,
        card: TaskCard | None = None,
        logger: Any = None,
        max_reasks: int = 3,
        progress: Any = None,
        lock: RunLock | None = None,
    ) -> None:
        self.cfg = cfg
        self.method = cfg.method
        self.run_dir = Path(run_dir).resolve()
        if lock is not None and lock.run_dir.resolve() != self.run_dir:
            raise ValueError(f"the lock of {lock.run_dir} was given for the run in {self.run_dir}")
        self.lock = lock if lock is not None else RunLock(self.run_dir)
        self.card = card or task_card(cfg.task.name, cfg.task.kwargs, cfg.task.description)
        if designer is None and self.method.rewards == "designer":
            designer = make_designer(cfg.llm, self.run_dir, seed=cfg.seed)
        self.designer = designer
        self.executor = executor or InProcessExecutor()
        self.logger = logger
        self.max_reasks = max_reasks
        self.progress = progress
        self.samples = self.method.num_samples(cfg.scale)
        self.rounds = self.method.num_rounds(cfg.scale)
        self._state = None
        self.candidates: list[CandidateRecord] = []
        self.llm_usage = LLMUsage()
        self.best_history: list[BestEntry] = []
        self.extra_epochs = self.extra_frames = 0
        self._digests: dict[str, str] = {}  # state path -> SHA-256 recorded in its result
        self.clock: RunClock | None = None  # while run() runs: every process's time (clock.json)

    # -- helpers -----------------------------------------------------------------------------
    def _dry_state(self):
        if self._state is None:
            self._state = sample_reward_state(
                self.cfg.task.name, num_envs=16, seed=self.cfg.seed, kwargs=self.cfg.task.kwargs
            )
        return self._state

    def _job(self, key: str, reward: RewardSpec, epochs: int, start: str | None = None,
             search: SearchPlan | None = None) -> TrainJob:
        c = self.cfg
        return TrainJob(
            key=key, task=c.task, ppo=c.ppo, num_envs=c.scale.num_envs,
            mujoco_threads=c.mujoco_threads, reward=reward, seed=job_seed(c.seed, key),
            epochs=epochs, out_dir=str(self.run_dir / "jobs" / key), card=self.card,
            start_state=start, search=search, torch_threads=c.ppo.update_threads,
            reward_max_step_ms=c.reward.max_step_ms, checkpoint_s=c.executor.checkpoint_s,
            logger="csv" if c.logger == "wandb" else c.logger,  # one W&B run per run, not job
        )

    def _ask(self, batch: int, attempt: int, best: Best | None,
             error: CandidateRecord | None) -> list[str]:
        """K reply texts for ``batch`` (read back from the run dir when they exist)."""
        bdir = self.run_dir / "rounds" / f"b{batch:02d}" / f"ask{attempt}"
        stored = bdir / "replies.json"
        if stored.exists():
            try:
                replies = [Reply.from_dict(r) for r in json.loads(stored.read_text())]
            except (ValueError, TypeError, KeyError) as err:
                raise CorruptRecord(
                    f"{stored}: unreadable ({type(err).__name__}: {err}); restore it, or delete "
                    f"{bdir} to ask the designer again (new replies: the run then differs from "
                    "the one that was interrupted)"
                ) from None
        else:
            kwargs: dict[str, Any] = {}
            if error is not None:
                failed = Path(error.code_path).read_text() if error.code_path else ""
                kwargs = {"error_feedback": error.error, "failed_code": failed}
            elif best is not None and best.code_path is not None:
                kwargs = {"best_code": best.code, "records": best.records}
            # A seed per request: a dynamic-population re-ask repeats the same prompt, and must
            # still get fresh samples (from providers that take a seed, and past the cache).
            req = design_request(self.card, self.samples,
                                 seed=job_seed(self.cfg.seed, f"ask_b{batch}_{attempt}"),
                                 round_index=batch, **kwargs)
            write_json(bdir / "request.json", {"messages": req.messages, "n": req.n})
            replies = self.designer.generate(req)
            write_json(stored, [r.to_dict() for r in replies])
        u = self.llm_usage
        u.calls += 1
        for r in replies:
            u.add(r)
        return [r.text for r in replies]

    def _check(self, cdir: Path, name: str, text: str) -> RewardSpec:
        """Check, compile and dry-run one reply once; a valid earlier check is reused."""
        check = cdir / f"{name}.check.json"
        if check.exists():
            try:
                load_checked_reward(check, self.card.reward_state_spec)
                return RewardSpec("code", name, str(check))
            except Exception:  # stale or tampered: check it again
                pass
        rew = reward_from_reply(text, self.card, cdir, name, state=self._dry_state())
        record_check(rew, check)
        return RewardSpec("code", name, str(check))

    def _compile(self, batch: int, attempt: int, texts: list[str]) -> list[CandidateRecord]:
        out = []
        cdir = self.run_dir / "rounds" / f"b{batch:02d}" / f"ask{attempt}"
        for k, text in enumerate(texts):
            name = f"reward_b{batch:02d}_a{attempt}_k{k}"
            code = cdir / f"{name}.py"
            try:
                spec = self._check(cdir, name, text)
                out.append(CandidateRecord(batch, k, name, "ok", reward=spec,
                                           code_path=str(code)))
            except RewardError as err:
                (cdir / f"{name}.error.txt").write_text(err.feedback)
                out.append(CandidateRecord(batch, k, name, "compile_error", error=err.feedback,
                                           code_path=str(code) if code.exists() else None))
        return out

    def _given_up(self, batch: int) -> int:
        """Asks of ``batch`` that an earlier run replayed or made before it gave up (0: none)."""
        marker = self.run_dir / "rounds" / f"b{batch:02d}" / "gave_up.json"
        if not marker.exists():
            return 0
        try:
            return GaveUpRecord.load(marker).attempts
        except CorruptRecord:  # count the stored asks instead
            n = 0
            while (marker.parent / f"ask{n}" / "replies.json").exists():
                n += 1
            return n

    def _designed(self, batch: int, feedback: Best | None) -> list[CandidateRecord]:
        """Ask and compile; a batch whose replies all fail to compile is asked again (bounded).

        The bound is per run: a batch an earlier run gave up on replays its stored asks, then
        is asked afresh as many times again (the stored failures are not the last word).
        """
        error = None
        limit = self._given_up(batch) + self.max_reasks + 1
        for attempt in range(limit):
            cands = self._compile(batch, attempt, self._ask(batch, attempt, feedback, error))
            if any(c.status == "ok" for c in cands):
                return cands
            self.candidates += cands
            error = cands[0]
        message = (
            f"batch {batch}: all {self.samples} rewards failed their checks {limit} times; "
            f"last error: {error.error if error else '?'}"
        )
        GaveUpRecord(batch=batch, attempts=limit, reason=message).save(
            self.run_dir / "rounds" / f"b{batch:02d}" / "gave_up.json")
        raise RoundFailed(message)

    def _same_reward(self, batch: int, reward: RewardSpec, code_path: str | None,
                     stem: str) -> list[CandidateRecord]:
        """K candidates that all train ``reward`` (a built-in, or R_best for a frozen row)."""
        names = [stem] if self.samples == 1 else [f"{stem}_k{k}" for k in range(self.samples)]
        return [CandidateRecord(batch, k, n, "ok", reward=reward, code_path=code_path)
                for k, n in enumerate(names)]

    def _batch_candidates(self, batch: int, best: Best | None,
                          feedback: Best | None) -> list[CandidateRecord]:
        m = self.method
        if best is not None and batch > 0 and not m.revise:
            return self._same_reward(batch, best.reward, best.code_path, f"rbest_b{batch:02d}")
        if m.rewards != "designer":
            return self._same_reward(batch, RewardSpec("builtin", m.rewards), None, m.rewards)
        return self._designed(batch, feedback)

    # -- jobs: stored results verified, trained states sealed ---------------------------------
    def _map(self, jobs: list[TrainJob]) -> list[JobResult]:
        """Run ``jobs`` on the executor: stored results checked first, every state's hash kept."""
        for j in jobs:
            self._prepare(j)
        results = self.executor.map(jobs)
        for j, r in zip(jobs, results, strict=True):
            self._seal(j, r)
        return results

    def _prepare(self, job: TrainJob) -> None:
        """Before ``job`` runs: an earlier attempt that is not to be trusted (a stored result that
        fails its checks, or a directory without a result or a checkpoint of this job: the
        attempt was killed) is set aside under ``retried/`` (it trains again, in an empty
        directory, so its scalars are not appended to the killed attempt's); a killed attempt
        with a checkpoint of this job continues from it (:func:`~roska.evolution.jobs.run_job`).
        Its start state must be the one recorded."""
        out = Path(job.out_dir)
        path = out / "result.json"
        why = None
        if path.exists():
            try:
                stored = JobResult.load(path)
            except CorruptRecord as err:
                why = str(err)
            else:
                if stored.status == "failed" and stored.fault == "infrastructure":
                    why = f"its stored failure was not the candidate's ({stored.reason})"
                elif stored.status == "ok" and stored.state_path:
                    why = self._stored_state(stored, path)
        elif out.is_dir() and any(out.iterdir()):
            try:
                ckpt = load_checkpoint(job)
            except CheckpointMismatch as err:
                why = f"an earlier attempt stopped before its result, and {err}"
            else:
                if ckpt is None:
                    why = ("an earlier attempt stopped before its result and before its first "
                           "checkpoint")
                elif ckpt.get("stage") == SEARCH_STAGE:
                    log.info("job %s: continuing from its checkpoint after %d trials of its "
                             "alpha search", job.key, len(ckpt["trials"]))
                else:
                    log.info("job %s: continuing from its checkpoint after epoch %d of %d",
                             job.key, len(ckpt["phase"]), job.epochs)
        if why is not None:
            aside = self._set_aside(out)
            log.warning("job %s: %s; training it again (the earlier attempt is in %s)",
                        job.key, why, aside)
        if job.start_state:
            verify_state(job.start_state, self._digests.get(str(job.start_state), ""))

    def _set_aside(self, out: Path) -> Path:
        """Move a job's earlier attempt to ``<run>/retried/<key>.<n>`` (n = 0, 1, ...)."""
        root = self.run_dir / "retried"
        root.mkdir(exist_ok=True)
        n = 0
        while (root / f"{out.name}.{n}").exists():
            n += 1
        dest = root / f"{out.name}.{n}"
        out.rename(dest)
        return dest

    def _stored_state(self, stored: JobResult, path: Path) -> str | None:
        """Why a stored ok result's state is not usable (``None``: it is; its hash is kept)."""
        state = stored.state_path
        assert state is not None
        if not Path(state).is_file():
            return f"its trained state {state} is missing"
        digest = sha256_file(state)
        if stored.state_sha256:
            if digest != stored.state_sha256:
                return (f"its trained state {state} is damaged (SHA-256 differs from its "
                        "result.json: truncated or altered)")
        else:  # stored before its hash was recorded: it must at least load
            try:
                torch.load(state, weights_only=False)
            except Exception as err:  # noqa: BLE001 - any unreadable state is retrained
                return f"its trained state {state} does not load ({type(err).__name__})"
            stored.state_sha256 = digest
            stored.save(path)
        self._digests[str(state)] = digest
        return None

    def _seal(self, job: TrainJob, r: JobResult) -> None:
        """Record the SHA-256 of a returned result's state (in ``result.json`` too)."""
        if r.status != "ok" or not r.state_path:
            return
        if not r.state_sha256:
            if not Path(r.state_path).is_file():
                raise CheckpointError(
                    f"{r.state_path}: job {job.key} reported this trained state, which is not "
                    f"there; delete {job.out_dir} and resume the run to train it again"
                )
            r.state_sha256 = sha256_file(r.state_path)
            r.save(Path(job.out_dir) / "result.json")
        self._digests[str(r.state_path)] = r.state_sha256

    def _train(self, cands: list[CandidateRecord], jobs: list[TrainJob]) -> list[JobResult]:
        results = self._map(jobs)
        for c, j, r in zip(cands, jobs, results, strict=True):
            c.job, c.epochs, c.frames, c.search = j.key, r.epochs, r.frames, r.search
            if r.status == "ok":
                c.score = r.mts
            else:
                c.status, c.error = "train_failed", r.reason
            if self.progress is not None:
                self.progress.update(1)
        return results

    def _extend(self, key: str, winner: CandidateRecord, result: JobResult, epochs: int) -> Best:
        """Train the winner ``epochs`` more (``epochs == 0``: take it as it is)."""
        assert winner.reward is not None and result.state_path is not None
        records = list(result.records)
        state, digest = result.state_path, result.state_sha256
        if epochs > 0:
            ext = self._map([self._job(key, winner.reward, epochs, start=state)])[0]
            self._account(ext)
            if ext.status == "ok" and ext.state_path is not None:
                records += ext.records
                state, digest = ext.state_path, ext.state_sha256
        code = Path(winner.code_path).read_text() if winner.code_path else ""
        return Best(state, winner.reward, winner.code_path, code, records, mts(records),
                    winner.batch, state_sha256=digest)

    def _account(self, r: JobResult) -> None:
        self.extra_epochs += r.epochs
        self.extra_frames += r.frames

    def _jobs_for(self, batch: int, ok: list[CandidateRecord], best: Best | None,
                  dp_round: int) -> list[TrainJob]:
        m, b = self.method, self.cfg.scale.budget
        jobs = []
        for x in ok:
            assert x.reward is not None
            key = f"b{batch:02d}_{x.name}"
            if not (m.evolve and best is not None):
                jobs.append(self._job(key, x.reward, first_epochs(m, self.cfg.scale)))
            elif m.search == "none":
                jobs.append(self._job(key, x.reward, b(m.post), start=best.state_path))
            else:
                plan = SearchPlan(m, b(m.search_epochs),
                                  job_seed(self.cfg.seed, f"theta0_dp{dp_round}"))
                jobs.append(self._job(key, x.reward, b(m.post), start=best.state_path,
                                      search=plan))
        return jobs

    # -- the loop ------------------------------------------------------------------------------
    def run(self) -> Summary:
        """Run (or resume) the schedule; returns the summary (also in ``summary.json``).

        Holds the run directory's lock throughout.

        Raises:
            RunLocked: another process runs in this directory.
            RunDirError: the directory's ``config.yaml`` is of another experiment.
            RunStopped: a later batch failed for good (``summary.json`` is of the best so far,
                ``status: stopped``).
            RoundFailed: batch 0 failed for good, or no candidate ever trained.
        """
        with self.lock:
            self._check_config()
            with RunClock(self.run_dir) as self.clock:
                return self._run()

    def _check_config(self) -> None:
        saved = self.run_dir / "config.yaml"
        if not saved.exists():
            return
        diff = config_diff(load_saved_config(self.run_dir), self.cfg)
        if diff:
            raise RunDirError(
                f"{self.run_dir} holds a run of another config (config.yaml), which differs in: "
                f"{'; '.join(diff)}"
            )

    def _run(self) -> Summary:
        m, b = self.method, self.cfg.scale.budget
        t0 = time.perf_counter()
        self.extra_epochs = self.extra_frames = 0
        best: Best | None = None
        feedback: Best | None = None
        dp_round = 0
        batches: list[BatchRecord] = []
        self._log_config()
        for batch in range(self.rounds):
            try:
                cands = self._batch_candidates(batch, best, feedback)
            except RoundFailed as err:
                if best is None:
                    raise
                summary = self._finish(batches, best, t0, status="stopped", stop_reason=str(err))
                raise RunStopped(
                    f"{err}. The run stopped after {len(batches)} of {self.rounds} batches; "
                    f"{self.run_dir / 'summary.json'} is of the best so far (batch {best.batch}, "
                    f"V = {best.score:.4f}); resume the run to ask batch {batch} afresh",
                    summary,
                ) from None
            ok = [x for x in cands if x.status == "ok"]
            results = self._train(ok, self._jobs_for(batch, ok, best, dp_round))
            epochs_before, _ = self.totals()
            self.candidates += cands
            self._log_alphas(epochs_before, ok)
            good = [(x, r) for x, r in zip(ok, results, strict=True) if r.status == "ok"]
            entry = BatchRecord(batch, dp_round, candidates=cands)
            batches.append(entry)
            if not good:
                entry.outcome = "all candidates failed in training"
                self._save_progress(batches, best)
                continue
            winner, wres = max(good, key=lambda xr: xr[0].score)
            ext = b(m.extend_first) if best is None else b(m.extend)
            cand_best = self._extend(f"b{batch:02d}_winner", winner, wres, ext)
            evolved = m.evolve and best is not None
            cand_best.lineage = (best.lineage if evolved else 0) + len(cand_best.records)
            entry.winner, entry.winner_score = winner.name, cand_best.score
            entry.best_score_before = best.score if best else None
            entry.extension = f"b{batch:02d}_winner" if ext > 0 else None
            new_best = best is None or cand_best.score > best.score
            if new_best:
                if best is not None and m.dynamic_population:
                    dp_round += 1
                best = cand_best
                entry.outcome = "new best"
            elif m.dynamic_population and m.evolve:
                entry.outcome = "no improvement: dynamic population asks again"
            else:
                entry.outcome = "no improvement: the best so far is kept"
            if not m.dynamic_population:
                dp_round = batch + 1
            feedback = cand_best if m.feedback == "winner" else best
            entry.feedback_from = feedback.reward.name
            self.best_history.append(
                BestEntry(batch, best.score, best.code_path, best.reward.name)
            )
            self._log(batch, entry, best, new_best)
            self._save_progress(batches, best)
        if best is None:
            raise RoundFailed("no candidate trained successfully in any batch")
        return self._finish(batches, best, t0)

    # -- run-level logging: every step is the run's cumulative epochs so far -------------------
    def _log_config(self) -> None:
        """The resolved config as the run's hyper-parameters (once per process)."""
        if self.logger is None:
            return
        from omegaconf import OmegaConf

        log_hparams(self.logger, OmegaConf.to_container(OmegaConf.structured(self.cfg)))

    def _log_alphas(self, epochs_before: int, trained: list[CandidateRecord]) -> None:
        """``run/alpha``: each evolved candidate's chosen alpha, at the epochs after its job."""
        if self.logger is None:
            return
        step = epochs_before
        for c in trained:
            step += c.epochs
            if c.search is not None and np.isfinite(c.search.best_alpha):
                self.logger.log_scalar("run/alpha", float(c.search.best_alpha), step=step)

    def _log(self, batch: int, entry: BatchRecord, best: Best, new_best: bool = False) -> None:
        if self.logger is None:
            return
        epochs, _ = self.totals()
        self.logger.log_scalar("run/best_score", best.score, step=epochs)
        if entry.winner_score is not None:
            self.logger.log_scalar("run/winner_score", entry.winner_score, step=epochs)
        self.logger.log_scalar("run/batch", batch, step=epochs)
        u = self.llm_usage
        if u.calls:
            self.logger.log_scalar("llm/prompt_tokens", u.prompt_tokens, step=epochs)
            self.logger.log_scalar("llm/completion_tokens", u.completion_tokens, step=epochs)
            self.logger.log_scalar("llm/cost_usd", u.cost_usd, step=epochs)
        if new_best:
            text = best.code or f"# the built-in reward {best.reward.name!r}"
            log_text(self.logger, "run/best_reward", text, step=epochs)

    def _save_progress(self, batches: list[BatchRecord], best: Best | None) -> None:
        RoundsFile(batches=batches).save(self.run_dir / "rounds.json")
        if best is not None:
            bdir = self.run_dir / "best"
            bdir.mkdir(exist_ok=True)
            verify_state(best.state_path, best.state_sha256)
            shutil.copyfile(best.state_path, bdir / "policy.pt")
            verify_state(str(bdir / "policy.pt"), best.state_sha256)
            self._save_actor(bdir)
            if best.code_path:
                shutil.copyfile(best.code_path, bdir / "reward.py")
            BestRecord(score=best.score, batch=best.batch, reward=best.reward,
                       code_path=best.code_path).save(bdir / "best.json")

    def _save_actor(self, bdir: Path) -> None:
        """``best/actor.pt``: the best policy as a self-describing file (task, kwargs,
        architecture, observation statistics; no optimiser or per-copy state), for
        ``python -m roska.play``/``roska.export`` and any ``num_envs``."""
        c, card = self.cfg, self.card
        meta = policy_meta(c.task.name, dict(c.task.kwargs), c.ppo, card.observation_dim,
                           card.action_dim, description=card.description)
        save_policy(bdir / ACTOR_FILE, torch.load(bdir / "policy.pt", weights_only=False), meta)

    def totals(self) -> tuple[int, int]:
        """Exact TTS: epochs and frames of every job (searches, post-training, extensions)."""
        epochs = sum(x.epochs for x in self.candidates) + self.extra_epochs
        frames = sum(x.frames for x in self.candidates) + self.extra_frames
        return epochs, frames

    def evaluate(self, best: Best) -> EvalRecord | None:
        """The final policy's held-out evaluation (and retraining), or ``None`` when off.

        Written to ``best/eval.json``; a resumed run reuses it when it evaluated the same
        checkpoint (same SHA-256), so an interrupted evaluation is all that is redone.
        """
        e, c = self.cfg.eval, self.cfg
        episodes = c.scale.eval_episodes if e.episodes is None else e.episodes
        if episodes == 0 and e.retrain_seeds == 0:
            return None
        path = self.run_dir / "best" / "eval.json"
        ckpt = self.run_dir / "best" / "policy.pt"
        verify_state(str(ckpt), best.state_sha256)
        digest = sha256_file(ckpt)
        if path.exists():
            try:
                old = EvalRecord.load(path)
                if old.checkpoint_sha256 == digest:
                    return old
            except RecordError:
                pass  # unreadable: evaluate again
        rec = EvalRecord(seed=c.seed, checkpoint_sha256=digest)
        if episodes:
            task = make_task(c.task.name, num_envs=min(e.num_envs, episodes), seed=None,
                             nthread=c.mujoco_threads, **c.task.kwargs)
            try:
                ev = evaluate_policy(torch.load(ckpt, weights_only=False), task, c.ppo,
                                     episodes, seed=c.seed, bootstrap=e.bootstrap)
            finally:
                task.close()
            rec.episodes, rec.score, rec.ci95 = ev.episodes, ev.score, ev.ci95
            rec.episode_scores = ev.episode_scores
        if e.retrain_seeds:
            keys = [f"retrain_s{i}" for i in range(e.retrain_seeds)]
            jobs = [self._job(k, best.reward, c.scale.epochs_eureka) for k in keys]
            results = self._map(jobs)
            rec.retrain_jobs = keys
            rec.retrain_mts = [r.mts if r.status == "ok" else float("nan") for r in results]
        rec.save(path)
        return rec

    def _finish(self, batches: list[BatchRecord], best: Best, t0: float,
                status: str = "finished", stop_reason: str = "") -> Summary:
        epochs, frames = self.totals()
        c = self.cfg
        ev = self.evaluate(best)
        retrain = [x for x in (ev.retrain_mts if ev else []) if x == x]
        summary = Summary(
            task=c.task.name,
            method=c.method.name,
            scale=c.scale.name,
            seed=c.seed,
            mts=best.score,
            tts_epochs=epochs,
            tts_frames=frames,
            planned_tts_epochs=planned_tts(c.method, c.scale),
            sequential_epochs=best.lineage,
            frames_per_epoch=c.scale.num_envs * c.ppo.horizon,
            batches=len(batches),
            candidates=len(self.candidates),
            failed_candidates=sum(x.status != "ok" for x in self.candidates),
            best_batch=best.batch,
            best_reward=str(self.run_dir / "best" / "reward.py") if best.code_path else None,
            best_checkpoint=str(self.run_dir / "best" / "policy.pt"),
            best_history=self.best_history,
            llm=self.llm_usage,
            wall_s=time.perf_counter() - t0,
            status=status,
            stop_reason=stop_reason,
        )
        summary.label = method_label(c.method)
        if ev is not None and ev.episodes:
            summary.eval_score, summary.eval_ci95 = ev.score, list(ev.ci95)
            summary.eval_episodes = ev.episodes
        if retrain:
            summary.retrain_seeds = len(retrain)
            summary.retrain_mts = float(np.mean(retrain))
            summary.retrain_mts_std = float(np.std(retrain, ddof=1)) if len(retrain) > 1 else 0.0
        summary.wall_s = time.perf_counter() - t0
        if self.clock is not None:
            summary.run_wall_s, summary.processes = self.clock.total(), self.clock.processes
        CandidatesFile(candidates=self.candidates).save(self.run_dir / "candidates.json")
        summary.save(self.run_dir / "summary.json")
        return summary
