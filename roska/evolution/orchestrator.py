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

import logging
import time
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import OmegaConf

from roska.config import Config
from roska.envs import make_task
from roska.envs.card import TaskCard, task_card
from roska.evolution.clock import RunClock
from roska.evolution.executors import Executor, InProcessExecutor
from roska.evolution.jobs import SearchPlan, TrainJob
from roska.evolution.store import CheckpointError, RunStore, Store, verify_state
from roska.fitness import Fitness, beats, recorded_fitness, task_scores
from roska.llm.base import DesignRequest, Reply, RewardDesigner
from roska.llm.factory import make_designer
from roska.llm.prompts import design_request
from roska.metrics import final_window, first_epochs, method_label, mts, planned_tts
from roska.records import (
    BatchRecord,
    Best,
    BestEntry,
    CandidateRecord,
    EvalRecord,
    JobResult,
    LLMUsage,
    RewardSpec,
    Summary,
)
from roska.reward.errors import RewardError
from roska.reward.pipeline import (
    load_checked_reward,
    record_check,
    reward_from_reply,
    sample_reward_state,
)
from roska.rl.checkpoint import policy_meta
from roska.rl.evaluate import evaluate_policy
from roska.rl.loggers import log_hparams, log_text
from roska.rundir import RewardFiles, RunLock

log = logging.getLogger(__name__)


class RoundFailed(RuntimeError):
    """Every candidate of a batch failed, also after the bounded re-asks."""


class RunStopped(RoundFailed):
    """A later batch failed for good; ``summary`` (also in ``summary.json``) is of the best so far."""

    def __init__(self, message: str, summary: Summary) -> None:
        super().__init__(message)
        self.summary = summary


def job_seed(seed: int, key: str) -> int:
    """A job's seed from the run's seed and the job's key: independent of execution order."""
    return zlib.crc32(f"{seed}:{key}".encode()) & 0x7FFFFFFF


class LazyDesigner:
    """A designer built on its first request (a :class:`~roska.llm.base.RewardDesigner`).

    A resumed run replays its stored replies and never asks for them again: it needs the
    designer (and its API key) only when it must ask for a new reply.
    """

    def __init__(self, make: Callable[[], RewardDesigner]) -> None:
        self._make = make
        self._inner: RewardDesigner | None = None

    @property
    def model(self) -> str:
        """The model of the designer (building it)."""
        return self.inner.model

    @property
    def inner(self) -> RewardDesigner:
        """The designer, built now if it was not yet."""
        if self._inner is None:
            self._inner = self._make()
        return self._inner

    def generate(self, request: DesignRequest) -> list[Reply]:
        return self.inner.generate(request)


def designer_for(cfg: Config, run_dir: Path, lazy: bool = False) -> RewardDesigner | None:
    """The reward designer of ``cfg.llm`` (``None`` for rows that never ask one).

    ``lazy``: built on its first request (:class:`LazyDesigner`; resumed runs).
    """
    if cfg.method.rewards != "designer":
        return None
    if lazy:
        return LazyDesigner(lambda: make_designer(cfg.llm, run_dir, seed=cfg.seed))
    return make_designer(cfg.llm, run_dir, seed=cfg.seed)


