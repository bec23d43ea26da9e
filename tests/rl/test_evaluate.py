"""Held-out evaluation: whole episodes, deterministic actions, the task's episode fitness."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import IndependentNormal, ProbabilisticActor

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.actor_critic import DeterministicPolicy, build_actor_critic
from roska.rl.evaluate import bootstrap_ci, evaluate_policy
from roska.rl.trainer import PPOTrainer
from roska.rl.transforms import RunningObsNorm

CFG = PPOConfig(horizon=8, ppo_epochs=1, minibatch_size=64, actor_hidden=[16], critic_hidden=[16])


class ScriptedTask:
    """Two copies whose per-step scores and episode ends follow a script (any action)."""

    observation_dim, action_dim, num_envs = 3, 2, 2

    def __init__(self, fitness):
        self.episode_fitness = fitness
        # copy 0: scores 1, 2, 3 and ends at step 3; copy 1: 0, 0, 0, 4 and ends at step 4
        self.scores = [[1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [9.0, 4.0], [9.0, 9.0]]
        self.ends = [[False, False], [False, False], [True, False], [False, True], [True, True]]
        self.seeds = []

    def reset(self, seed=None):
        self.t = 0
        self.seeds.append(seed)
        return torch.zeros(2, 3)

    def step(self, actions, human_reward=True):
        s, e = self.scores[self.t], self.ends[self.t]
        self.t += 1
        return SimpleNamespace(observation=torch.zeros(2, 3), step_score=torch.tensor(s),
                               terminated=torch.tensor(e), truncated=torch.zeros(2, dtype=bool))


def _state():
    task = make_task("ant", num_envs=2, seed=0, nthread=1)
    trainer = PPOTrainer(task, builtin_reward("human", task), CFG, seed=0)
    trainer.learn(1)
    state = trainer.state_dict()
    trainer.close()
    return state


def test_episode_fitness_mean_and_last_by_hand():
    state = {"actor": _tiny_actor_state()}
    mean = evaluate_policy(state, ScriptedTask("mean"), _TINY, episodes=2, seed=5)
    assert mean.episode_scores == [2.0, 1.0] and mean.score == 1.5  # (1+2+3)/3, (0+0+0+4)/4
    last = evaluate_policy(state, ScriptedTask("last"), _TINY, episodes=2, seed=5)
    assert last.episode_scores == [3.0, 4.0] and last.score == 3.5
    task = ScriptedTask("last")
    three = evaluate_policy(state, task, _TINY, episodes=3, seed=5)  # two rounds, first 3 kept
    assert three.episode_scores == [3.0, 4.0, 3.0] and three.episodes == 3
    assert task.seeds == [2**31 + 5, 2**31 + 6]  # seeds no training job uses


_TINY = PPOConfig(actor_hidden=[4], critic_hidden=[4])


def _tiny_actor_state():
    actor, _ = build_actor_critic(3, 2, _TINY)
    return actor.state_dict()


def test_deterministic_policy_is_torchrls_deterministic_action():
    state = _state()
    task = make_task("ant", num_envs=2, seed=0, nthread=1)
    policy = DeterministicPolicy(state, task.observation_dim, task.action_dim, CFG)
    obs = torch.randn(5, task.observation_dim) * 3
    mine, _ = build_actor_critic(task.observation_dim, task.action_dim, CFG)
    mine.load_state_dict(state["actor"])
    actor = ProbabilisticActor(  # torchrl's actor over the same network: the reference
        TensorDictModule(mine.net, in_keys=["observation"], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"], distribution_class=IndependentNormal, return_log_prob=True,
    )
    norm = RunningObsNorm(task.observation_dim)
    norm.load_state_dict(state["obs_norm"])
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        want = actor(TensorDict(observation=norm.normalize(obs), batch_size=[5]))["action"]
    assert torch.allclose(policy(obs), want.clamp(-1, 1))


def test_evaluation_of_a_real_checkpoint_is_reproducible():
    state = _state()
    a = evaluate_policy(state, make_task("ant", num_envs=3, nthread=1, max_episode_steps=20),
                        CFG, episodes=5, seed=1)
    b = evaluate_policy(state, make_task("ant", num_envs=3, nthread=1, max_episode_steps=20),
                        CFG, episodes=5, seed=1)
    c = evaluate_policy(state, make_task("ant", num_envs=3, nthread=1, max_episode_steps=20),
                        CFG, episodes=5, seed=2)
    assert a.episode_scores == b.episode_scores and a.episodes == 5
    assert a.episode_scores != c.episode_scores
    assert a.ci95[0] <= a.score <= a.ci95[1]


def test_bootstrap_interval():
    vals = np.array([0.0, 1.0] * 50)
    lo, hi = bootstrap_ci(vals, 4000, seed=0)
    assert lo < 0.5 < hi and hi - lo == pytest.approx(2 * 1.96 * 0.05, rel=0.15)
    assert all(math.isnan(x) for x in bootstrap_ci(np.array([1.0])))
