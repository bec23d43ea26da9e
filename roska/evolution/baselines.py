"""Single-policy baselines: PPO on the human reward or on the sparse task score."""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

from roska.config import Config
from roska.envs import make_task
from roska.metrics import mts
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import EpochRecord, PPOTrainer


@dataclasses.dataclass
class RunSummary:
    """What a run reports (also written to ``summary.json``)."""

    task: str
    method: str
    scale: str
    seed: int
    mts: float
    epochs: int
    frames: int
    frames_per_epoch: int
    wall_s: float
    best_checkpoint: str

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def write_records(path: Path, records: list[EpochRecord]) -> None:
    """Append epoch records to a JSON-lines file."""
    with path.open("a") as f:
        for r in records:
            f.write(json.dumps(r.to_dict()) + "\n")


def train_baseline(
    cfg: Config, run_dir: Path, logger: Any = None, progress: Any = None
) -> RunSummary:
    """Train one policy on ``cfg.method.name`` (``human`` or ``sparse``) for ``epochs_eureka``.

    Writes ``records.jsonl`` (one line per epoch), ``policy.pt`` and ``summary.json`` into
    ``run_dir``.
    """
    if cfg.method.name not in ("human", "sparse"):
        raise ValueError(f"train_baseline runs human or sparse, not {cfg.method.name!r}")
    t0 = time.perf_counter()
    task = make_task(
        cfg.task.name,
        num_envs=cfg.scale.num_envs,
        seed=cfg.seed,
        nthread=cfg.mujoco_threads,
        **cfg.task.kwargs,
    )
    trainer = PPOTrainer(
        task, builtin_reward(cfg.method.name, task), cfg.ppo, seed=cfg.seed, logger=logger
    )
    records_path = run_dir / "records.jsonl"
    records_path.write_text("")  # a baseline re-run in the same dir starts its records afresh
    records: list[EpochRecord] = []

    def on_epoch(rec: EpochRecord) -> None:
        records.append(rec)
        write_records(records_path, [rec])
        if progress is not None:
            progress.update(1)
            progress.set_postfix(score=f"{rec.task_score:.3f}", best=f"{mts(records):.3f}")

    trainer.learn(cfg.scale.epochs_eureka, callback=on_epoch)
    ckpt = run_dir / "policy.pt"
    trainer.save(ckpt)
    trainer.close()
    summary = RunSummary(
        task=cfg.task.name,
        method=cfg.method.name,
        scale=cfg.scale.name,
        seed=cfg.seed,
        mts=mts(records),
        epochs=trainer.epoch,
        frames=trainer.frames,
        frames_per_epoch=trainer.frames_per_epoch,
        wall_s=time.perf_counter() - t0,
        best_checkpoint=str(ckpt.name),
    )
    (run_dir / "summary.json").write_text(json.dumps(summary.to_dict(), indent=2))
    return summary
