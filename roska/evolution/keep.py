"""The kept state is the scored state: a training phase's fitness, followed epoch by epoch.

:class:`Keeper` is :meth:`~roska.rl.trainer.PPOTrainer.learn`'s callback. After every epoch it
adds the epoch's task score to a :class:`~roska.fitness.FitnessTracker` (and, under
``fitness=validation``, every ``every`` epochs and after the last, a validation round of the
current state), and when the fitness picks that epoch it keeps the state it scored:

* a task score is collected by the state *before* the epoch's update, so the state kept for
  epoch ``t`` is the one after ``t`` epochs (the keeper holds a copy of the state at the start
  of every epoch);
* a validation round scores the state *after* its epoch, which is kept as it is.

Under ``policy.keep=last`` nothing is copied: the fitness is followed, the state at the end is
kept. The copies are of a few small networks and Adam's moments: well under a millisecond an
epoch at the study's sizes, next to epochs of 0.2-0.4 s.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import torch

from roska.config import FitnessConfig, PPOConfig
from roska.envs.base import BatchedTask
from roska.fitness import Fitness, FitnessTracker
from roska.rl.evaluate import evaluate_policy
from roska.rl.trainer import EpochRecord, PPOTrainer

#: validation rounds reset with ``VALIDATION_SEED_OFFSET + seed + round``: above every training
#: job's seed (< 2**31) and the held-out test's (``2**31 + seed + round``)
VALIDATION_SEED_OFFSET = 2**33

#: a validation round: the trainer -> (mean score, its standard error, env steps)
Validate = Callable[[PPOTrainer], tuple[float, float, int]]


def snapshot(trainer: PPOTrainer) -> dict[str, Any]:
    """A copy of the trainer's state that later training does not change (Adam's moments too)."""
    return copy.deepcopy(trainer.state_dict())


def validator(task: BatchedTask, ppo: PPOConfig, episodes: int, seed: int) -> Validate:
    """A validation round on ``task``: the same ``episodes`` episodes every round.

    Args:
        task: a task built for evaluation (its copies run one episode each per round).
        ppo: the PPO config of the states it validates.
        episodes: episodes per round.
        seed: the run's seed (every candidate of a run meets the same episodes: a paired
            comparison).

    Returns:
        A :data:`Validate`: the deterministic policy's mean task score over the episodes,
        ``sd / sqrt(episodes)`` (``ddof=1``; 0 for one episode) and the env steps it took
        (``num_envs`` per step of each round).
    """
    def validate(trainer: PPOTrainer) -> tuple[float, float, int]:
        steps = 0

        def count(_round: int, _live: Any) -> None:
            nonlocal steps
            steps += 1

        # the policy is built (drawing an init it then overwrites) in a fork of torch's RNG:
        # training goes on exactly as without the round
        with torch.random.fork_rng(devices=[]):
            ev = evaluate_policy(trainer.state_dict(), task, ppo, episodes,
                                 seed=VALIDATION_SEED_OFFSET - 2**31 + seed, bootstrap=1,
                                 on_step=count)
        rounds = math.ceil(episodes / task.num_envs)
        scores = np.asarray(ev.episode_scores, dtype=np.float64)
        se = float(scores.std(ddof=1) / math.sqrt(scores.size)) if scores.size > 1 else 0.0
        return ev.score, se, (steps - rounds) * task.num_envs  # on_step also runs per reset

    return validate


class Keeper:
    """``learn``'s callback that follows a phase's fitness and keeps the state it scores.

    Args:
        trainer: the trainer of the phase (its state now is the phase's start).
        cfg: the fitness.
        keep_best: keep the scored state (``policy.keep=best``); else only follow.
        epochs: epochs this trainer trains in the phase (the last is always validated).
        history: task scores of the phase before this trainer (:class:`FitnessTracker`).
        validate: the validation round (needed under ``fitness=validation``).
        done: epochs this trainer trained before (a resumed job), with ``state``
            (:meth:`state`) restoring what was kept.
    """

    def __init__(self, trainer: PPOTrainer, cfg: FitnessConfig, keep_best: bool, epochs: int,
                 history: Iterable[float] = (), validate: Validate | None = None,
                 state: dict[str, Any] | None = None) -> None:
        if cfg.name == "validation" and validate is None:
            raise ValueError("fitness=validation needs a validation round")
        self.trainer, self.cfg, self.keep_best = trainer, cfg, keep_best
        self.epochs, self.validate = epochs, validate
        self.tracker = FitnessTracker(cfg, history)
        self.done = 0
        self.kept: dict[str, Any] | None = None
        self.validation_frames = 0
        if state is not None:
            self._restore(state)
        self.start = snapshot(trainer) if keep_best else None

    def __call__(self, rec: EpochRecord) -> None:
        t = self.done
        self.done += 1
        if self.tracker.add_epoch(rec.task_score) and self.keep_best:
            self.kept = self.start
        if self.validate is not None and (self.done % self.cfg.every == 0
                                          or self.done == self.epochs):
            mean, se, frames = self.validate(self.trainer)
            self.validation_frames += frames
            if self.tracker.add_validation(t, mean, se) and self.keep_best:
                self.kept = snapshot(self.trainer)
        if self.keep_best:
            self.start = snapshot(self.trainer)

    def fitness(self) -> Fitness:
        """The fitness of this trainer's epochs so far."""
        return self.tracker.finish()

    def state(self) -> dict[str, Any]:
        """What a checkpoint needs to continue this keeper (scores, best, kept state)."""
        return {"scores": self.tracker.scores[len(self.tracker.history):],
                "best": self.tracker.best.to_dict(), "kept": self.kept,
                "validation_frames": self.validation_frames}

    def _restore(self, state: dict[str, Any]) -> None:
        self.tracker.scores += [float(s) for s in state["scores"]]
        self.tracker.best = Fitness.from_dict(state["best"])
        self.done = len(state["scores"])
        self.kept = state["kept"]
        self.validation_frames = int(state["validation_frames"])


__all__ = ["VALIDATION_SEED_OFFSET", "Keeper", "Validate", "snapshot", "validator"]
