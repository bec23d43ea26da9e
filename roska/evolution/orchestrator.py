"""The co-evolution loop (Algorithm 1) and Eureka's loop, on one run directory.

Rounds ("batches") ask the designer for K rewards, check and compile them, and train one policy
per accepted reward through the executor:

* ``eureka``: every candidate from scratch for ``epochs_eureka``; the batch's best reward and
  its measurements are fed back; the output is the best policy over all batches.
* ``roska`` / ``roska_fixed``: batch 0 trains each candidate from scratch (``epochs_init``), the
  best gets ``epochs_best_first`` more and becomes ``theta_best``. Each later batch evolves every
  candidate from ``theta_best`` (alpha search, ``epochs_bo`` per evaluation, then
  ``epochs_post``); the batch's best gets ``epochs_best`` more and replaces ``theta_best`` only
  if it beats ``V(theta_best)``. Otherwise the next batch is another population of the same
  DP-round (same feedback, same ``theta_0``): the dynamic population. ``rounds`` batches in all.
* ``roska_u``: as the paper's ROSKA-U TTS formula: batch 0 from scratch for ``epochs_eureka``;
  later candidates are searched uniformly (``epochs_uniform`` per alpha) and each then trained
  ``epochs_best`` more; the batch's best is compared with ``V(theta_best)``.

``V(theta)`` is the MTS (max per-epoch mean task score) of the policy's last training phase:
for an evolved candidate, the best alpha's T_BO epochs, its post-training and, for a batch's
winner, its extension. Everything is written under the run directory as it happens; running
again on the same directory loads what is done (LLM replies, job results) and continues.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import time
import zlib
from pathlib import Path
from typing import Any

from roska.config import Config
from roska.evolution.executors import Executor, InProcessExecutor
from roska.evolution.jobs import JobResult, RewardSpec, TrainJob
from roska.metrics import mts


class RoundFailed(RuntimeError):
    """Every candidate of a batch failed, also after the bounded re-asks."""


def job_seed(seed: int, key: str) -> int:
    """A job's seed from the run's seed and the job's key: independent of execution order."""
    return zlib.crc32(f"{seed}:{key}".encode()) & 0x7FFFFFFF


def _write_json(path: Path, obj: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, allow_nan=True, default=str))
    os.replace(tmp, path)


@dataclasses.dataclass
class Candidate:
    """One reward of one batch and what became of it."""

    batch: int
    index: int
    name: str
    status: str  # "ok" | "compile_error" | "train_failed"
    error: str = ""
    code_path: str | None = None
    score: float = float("nan")  # V: MTS of its evaluation phase
    epochs: int = 0
    frames: int = 0
    search: dict[str, Any] | None = None
    job: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclasses.dataclass
class Best:
    """``theta_best`` and ``R_best``: the state file, the reward code, its records and V."""

    state_path: str
    code_path: str
    code: str
    records: list[dict[str, Any]]
    score: float
    batch: int