class CoEvolution:
    """Runs ``cfg.method``'s schedule in ``run_dir``.

    Args:
        cfg: the run's config.
        run_dir: where everything is written (and read back on resume), through a
            :class:`~roska.evolution.store.RunStore`.
        designer: a :class:`~roska.llm.base.RewardDesigner` (default:
            :func:`designer_for` ``cfg``).
        executor: where candidates train (default: in-process).
        card: the task's card (default: built from ``cfg.task``).
        logger: a torchrl logger for run-level scalars (best so far, batch winners), or ``None``.
        max_reasks: how often a batch whose candidates all failed is asked again.
        progress: a tqdm-like bar, advanced once per trained candidate.
        lock: the run directory's :class:`~roska.rundir.RunLock`, when the caller holds it
            already (``roska.main`` does); default: a new one, taken by :meth:`run`.
        store: the run directory's :class:`~roska.evolution.store.Store` (default: a
            :class:`~roska.evolution.store.RunStore` of ``run_dir`` with ``lock``).

    Raises:
        ValueError: ``lock`` is of another directory.
    """

    def __init__(
        self,
        cfg: Config,
        run_dir: Path,
        designer: RewardDesigner | None = None,
        executor: Executor | None = None,
        card: TaskCard | None = None,
        logger: Any = None,
        max_reasks: int = 3,
        progress: Any = None,
        lock: RunLock | None = None,
        store: Store | None = None,
    ) -> None:
        self.cfg = cfg
        self.method = cfg.method
        self.store: Store = store if store is not None else RunStore(run_dir, lock)
        self.run_dir = self.store.root
        self.card = card or task_card(cfg.task.name, cfg.task.kwargs, cfg.task.description)
        self.designer = designer if designer is not None else designer_for(cfg, self.run_dir)
        self.executor = executor or InProcessExecutor()
        self.logger = logger
        self.max_reasks = max_reasks
        self.progress = progress
        self.samples = self.method.num_samples(cfg.scale)
        self.rounds = self.method.num_rounds(cfg.scale)
        self._state: dict[str, Any] | None = None
        self.candidates: list[CandidateRecord] = []
        self.llm_usage = LLMUsage()
        self.best_history: list[BestEntry] = []
        self.extra_epochs = self.extra_frames = self.validation_frames = 0
        self.clock: RunClock | None = None  # while run() runs: every process's time (clock.json)
        self.actor_meta = policy_meta(cfg.task.name, dict(cfg.task.kwargs), cfg.ppo,
                                      self.card.observation_dim, self.card.action_dim,
                                      description=self.card.description)

    # -- rewards ---------------------------------------------------------------------------------
    def _dry_state(self) -> dict[str, Any]:
        if self._state is None:
            self._state = sample_reward_state(
                self.cfg.task.name, num_envs=16, seed=self.cfg.seed, kwargs=self.cfg.task.kwargs
            )
        return self._state

    def _ask(self, batch: int, attempt: int, best: Best | None,
             error: CandidateRecord | None) -> list[str]:
        """K reply texts for ``batch`` (read back from the run dir when they exist)."""
        replies = self.store.stored_replies(batch, attempt)
        if replies is None:
            kwargs: dict[str, Any] = {}
            if error is not None:
                kwargs = {"error_feedback": error.error,
                          "failed_code": self.store.read_code(error.code_path)}
            elif best is not None and best.code_path is not None:
                kwargs = {"best_code": best.code, "records": best.records}
            # A seed per request: a dynamic-population re-ask repeats the same prompt, and must
            # still get fresh samples (from providers that take a seed, and past the cache).
            req = design_request(self.card, self.samples,
                                 seed=job_seed(self.cfg.seed, f"ask_b{batch}_{attempt}"),
                                 round_index=batch, **kwargs)
            if self.designer is None:
                raise ValueError(f"method {self.method.name!r} asks a designer, and none was given")
            replies = self.designer.generate(req)
            self.store.save_ask(batch, attempt, req.messages, req.n, replies)
        self.llm_usage.calls += 1
        for r in replies:
            self.llm_usage.add(r)
        return [r.text for r in replies]

    def _check(self, files: RewardFiles, text: str) -> RewardSpec:
        """Check, compile and dry-run one reply once; a valid earlier check is reused."""
        spec = RewardSpec("code", files.name, str(files.check))
        if files.check.exists():
            try:
                load_checked_reward(files.check, self.card.reward_state_spec)
                return spec
            except Exception:  # stale or tampered: check it again
                pass
        rew = reward_from_reply(text, self.card, files.directory, files.name,
                                state=self._dry_state())
        record_check(rew, files.check)
        return spec

    def _compile(self, batch: int, attempt: int, texts: list[str]) -> list[CandidateRecord]:
        out = []
        for k, text in enumerate(texts):
            files = self.store.reward_files(batch, attempt, k)
            try:
                spec = self._check(files, text)
                out.append(CandidateRecord(batch, k, files.name, "ok", reward=spec,
                                           code_path=str(files.code)))
            except RewardError as err:
                self.store.save_check_error(files, err.feedback)
                out.append(CandidateRecord(
                    batch, k, files.name, "compile_error", error=err.feedback,
                    code_path=str(files.code) if files.code.exists() else None))
        return out

    def _designed(self, batch: int, feedback: Best | None) -> list[CandidateRecord]:
        """Ask and compile; a batch whose replies all fail to compile is asked again (bounded).

        The bound is per run: a batch an earlier run gave up on replays its stored asks, then
        is asked afresh as many times again (the stored failures are not the last word).
        """
        error = None
        limit = self.store.given_up(batch) + self.max_reasks + 1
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
        self.store.give_up(batch, limit, message)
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

    # -- jobs ------------------------------------------------------------------------------------
    def _job(self, key: str, reward: RewardSpec, epochs: int, start: str | None = None,
             search: SearchPlan | None = None, history: list[float] | None = None) -> TrainJob:
        c = self.cfg
        return TrainJob(
            key=key, task=c.task, ppo=c.ppo, num_envs=c.scale.num_envs,
            mujoco_threads=c.mujoco_threads, reward=reward, seed=job_seed(c.seed, key),
            epochs=epochs, out_dir=str(self.store.job_dir(key)), card=self.card,
            start_state=start, search=search, torch_threads=c.ppo.update_threads,
            reward_max_step_ms=c.reward.max_step_ms, checkpoint_s=c.executor.checkpoint_s,
            logger="csv" if c.logger == "wandb" else c.logger,  # one W&B run per run, not job
            fitness=c.fitness, keep=c.policy.keep, history=list(history or []),
            validation_seed=c.seed,
        )

    def _map(self, jobs: list[TrainJob]) -> list[JobResult]:
        """Run ``jobs`` on the executor: earlier attempts checked first, every state sealed."""
        for j in jobs:
            self.store.prepare(j)
        results = self.executor.map(jobs)
        for j, r in zip(jobs, results, strict=True):
            self.store.seal(j, r)
        return results

    def _train(self, cands: list[CandidateRecord], jobs: list[TrainJob]) -> list[JobResult]:
        results = self._map(jobs)
        for c, j, r in zip(cands, jobs, results, strict=True):
            c.job, c.epochs, c.frames, c.search = j.key, r.epochs, r.frames, r.search
            self.validation_frames += r.validation_frames
            if r.status == "ok":
                c.score = self._fitness(r).value
            else:
                c.status, c.error = "train_failed", r.reason
            if self.progress is not None:
                self.progress.update(1)
        return results

    def _extend(self, key: str, winner: CandidateRecord, result: JobResult, epochs: int) -> Best:
        """Train the winner ``epochs`` more (``epochs == 0``: take it as it is).

        The extension continues the winner's training (from its end state; its fitness runs
        over the winner's epochs too). Under ``policy.keep=best`` the kept state is the
        winner's or the extension's, whichever fitness is higher; under ``last``, the end.
        """
        assert winner.reward is not None and result.state_path is not None
        records = list(result.records)
        kept = self._fitness(result)
        state, digest, at, job = result.state_path, result.state_sha256, result.best_epoch, result
        if epochs > 0:
            end, _ = result.end_state
            ext = self._map([self._job(key, winner.reward, epochs, start=end,
                                       history=task_scores(records))])[0]
            self._account(ext)
            if ext.status == "ok" and ext.state_path is not None:
                records += ext.records
                new = self._fitness(ext)
                better = beats(new, kept)
                if better or self.cfg.policy.keep == "last":
                    state, digest, at, job = ext.state_path, ext.state_sha256, ext.best_epoch, ext
                if better:
                    kept = new
        start = len(records) - len(job.records)  # the kept job's first epoch in the phase
        last = self.cfg.policy.keep == "last"
        picked = at if self.cfg.fitness.name == "validation" else at + 1
        return Best(state, winner.reward, winner.code_path, self.store.read_code(winner.code_path),
                    records, kept.value, winner.batch, state_sha256=digest, se=kept.se,
                    best_epoch=at, trained=len(records) if last else start + at,
                    scored=len(records) if last else min(len(records), start + picked))

    def _fitness(self, r: JobResult) -> Fitness:
        """A result's fitness (recomputed from its records where an older roska wrote none)."""
        return recorded_fitness(r.fitness, r.fitness_se, r.records, self.cfg.fitness)

    def _account(self, r: JobResult) -> None:
        self.extra_epochs += r.epochs
        self.extra_frames += r.frames
        self.validation_frames += r.validation_frames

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
        with self.store.lock:
            self.store.check_config(self.cfg)
            with self.store.clock() as self.clock:
                return self._run()

    def _run(self) -> Summary:
        """Algorithm 1: per batch, ask (or reuse) rewards, train them, select, save."""
        t0 = time.perf_counter()
        self.extra_epochs = self.extra_frames = self.validation_frames = 0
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
                summary = self._finish(batches, best, t0, "stopped", str(err))
                raise RunStopped(
                    f"{err}. The run stopped after {len(batches)} of {self.rounds} batches; "
                    f"{self.store.summary_file} is of the best so far (batch {best.batch}, "
                    f"V = {best.score:.4f}); resume the run to ask batch {batch} afresh",
                    summary,
                ) from None
            ok = [x for x in cands if x.status == "ok"]
            results = self._train(ok, self._jobs_for(batch, ok, best, dp_round))
            epochs_before, _ = self.totals()
            self.candidates += cands
            self._log_alphas(epochs_before, ok)
            entry = BatchRecord(batch, dp_round, candidates=cands)
            batches.append(entry)
            good = [(x, r) for x, r in zip(ok, results, strict=True) if r.status == "ok"]
            if good:
                best, feedback, dp_round = self._select(entry, good, best, dp_round)
            else:
                entry.outcome = "all candidates failed in training"
            self.store.save_progress(batches, best, self.actor_meta)
        if best is None:
            raise RoundFailed("no candidate trained successfully in any batch")
        return self._finish(batches, best, t0)

    def _select(self, entry: BatchRecord, good: list[tuple[CandidateRecord, JobResult]],
                best: Best | None, dp_round: int) -> tuple[Best, Best, int]:
        """The batch's winner trains on and replaces ``theta_best`` if its V beats it.

        Returns the best, the next batch's feedback and the next batch's DP-round.
        """
        m, b, batch = self.method, self.cfg.scale.budget, entry.batch
        winner, wres = max(good, key=lambda xr: xr[0].score)
        ext = b(m.extend_first) if best is None else b(m.extend)
        cand_best = self._extend(f"b{batch:02d}_winner", winner, wres, ext)
        evolved = m.evolve and best is not None
        cand_best.lineage = (best.lineage if evolved and best else 0) + cand_best.trained
        entry.winner, entry.winner_score = winner.name, cand_best.score
        entry.best_score_before = best.score if best else None
        entry.extension = f"b{batch:02d}_winner" if ext > 0 else None
        new_best = best is None or beats(Fitness(cand_best.score, cand_best.se),
                                         Fitness(best.score, best.se), self.cfg.fitness.margin_se)
        if new_best:
            if best is not None and m.dynamic_population:
                dp_round += 1
            best = cand_best
            entry.outcome = "new best"
        elif m.dynamic_population and m.evolve:
            entry.outcome = "no improvement: dynamic population asks again"
        else:
            entry.outcome = "no improvement: the best so far is kept"
        assert best is not None
        if not m.dynamic_population:
            dp_round = batch + 1
        feedback = cand_best if m.feedback == "winner" else best
        entry.feedback_from = feedback.reward.name
        self.best_history.append(BestEntry(batch, best.score, best.code_path, best.reward.name))
        self._log(batch, entry, best, new_best)
        return best, feedback, dp_round

    # -- run-level logging: every step is the run's cumulative epochs so far -------------------
    def _log_config(self) -> None:
        """The resolved config as the run's hyper-parameters (once per process)."""
        if self.logger is None:
            return
        params = OmegaConf.to_container(OmegaConf.structured(self.cfg))
        assert isinstance(params, dict)
        log_hparams(self.logger, {str(k): v for k, v in params.items()})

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
        state, digest = self.store.best_state(best)
        stored = self.store.stored_eval(digest)
        if stored is not None:
            return stored
        rec = EvalRecord(seed=c.seed, checkpoint_sha256=digest)
        if episodes:
            task = make_task(c.task.name, num_envs=min(e.num_envs, episodes), seed=None,
                             nthread=c.mujoco_threads, **c.task.kwargs)
            try:
                ev = evaluate_policy(state, task, c.ppo, episodes, seed=c.seed,
                                     bootstrap=e.bootstrap)
            finally:
                task.close()
            rec.episodes, rec.score, rec.ci95 = ev.episodes, ev.score, ev.ci95
            rec.episode_scores = ev.episode_scores
        if e.retrain_seeds:
            keys = [f"retrain_s{i}" for i in range(e.retrain_seeds)]
            results = self._map([self._job(k, best.reward, c.scale.epochs_eureka) for k in keys])
            rec.retrain_jobs = keys
            rec.retrain_mts = [r.mts if r.status == "ok" else float("nan") for r in results]
        self.store.save_eval(rec)
        return rec

    def _finish(self, batches: list[BatchRecord], best: Best, t0: float,
                status: str = "finished", stop_reason: str = "") -> Summary:
        """Evaluate the best, write ``candidates.json`` and ``summary.json``; the summary."""
        epochs, frames = self.totals()
        c = self.cfg
        ev = self.evaluate(best)
        summary = Summary(
            task=c.task.name, method=c.method.name, scale=c.scale.name, seed=c.seed,
            mts=mts(best.records), tts_epochs=epochs, tts_frames=frames,
            fitness=c.fitness.name, fitness_value=best.score, fitness_se=best.se,
            keep=c.policy.keep, best_epoch=best.best_epoch,
            final_window=final_window(best.records[:best.scored]),
            validation_frames=self.validation_frames,
            planned_tts_epochs=planned_tts(c.method, c.scale), sequential_epochs=best.lineage,
            frames_per_epoch=c.scale.num_envs * c.ppo.horizon, batches=len(batches),
            candidates=len(self.candidates),
            failed_candidates=sum(x.status != "ok" for x in self.candidates),
            best_batch=best.batch,
            best_reward=str(self.store.best_reward) if best.code_path else None,
            best_checkpoint=str(self.store.best_policy), best_history=self.best_history,
            llm=self.llm_usage, status=status, stop_reason=stop_reason,
            label=method_label(c.method),
        )
        if ev is not None and ev.episodes:
            summary.eval_score, summary.eval_ci95 = ev.score, list(ev.ci95)
            summary.eval_episodes = ev.episodes
        retrain = [x for x in (ev.retrain_mts if ev else []) if x == x]
        if retrain:
            summary.retrain_seeds = len(retrain)
            summary.retrain_mts = float(np.mean(retrain))
            summary.retrain_mts_std = float(np.std(retrain, ddof=1)) if len(retrain) > 1 else 0.0
        summary.wall_s = time.perf_counter() - t0
        if self.clock is not None:
            summary.run_wall_s, summary.processes = self.clock.total(), self.clock.processes
            summary.commits = self.clock.commits()
        self.store.save_end(self.candidates, summary)
        return summary


__all__ = ["CheckpointError", "CoEvolution", "LazyDesigner", "RoundFailed", "RunStopped", "designer_for",
           "job_seed", "verify_state"]
