"""A run directory as the co-evolution loop sees it: every path, every write, every check.

:class:`RunStore` is the one object that reads and writes a run directory while it runs
(:class:`~roska.rundir.RunLayout` names the files; :mod:`roska.records` gives each its type):

* the designer's requests and replies per (batch, attempt), read back on resume;
* where each reply's reward is checked, and the feedback of one that failed;
* the gave-up marker of a batch whose rewards all failed for good;
* the job directories: before a job runs, an earlier attempt is verified (a stored result, its
  trained state's SHA-256, a checkpoint of this very job) or set aside under ``retried/``;
  after it runs, its state's SHA-256 is recorded (:meth:`RunStore.seal`) and verified before
  every later use (:meth:`RunStore.verify`);
* the progress after each batch (``rounds.json``, ``best/``), the held-out evaluation, the
  candidates and the summary.

So :class:`~roska.evolution.orchestrator.CoEvolution` holds the algorithm and no path.
"""

from __future__ import annotations

import json
import logging
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import torch
from omegaconf import OmegaConf

from roska.config import Config
from roska.evolution.clock import RunClock
from roska.evolution.jobs import CheckpointMismatch, TrainJob, load_checkpoint
from roska.llm.base import Reply
from roska.records import (
    BatchRecord,
    Best,
    BestRecord,
    CandidateRecord,
    CandidatesFile,
    CorruptRecord,
    EvalRecord,
    GaveUpRecord,
    JobResult,
    RecordError,
    RoundsFile,
    SearchCheckpoint,
    Summary,
    sha256_file,
    write_json,
)
from roska.rl.checkpoint import save_policy
from roska.rundir import (
    RewardFiles,
    RunDirError,
    RunLayout,
    RunLock,
    config_diff,
    load_saved_config,
)

log = logging.getLogger(__name__)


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


class Store(Protocol):
    """What the loop needs of a run directory (:class:`RunStore`; a test may pass another)."""

    root: Path
    lock: RunLock
    summary_file: Path
    best_policy: Path
    best_reward: Path

    def clock(self) -> RunClock: ...
    def check_config(self, cfg: Config) -> None: ...

    def stored_replies(self, batch: int, attempt: int) -> list[Reply] | None: ...
    def save_ask(self, batch: int, attempt: int, messages: Any, n: int,
                 replies: Sequence[Reply]) -> None: ...
    def reward_files(self, batch: int, attempt: int, k: int) -> RewardFiles: ...
    def save_check_error(self, files: RewardFiles, feedback: str) -> None: ...
    def read_code(self, path: str | None) -> str: ...
    def given_up(self, batch: int) -> int: ...
    def give_up(self, batch: int, attempts: int, reason: str) -> None: ...
    def job_dir(self, key: str) -> Path: ...
    def prepare(self, job: TrainJob) -> None: ...
    def seal(self, job: TrainJob, result: JobResult) -> None: ...
    def save_progress(self, batches: list[BatchRecord], best: Best | None,
                      actor_meta: Mapping[str, Any]) -> None: ...
    def best_state(self, best: Best) -> tuple[dict[str, Any], str]: ...
    def stored_eval(self, digest: str) -> EvalRecord | None: ...
    def save_eval(self, record: EvalRecord) -> None: ...
    def save_end(self, candidates: list[CandidateRecord], summary: Summary) -> None: ...


