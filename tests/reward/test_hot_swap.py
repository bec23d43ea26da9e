"""A compiled reward hot-swapped into a running PPOTrainer, and one that turns NaN mid-training."""

from __future__ import annotations

import pytest

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import HumanReward
from roska.reward.compile import compile_reward
from roska.reward.pipeline import reward_from_source
from roska.rl.trainer import PPOTrainer, TrainingFailed

CFG = dict(horizon=8, minibatch_size=64, ppo_epochs=1, actor_hidden=[32], critic_hidden=[32])

SWAP = """\
import torch

def compute_reward(vel_loc: torch.Tensor, up_proj: torch.Tensor):
    forward = vel_loc[:, 0]
    constant = torch.ones_like(up_proj)
    return forward + constant, {"forward": forward, "constant": constant}
"""

# Deterministic NaN: log of a negative number once an episode is past 5 steps.
NAN_LATE = """\
import torch

def compute_reward(up_proj: torch.Tensor, progress_buf: torch.Tensor):
    budget = torch.log(5.5 - progress_buf.float())
    return up_proj + budget, {"up": up_proj, "budget": budget}
"""


@pytest.fixture
def trainer():
    task = make_task("ant", num_envs=8)
    t = PPOTrainer(task, HumanReward(task), PPOConfig(**CFG), seed=0)
    yield t
    t.close()


def test_swap_between_epochs_keeps_env_and_collector(trainer, tmp_path):
    first = trainer.learn(1)
    assert "progress_reward" in first[0].terms
    env, collector = trainer.env, trainer.collector
    # The whole pipeline, dry run included, in a process with a live trainer (collector, env
    # threads): the fork-based dry run must cope.
    reward = reward_from_source(SWAP, trainer.task, tmp_path, "swap", num_envs=8)
    assert reward.report.term_names == ["forward", "constant"]
    trainer.set_reward(reward)
    assert trainer.reward is reward
    second = trainer.learn(1)
    assert set(second[0].terms) == {"forward", "constant"}
    assert second[0].terms["constant"] == pytest.approx(1.0)
    assert trainer.env is env and trainer.collector is collector
    assert second[0].frames == 2 * 8 * 8


def test_reward_turning_nan_stops_training(trainer, tmp_path):
    trainer.learn(1)
    reward = compile_reward(NAN_LATE, trainer.task.reward_state_spec, tmp_path, "nan_late")
    trainer.set_reward(reward)
    with pytest.raises(TrainingFailed) as info:
        trainer.learn(3)
    assert "'nan_late'" in info.value.reason and "non-finite" in info.value.reason
    assert info.value.records == []
    assert trainer.failed == info.value.reason
