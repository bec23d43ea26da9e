"""Held-out evaluation of a trained policy: deterministic actions, fresh env seeds, whole episodes.

The same code scores every method's final policy at the end of a run and any checkpoint by
hand. Each copy of the batched task runs exactly one complete episode per round (a round
starts every copy afresh from the evaluation seed), so short episodes are not over-sampled.
An episode's fitness is the task's own reduction of its per-step score
(:attr:`~roska.envs.base.BatchedTask.episode_fitness`): the mean over the episode for tasks
scored per step (ant, humanoid: mean speed towards the target), the value at the episode's end
for tasks scored per episode (franka_cabinet: drawer open when it ended, 1/0; the hands: goals
reached), on the scale of the task score that MTS averages.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import torch

from roska.config import PPOConfig
from roska.envs.base import BatchedTask
from roska.rl.actor_critic import DeterministicPolicy

#: Offset that keeps evaluation seeds apart from training seeds (which are < 2**31).
EVAL_SEED_OFFSET = 2**31


@dataclasses.dataclass
class Evaluation:
    """What a held-out evaluation measured.

    Attributes:
        episode_scores: each episode's fitness, in copy order, round by round.
        score: their mean.
        ci95: a 95% percentile-bootstrap interval of the mean, ``[low, high]``.
        episodes: how many episodes.
        seed: the evaluation seed.
    """

    episode_scores: list[float]
    score: float
    ci95: list[float]
    episodes: int
    seed: int


def bootstrap_ci(values: np.ndarray, resamples: int = 2000, seed: int = 0,
                 level: float = 0.95) -> list[float]:
    """Percentile-bootstrap interval of the mean of ``values [E]`` (NaN for fewer than 2)."""
    values = np.asarray(values, dtype=np.float64)
    if values.size < 2:
        return [math.nan, math.nan]
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, values.size, size=(resamples, values.size))
    means = values[idx].mean(axis=1)
    a = (1.0 - level) / 2
    lo, hi = np.quantile(means, [a, 1.0 - a])
    return [float(lo), float(hi)]


#: ``on_step(round, live)`` of :func:`evaluate_policy`
StepHook = Callable[[int, torch.Tensor], None]


def _one_round(task: BatchedTask, policy: DeterministicPolicy, seed: int,
               on_step: StepHook | None = None, r: int = 0) -> np.ndarray:
    """Each copy's first complete episode from a reset with ``seed``: fitness ``[N]``."""
    n = task.num_envs
    obs = task.reset(seed=seed)
    total = torch.zeros(n, dtype=torch.float64)
    steps = torch.zeros(n, dtype=torch.float64)
    last = torch.zeros(n, dtype=torch.float64)
    running = torch.ones(n, dtype=torch.bool)
    if on_step is not None:
        on_step(r, running.clone())
    while bool(running.any()):
        out = task.step(policy(obs), human_reward=False)
        if on_step is not None:
            on_step(r, running.clone())
        s = out.step_score.double()
        total += torch.where(running, s, 0.0)
        steps += running.double()
        last = torch.where(running, s, last)
        running &= ~(out.terminated | out.truncated)
        obs = out.observation
    if task.episode_fitness == "last":
        return last.numpy()
    return (total / steps.clamp(min=1)).numpy()


def evaluate_policy(
    state: Mapping[str, Any],
    task: BatchedTask,
    ppo: PPOConfig,
    episodes: int,
    seed: int,
    bootstrap: int = 2000,
    on_step: StepHook | None = None,
    obs_norm: Mapping[str, float] | None = None,
) -> Evaluation:
    """Evaluate a checkpoint for ``episodes`` complete episodes with deterministic actions.

    Args:
        state: the trainer state to evaluate.
        task: a task built for evaluation (its ``num_envs`` copies run one episode per round;
            it is reset, and reseeded, by this function).
        ppo: the PPO config of the checkpoint.
        episodes: complete episodes to score (the first ``episodes`` of the rounds).
        seed: the evaluation seed; round ``r`` resets with ``EVAL_SEED_OFFSET + seed + r``,
            seeds no training job uses.
        bootstrap: resamples of the interval.
        on_step: called as ``on_step(round, live)`` after each round's reset and after each
            step, with ``live [N]`` (bool) marking the copies whose current state belongs to
            the episode they are scored on (after the reset all; after a step those that were
            still running before it, so an episode's last state is included), e.g. to render
            them (:mod:`roska.play`).
        obs_norm: the observation normaliser's settings (a policy file's ``meta["obs_norm"]``;
            ``None``: the trainer's defaults), as :func:`~roska.rl.actor_critic.policy_from_state`
            takes them.

    Returns:
        The :class:`Evaluation`.
    """
    if episodes < 1:
        raise ValueError(f"eval.episodes must be >= 1, got {episodes}")
    policy = DeterministicPolicy(state, task.observation_dim, task.action_dim, ppo, obs_norm)
    scores: list[np.ndarray] = []
    got, r = 0, 0
    while got < episodes:
        scores.append(_one_round(task, policy, EVAL_SEED_OFFSET + seed + r, on_step, r))
        got += task.num_envs
        r += 1
    vals = np.concatenate(scores)[:episodes]
    return Evaluation(
        episode_scores=[float(v) for v in vals],
        score=float(vals.mean()),
        ci95=bootstrap_ci(vals, bootstrap, seed),
        episodes=int(vals.size),
        seed=int(seed),
    )