class CoEvolution:
    """Runs ``cfg.method`` (eureka, roska, roska_u, roska_fixed) in ``run_dir``.

    Args:
        cfg: the run's config.
        run_dir: where everything is written (and read back on resume).
        designer: a :class:`~roska.llm.base.RewardDesigner` (default: from ``cfg.llm``).
        executor: where candidates train (default: in-process).
        max_reasks: how often a batch whose candidates all failed is asked again.
    """

    def __init__(
        self,
        cfg: Config,
        run_dir: Path,
        designer: Any = None,
        executor: Executor | None = None,
        max_reasks: int = 3,
        progress: Any = None,
    ) -> None:
        from roska.envs import make_task

        if cfg.method.name not in ("eureka", "roska", "roska_u", "roska_fixed"):
            raise ValueError(f"CoEvolution runs eureka or a ROSKA variant, not {cfg.method.name}")
        self.cfg = cfg
        self.run_dir = Path(run_dir)
        if designer is None:
            from roska.llm.factory import make_designer

            designer = make_designer(cfg.llm, self.run_dir, seed=cfg.seed)
        self.designer = designer
        self.executor = executor or InProcessExecutor()
        self.max_reasks = max_reasks
        self.progress = progress
        # one small task instance for prompts, specs and the dry-run batch
        self.task = make_task(cfg.task.name, num_envs=16, seed=cfg.seed, nthread=1, **cfg.task.kwargs)
        self._state = None
        self.candidates: list[Candidate] = []
        self.llm_usage = {"calls": 0, "replies": 0, "prompt_tokens": 0, "completion_tokens": 0,
                          "cost_usd": 0.0, "cached_replies": 0}
        self.best_history: list[dict[str, Any]] = []

    # -- helpers -----------------------------------------------------------------------------
    def _dry_state(self):
        if self._state is None:
            from roska.reward.pipeline import sample_reward_state

            self._state = sample_reward_state(self.task, num_envs=16, seed=self.cfg.seed)
        return self._state

    def _job(self, key: str, reward: RewardSpec, epochs: int, start: str | None = None,
             search: dict[str, Any] | None = None) -> TrainJob:
        c = self.cfg
        return TrainJob(
            key=key, task=c.task, ppo=c.ppo, num_envs=c.scale.num_envs,
            mujoco_threads=c.mujoco_threads, reward=reward, seed=job_seed(c.seed, key),
            epochs=epochs, out_dir=str(self.run_dir / "jobs" / key), start_state=start,
            search=search, torch_threads=c.ppo.update_threads, logger=c.logger,
        )

    def _ask(self, batch: int, attempt: int, best: Best | None, error: Candidate | None) -> list[str]:
        """K reply texts for ``batch`` (read back from the run dir when they exist)."""
        from roska.llm.base import Reply
        from roska.llm.prompts import design_request

        bdir = self.run_dir / "rounds" / f"b{batch:02d}" / f"ask{attempt}"
        stored = bdir / "replies.json"
        if stored.exists():
            replies = [Reply.from_dict(r) for r in json.loads(stored.read_text())]
        else:
            kwargs: dict[str, Any] = {}
            if error is not None:
                failed = Path(error.code_path).read_text() if error.code_path else ""
                kwargs = {"error_feedback": error.error, "failed_code": failed}
            elif best is not None:
                kwargs = {"best_code": best.code, "records": best.records}
            # A seed per request: a dynamic-population re-ask repeats the same prompt, and must
            # still get fresh samples (from providers that take a seed, and past the cache).
            req = design_request(self.task, self.cfg.scale.samples,
                                 seed=job_seed(self.cfg.seed, f"ask_b{batch}_{attempt}"),
                                 round_index=batch, **kwargs)
            _write_json(bdir / "request.json", {"messages": req.messages, "n": req.n})
            replies = self.designer.generate(req)
            _write_json(stored, [r.to_dict() for r in replies])
        self.llm_usage["calls"] += 1
        for r in replies:
            self.llm_usage["replies"] += 1
            self.llm_usage["prompt_tokens"] += r.prompt_tokens
            self.llm_usage["completion_tokens"] += r.completion_tokens
            self.llm_usage["cost_usd"] += r.cost_usd
            self.llm_usage["cached_replies"] += int(r.cached)
        return [r.text for r in replies]

    def _compile(self, batch: int, attempt: int, texts: list[str]) -> list[Candidate]:
        from roska.reward.errors import RewardError
        from roska.reward.pipeline import reward_from_reply

        out = []
        cdir = self.run_dir / "rounds" / f"b{batch:02d}" / f"ask{attempt}"
        for k, text in enumerate(texts):
            name = f"reward_b{batch:02d}_a{attempt}_k{k}"
            try:
                rew = reward_from_reply(text, self.task, cdir, name, state=self._dry_state())
                out.append(Candidate(batch, k, name, "ok", code_path=str(rew.path)))
            except RewardError as err:
                (cdir / f"{name}.error.txt").write_text(err.feedback)
                code = cdir / f"{name}.py"
                out.append(Candidate(batch, k, name, "compile_error", error=err.feedback,
                                     code_path=str(code) if code.exists() else None))
        return out

    def _candidates(self, batch: int, best: Best | None) -> list[Candidate]:
        """Ask and compile; a batch whose replies all fail to compile is asked again (bounded)."""
        error = None
        for attempt in range(self.max_reasks + 1):
            cands = self._compile(batch, attempt, self._ask(batch, attempt, best, error))
            if any(c.status == "ok" for c in cands):
                return cands
            self.candidates += cands
            error = cands[0]
        raise RoundFailed(
            f"batch {batch}: all {self.cfg.scale.samples} rewards failed their checks "
            f"{self.max_reasks + 1} times; last error: {error.error if error else '?'}"
        )

    def _train(self, cands: list[Candidate], jobs: list[TrainJob]) -> list[JobResult]:
        results = self.executor.map(jobs)
        for c, j, r in zip(cands, jobs, results, strict=True):
            c.job, c.epochs, c.frames, c.search = j.key, r.epochs, r.frames, r.search
            if r.status == "ok":
                c.score = r.mts
            else:
                c.status, c.error = "train_failed", r.reason
            if self.progress is not None:
                self.progress.update(1)
        return results

    def _extend(self, key: str, winner: Candidate, result: JobResult, epochs: int) -> Best:
        """Train the winner ``epochs`` more (``epochs == 0``: take it as it is)."""
        spec = RewardSpec("code", winner.name, winner.code_path)
        records = list(result.records)
        state = result.state_path
        if epochs > 0:
            ext = self.executor.map([self._job(key, spec, epochs, start=state)])[0]
            self._account(ext)
            if ext.status == "ok":
                records += ext.records
                state = ext.state_path
        code = Path(winner.code_path).read_text()
        return Best(state, winner.code_path, code, records, mts(records), winner.batch)

    def _account(self, r: JobResult) -> None:
        self.extra_epochs += r.epochs
        self.extra_frames += r.frames

    # -- the loop ------------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Run (or resume) the method; returns the summary (also in ``summary.json``)."""
        c, s = self.cfg, self.cfg.scale
        t0 = time.perf_counter()
        self.extra_epochs = self.extra_frames = 0
        method = c.method.name
        best: Best | None = None
        feedback_base: Best | None = None  # roska: theta_best; eureka: the last batch's winner
        dp_round = 0
        rounds_log = []
        for batch in range(s.rounds):
            cands = self._candidates(batch, feedback_base)
            ok = [x for x in cands if x.status == "ok"]
            evolve = method != "eureka" and best is not None
            jobs = []
            for x in ok:
                spec = RewardSpec("code", x.name, x.code_path)
                key = f"b{batch:02d}_{x.name}"
                if not evolve:
                    epochs = s.epochs_init if method in ("roska", "roska_fixed") else s.epochs_eureka
                    jobs.append(self._job(key, spec, epochs))
                else:
                    search = {
                        "method": dataclasses.asdict(c.method),
                        "epochs_bo": s.epochs_uniform if method == "roska_u" else s.epochs_bo,
                        "init_seed": job_seed(c.seed, f"theta0_dp{dp_round}"),
                    }
                    post = s.epochs_best if method == "roska_u" else s.epochs_post
                    jobs.append(self._job(key, spec, post, start=best.state_path, search=search))
            results = self._train(ok, jobs)
            self.candidates += cands
            good = [(x, r) for x, r in zip(ok, results, strict=True) if r.status == "ok"]
            entry = {"batch": batch, "dp_round": dp_round, "candidates": [x.to_dict() for x in cands]}
            if not good:
                entry["outcome"] = "all candidates failed in training"
                rounds_log.append(entry)
                self._save_progress(rounds_log, best, t0)
                continue
            winner, wres = max(good, key=lambda xr: xr[0].score)
            if method == "eureka":
                ext_epochs = 0
            elif best is None:
                ext_epochs = 0 if method == "roska_u" else (s.epochs_best_first or s.epochs_best)
            else:
                ext_epochs = 0 if method == "roska_u" else s.epochs_best
            cand_best = self._extend(f"b{batch:02d}_winner", winner, wres, ext_epochs)
            entry["winner"] = winner.name
            entry["winner_score"] = cand_best.score
            entry["best_score_before"] = best.score if best else None
            if best is None or cand_best.score > best.score:
                if best is not None:
                    dp_round += 1
                best = cand_best
                entry["outcome"] = "new best"
            elif method == "eureka":
                entry["outcome"] = "no improvement: the best so far is kept"
            else:
                entry["outcome"] = "no improvement: dynamic population asks again"
            # Eureka feeds back the batch's best reward (and keeps the best policy overall);
            # ROSKA feeds back theta_best's.
            feedback_base = cand_best if method == "eureka" else best
            entry["feedback_from"] = Path(feedback_base.code_path).stem
            self.best_history.append({"batch": batch, "score": best.score, "code": best.code_path})
            rounds_log.append(entry)
            self._save_progress(rounds_log, best, t0)
        if best is None:
            raise RoundFailed("no candidate trained successfully in any batch")
        return self._finish(rounds_log, best, t0)

    def _save_progress(self, rounds_log: list, best: Best | None, t0: float) -> None:
        _write_json(self.run_dir / "rounds.json", rounds_log)
        if best is not None:
            bdir = self.run_dir / "best"
            bdir.mkdir(exist_ok=True)
            shutil.copyfile(best.state_path, bdir / "policy.pt")
            shutil.copyfile(best.code_path, bdir / "reward.py")
            _write_json(bdir / "best.json", {"score": best.score, "batch": best.batch,
                                             "code_path": best.code_path})

    def totals(self) -> tuple[int, int]:
        """Exact TTS: epochs and frames of every job (searches, post-training, extensions)."""
        epochs = sum(x.epochs for x in self.candidates) + self.extra_epochs
        frames = sum(x.frames for x in self.candidates) + self.extra_frames
        return epochs, frames

    def _finish(self, rounds_log: list, best: Best, t0: float) -> dict[str, Any]:
        epochs, frames = self.totals()
        summary = {
            "task": self.cfg.task.name,
            "method": self.cfg.method.name,
            "scale": self.cfg.scale.name,
            "seed": self.cfg.seed,
            "mts": best.score,
            "tts_epochs": epochs,
            "tts_frames": frames,
            "frames_per_epoch": self.cfg.scale.num_envs * self.cfg.ppo.horizon,
            "batches": len(rounds_log),
            "candidates": len(self.candidates),
            "failed_candidates": sum(x.status != "ok" for x in self.candidates),
            "best_batch": best.batch,
            "best_reward": str(Path(self.run_dir / "best" / "reward.py")),
            "best_checkpoint": str(Path(self.run_dir / "best" / "policy.pt")),
            "best_history": self.best_history,
            "llm": self.llm_usage,
            "wall_s": time.perf_counter() - t0,
        }
        _write_json(self.run_dir / "candidates.json", [x.to_dict() for x in self.candidates])
        _write_json(self.run_dir / "summary.json", summary)
        return summary