class RunStore(RunLayout):
    """The run directory of one run: its paths (:class:`~roska.rundir.RunLayout`) and writes.

    Args:
        root: the run directory.
        lock: its :class:`~roska.rundir.RunLock` when the caller holds it already
            (``roska.main`` does); default: a new one.

    Raises:
        ValueError: ``lock`` is of another directory.
    """

    def __init__(self, root: str | Path, lock: RunLock | None = None) -> None:
        super().__init__(root)
        if lock is not None and lock.run_dir.resolve() != self.root:
            raise ValueError(f"the lock of {lock.run_dir} was given for the run in {self.root}")
        self.lock = lock if lock is not None else RunLock(self.root)
        self._digests: dict[str, str] = {}  # state path -> SHA-256 recorded in its result

    # -- the directory ----------------------------------------------------------------------
    def clock(self) -> RunClock:
        """The run's clock (``clock.json``): every process's seconds."""
        return RunClock(self.root)

    def check_config(self, cfg: Config) -> None:
        """Refuse a directory that holds a run of another config.

        Raises:
            RunDirError: its ``config.yaml`` differs from ``cfg`` (names the keys).
        """
        if not self.config_file.exists():
            return
        diff = config_diff(load_saved_config(self.root), cfg)
        if diff:
            raise RunDirError(
                f"{self.root} holds a run of another config (config.yaml), which differs in: "
                f"{'; '.join(diff)}"
            )

    def save_config(self, cfg: Config) -> None:
        """``config.yaml``: the resolved config, as Hydra's YAML."""
        self.config_file.write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))

    # -- the designer's replies ----------------------------------------------------------------
    def stored_replies(self, batch: int, attempt: int) -> list[Reply] | None:
        """The replies an earlier process got for this ask (``None``: not asked yet).

        Raises:
            CorruptRecord: ``replies.json`` does not parse (says how to ask again).
        """
        stored = self.replies_file(batch, attempt)
        if not stored.exists():
            return None
        try:
            return [Reply.from_dict(r) for r in json.loads(stored.read_text())]
        except (ValueError, TypeError, KeyError) as err:
            raise CorruptRecord(
                f"{stored}: unreadable ({type(err).__name__}: {err}); restore it, or delete "
                f"{stored.parent} to ask the designer again (new replies: the run then differs "
                "from the one that was interrupted)"
            ) from None

    def save_ask(self, batch: int, attempt: int, messages: Any, n: int,
                 replies: Sequence[Reply]) -> None:
        """The request and its replies, as sent and as received."""
        write_json(self.request_file(batch, attempt), {"messages": messages, "n": n})
        write_json(self.replies_file(batch, attempt), [r.to_dict() for r in replies])

    def save_check_error(self, files: RewardFiles, feedback: str) -> None:
        """Why a reply's reward failed its checks (the feedback the designer gets)."""
        files.error.write_text(feedback)

    @staticmethod
    def read_code(path: str | None) -> str:
        """A reward's checked code ("" for none: a built-in)."""
        return Path(path).read_text() if path else ""

    def given_up(self, batch: int) -> int:
        """Asks of ``batch`` that an earlier run replayed or made before it gave up (0: none)."""
        marker = self.gave_up_file(batch)
        if not marker.exists():
            return 0
        try:
            return GaveUpRecord.load(marker).attempts
        except CorruptRecord:  # count the stored asks instead
            n = 0
            while self.replies_file(batch, n).exists():
                n += 1
            return n

    def give_up(self, batch: int, attempts: int, reason: str) -> None:
        """Mark ``batch`` as given up after ``attempts`` asks (a resume asks afresh)."""
        GaveUpRecord(batch=batch, attempts=attempts, reason=reason).save(self.gave_up_file(batch))

    # -- jobs: stored results verified, trained states sealed ----------------------------------
    def prepare(self, job: TrainJob) -> None:
        """Before ``job`` runs: an earlier attempt that is not to be trusted is set aside.

        That is a stored result that fails its checks, or a directory without a result or a
        checkpoint of this job (the attempt was killed); it is moved under ``retried/`` and the
        job trains again in an empty directory, so its scalars are not appended to the killed
        attempt's. A killed attempt with a checkpoint of this job continues from it
        (:func:`~roska.evolution.jobs.run_job`). The job's start state must be the one recorded.

        Raises:
            CheckpointError: the start state is missing or damaged.
        """
        out = Path(job.out_dir)
        why = self._distrust(job, out)
        if why is not None:
            aside = self._set_aside(out)
            log.warning("job %s: %s; training it again (the earlier attempt is in %s)",
                        job.key, why, aside)
        if job.start_state:
            self.verify(job.start_state)

    def _distrust(self, job: TrainJob, out: Path) -> str | None:
        """Why ``job``'s earlier attempt in ``out`` is not to be used (``None``: it is)."""
        path = self.result_file(out)
        if path.exists():
            try:
                stored = JobResult.load(path)
            except CorruptRecord as err:
                return str(err)
            if stored.status == "failed" and stored.fault == "infrastructure":
                return f"its stored failure was not the candidate's ({stored.reason})"
            if stored.status == "ok" and stored.state_path:
                return self._stored_state(stored, path)
            return None
        if not (out.is_dir() and any(out.iterdir())):
            return None
        try:
            ckpt = load_checkpoint(job)
        except CheckpointMismatch as err:
            return f"an earlier attempt stopped before its result, and {err}"
        if ckpt is None:
            return "an earlier attempt stopped before its result and before its first checkpoint"
        if isinstance(ckpt, SearchCheckpoint):
            log.info("job %s: continuing from its checkpoint after %d trials of its alpha "
                     "search", job.key, len(ckpt.trials))
        else:
            log.info("job %s: continuing from its checkpoint after epoch %d of %d",
                     job.key, len(ckpt.phase), job.epochs)
        return None

    def _set_aside(self, out: Path) -> Path:
        """Move a job's earlier attempt to ``<run>/retried/<key>.<n>`` (n = 0, 1, ...)."""
        self.retried_dir.mkdir(exist_ok=True)
        n = 0
        while (self.retried_dir / f"{out.name}.{n}").exists():
            n += 1
        dest = self.retried_dir / f"{out.name}.{n}"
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
        last = stored.last_state_path
        if last:
            if not Path(last).is_file() or (stored.last_sha256
                                            and sha256_file(last) != stored.last_sha256):
                return f"its end state {last} is missing or damaged"
            self._digests[str(last)] = stored.last_sha256 or sha256_file(last)
        return None

    def seal(self, job: TrainJob, result: JobResult) -> None:
        """Record the SHA-256 of a returned result's states (in ``result.json`` too).

        Raises:
            CheckpointError: the job reported a state that is not there.
        """
        if result.status != "ok" or not result.state_path:
            return
        changed = False
        for path, field in ((result.state_path, "state_sha256"),
                            (result.last_state_path, "last_sha256")):
            if not path:
                continue
            if not getattr(result, field):
                if not Path(path).is_file():
                    raise CheckpointError(
                        f"{path}: job {job.key} reported this trained state, which is not "
                        f"there; delete {job.out_dir} and resume the run to train it again"
                    )
                setattr(result, field, sha256_file(path))
                changed = True
            self._digests[str(path)] = getattr(result, field)
        if changed:
            result.save(self.result_file(Path(job.out_dir)))

    def verify(self, state_path: str, digest: str | None = None) -> None:
        """Check a trained state against its recorded SHA-256 (``digest``, or the sealed one).

        Raises:
            CheckpointError: it is missing or damaged.
        """
        verify_state(state_path, digest if digest is not None
                     else self._digests.get(str(state_path), ""))

    # -- progress, the best policy, the end ----------------------------------------------------
    def save_progress(self, batches: list[BatchRecord], best: Best | None,
                      actor_meta: Mapping[str, Any]) -> None:
        """After a batch: ``rounds.json``, and ``best/`` (policy, actor, reward, record).

        ``actor_meta``: :func:`~roska.rl.checkpoint.policy_meta` of the run's task and PPO
        config, written into ``best/actor.pt`` beside the weights.
        """
        RoundsFile(batches=batches).save(self.rounds_file)
        if best is None:
            return
        self.best_dir.mkdir(exist_ok=True)
        verify_state(best.state_path, best.state_sha256)
        shutil.copyfile(best.state_path, self.best_policy)
        verify_state(str(self.best_policy), best.state_sha256)
        save_policy(self.best_actor, torch.load(self.best_policy, weights_only=False),
                    dict(actor_meta))
        if best.code_path:
            shutil.copyfile(best.code_path, self.best_reward)
        BestRecord(score=best.score, batch=best.batch, reward=best.reward,
                   code_path=best.code_path, se=best.se,
                   best_epoch=best.best_epoch).save(self.best_record)

    def best_state(self, best: Best) -> tuple[dict[str, Any], str]:
        """``best/policy.pt``, verified to be ``best``'s state, and its SHA-256.

        Raises:
            CheckpointError: it is missing or not ``best``'s.
        """
        verify_state(str(self.best_policy), best.state_sha256)
        return torch.load(self.best_policy, weights_only=False), sha256_file(self.best_policy)

    def stored_eval(self, digest: str) -> EvalRecord | None:
        """``best/eval.json`` if it is of the checkpoint with SHA-256 ``digest`` (else ``None``)."""
        if not self.eval_file.exists():
            return None
        try:
            old = EvalRecord.load(self.eval_file)
        except RecordError:
            return None  # unreadable: evaluate again
        return old if old.checkpoint_sha256 == digest else None

    def save_eval(self, record: EvalRecord) -> None:
        record.save(self.eval_file)

    def save_end(self, candidates: list[CandidateRecord], summary: Summary) -> None:
        """``candidates.json`` and ``summary.json`` (the last files a run writes)."""
        CandidatesFile(candidates=candidates).save(self.candidates_file)
        summary.save(self.summary_file)


__all__ = ["CheckpointError", "RunStore", "Store", "verify_state"]
