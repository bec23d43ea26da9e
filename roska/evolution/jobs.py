"""Training jobs: the unit of work the orchestrator hands to an executor.

A :class:`TrainJob` is plain data (configs, a reward given by name or by the path of its code
file, the path of a start state), so it can run in this process, a process pool or a Ray worker,
and its result does not depend on where: every job is seeded by its own ``seed``. Results are
written next to the job (``result.json`` + ``state.pt``), which is also what makes a killed run
resumable: a job whose result exists is loaded, not run again.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import Any

import torch

from roska.config import MethodConfig, PPOConfig, TaskConfig
from roska.metrics import mts


@dataclasses.dataclass
class RewardSpec:
    """A reward to train on: ``builtin`` (``human``/``sparse``) or ``code`` (a checked file)."""

    kind: str
    name: str
    path: str | None = None


@dataclasses.dataclass
class TrainJob:
    """One policy to train (from scratch, from a state, or through an alpha search).

    Attributes:
        key: unique name within the run (also its directory name).
        task, ppo: configs; ``num_envs``/``mujoco_threads`` size the env.
        reward: what to train on.
        seed: seeds env copies, network init and sampling of this job.
        epochs: epochs to train after the start (or after the search, for ``search`` jobs).
        start_state: path of a trainer state to start from (``None``: from scratch).
        search: ``None``, or a policy-evolution search: ``{"method": MethodConfig fields,
            "epochs_bo": T_BO, "init_seed": seed of theta_0}``; ``start_state`` is theta_best.
        out_dir: where ``result.json`` and ``state.pt`` go.
        torch_threads: intra-op threads for this job's updates (0: leave as is).
        logger: ``csv`` | ``tensorboard`` | ``both`` | ``none``: torchrl loggers of the job's
            final training phase, under ``out_dir``.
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
    start_state: str | None = None
    search: dict[str, Any] | None = None
    torch_threads: int = 0
    logger: str = "none"


@dataclasses.dataclass
class JobResult:
    """What a job returns (and writes to ``result.json``)."""

    key: str
    status: str  # "ok" | "failed"
    reason: str
    records: list[dict[str, Any]]
    search: dict[str, Any] | None
    state_path: str | None
    epochs: int
    frames: int

    @property
    def mts(self) -> float:
        return mts(self.records)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def _result_path(job: TrainJob) -> Path:
    return Path(job.out_dir) / "result.json"


def load_result(job: TrainJob) -> JobResult | None:
    """The stored result of ``job`` if it completed before (resume), else ``None``."""
    p = _result_path(job)
    if not p.exists():
        return None
    return JobResult(**json.loads(p.read_text()))


def _write_json(path: Path, obj: Any) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1, allow_nan=True))
    os.replace(tmp, path)


def _make_reward(spec: RewardSpec, task: Any, workdir: Path):
    from roska.reward.builtin import builtin_reward

    if spec.kind == "builtin":
        return builtin_reward(spec.name, task)
    from roska.reward.pipeline import reward_from_file

    return reward_from_file(Path(spec.path), task, workdir)


def _make_logger(kind: str, out: Path) -> Any:
    from roska.rl.loggers import make_logger_for

    return make_logger_for(kind, out)


def run_job(job: TrainJob) -> JobResult:
    """Run ``job`` (or load its stored result) and return its result.

    The whole job runs with ``job.torch_threads`` intra-op threads (0: as the process has it):
    some of torch's CPU kernels round differently with another thread count, so bitwise equal
    results across executors need the same count (the process pool uses 1).
    """
    done = load_result(job)
    if done is not None:
        return done
    from roska.rl.trainer import torch_threads

    with torch_threads(job.torch_threads):
        return _run_job(job)


def _run_job(job: TrainJob) -> JobResult:
    from roska.envs import make_task
    from roska.evolution.policy import evolve_policy, fresh_init_state
    from roska.rl.trainer import PPOTrainer, TrainingFailed

    out = Path(job.out_dir)
    out.mkdir(parents=True, exist_ok=True)

    def make_trainer(logger: Any = None) -> PPOTrainer:
        task = make_task(
            job.task.name,
            num_envs=job.num_envs,
            seed=job.seed,
            nthread=job.mujoco_threads,
            **job.task.kwargs,
        )
        reward = _make_reward(job.reward, task, out)
        return PPOTrainer(task, reward, job.ppo, seed=job.seed, logger=logger)

    records: list[dict[str, Any]] = []
    search_dict = None
    start = torch.load(job.start_state, weights_only=False) if job.start_state else None
    epochs = frames = 0
    status, reason = "ok", ""
    trainer = None
    try:
        if job.search is not None:
            method = MethodConfig(**job.search["method"])
            probe = make_trainer()
            init = fresh_init_state(
                probe.task.observation_dim, probe.task.action_dim, job.ppo, job.search["init_seed"]
            )
            probe.close()
            res = evolve_policy(
                method.make_search(job.seed),
                make_trainer,
                start,
                init,
                job.search["epochs_bo"],
                method.score_window or None,
            )
            search_dict = res.to_dict()
            epochs, frames = res.total_epochs, res.total_frames
            records = [r.to_dict() for r in res.best_state.records]
            start = res.best_state.state
        trainer = make_trainer(_make_logger(job.logger, out))
        if start is not None:
            trainer.load_state_dict(start)
        fpe = trainer.frames_per_epoch
        try:
            recs = trainer.learn(job.epochs)
        except TrainingFailed as err:
            recs = err.records
            status, reason = "failed", err.reason
        records += [r.to_dict() for r in recs]
        epochs += len(recs)
        frames += len(recs) * fpe
    except Exception as err:  # a search where every alpha failed, a reward that won't compile
        status, reason = "failed", f"{type(err).__name__}: {err}"
        if search_dict is None and hasattr(err, "trials"):
            trials = list(err.trials)
            epochs += sum(t.epochs for t in trials)
            frames += sum(t.frames for t in trials)
    state_path = None
    if trainer is not None and status == "ok":
        state_path = str(out / "state.pt")
        trainer.save(state_path)
    if trainer is not None:
        trainer.close()
    result = JobResult(job.key, status, reason, records, search_dict, state_path, epochs, frames)
    _write_json(_result_path(job), result.to_dict())
    return result
