"""Policy evolution on a real task: fusion of trainer states and a short SC-BO run on ant."""

import math

import pytest
import torch

from roska.config import PPOConfig
from roska.envs import make_task
from roska.evolution.policy import (
    TrainedPolicy,
    evolve_policy,
    fresh_init_state,
    fused_start,
    window_score,
)
from roska.evolution.search import SCBO, FixedAlpha
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import EpochRecord, PPOTrainer

CFG = PPOConfig(horizon=8, minibatch_size=32, ppo_epochs=1, actor_hidden=[32], critic_hidden=[32])


def _factory(seed=0):
    def make():
        task = make_task("ant", num_envs=4, seed=seed)
        return PPOTrainer(task, builtin_reward("human", task), CFG, seed=seed)

    return make


@pytest.fixture(scope="module")
def best_state():
    tr = _factory()()
    tr.learn(2)  # a briefly trained theta_best
    return tr.state_dict()


def test_fresh_init_is_seeded_and_leaves_global_rng_alone():
    torch.manual_seed(123)
    before = torch.rand(1)
    torch.manual_seed(123)
    a = fresh_init_state(60, 8, CFG, seed=5)
    after = torch.rand(1)
    b = fresh_init_state(60, 8, CFG, seed=5)
    c = fresh_init_state(60, 8, CFG, seed=6)
    assert torch.equal(before, after)
    for k in a["actor"]:
        assert torch.equal(a["actor"][k], b["actor"][k])
    assert any(not torch.equal(a["actor"][k], c["actor"][k]) for k in a["actor"])


def test_fused_start_keeps_obs_stats_and_drops_reward_stats(best_state):
    init = fresh_init_state(60, 8, CFG, seed=1)
    f1 = fused_start(best_state, init, 1.0)
    f0 = fused_start(best_state, init, 0.0)
    for k, v in best_state["actor"].items():
        assert torch.equal(f1["actor"][k], v)
        assert torch.equal(f0["actor"][k], init["actor"][k])
    assert torch.equal(f0["obs_norm"]["loc"], best_state["obs_norm"]["loc"])
    assert "reward_norm" not in f0 and "optim" not in f0 and "epoch" not in f0
    tr = _factory()()
    tr.load_state_dict(f0)  # loads into a fresh trainer, with a fresh optimiser
    assert tr.epoch == 0 and tr.lr == CFG.lr


def _rec(score):
    return EpochRecord(0, 0, score, 0.0, 0.0, {}, {}, 0.0, 0.0, 0.0, 0.0)


def test_window_score():
    recs = [_rec(x) for x in (1.0, 2.0, 3.0, 5.0)]
    assert window_score(recs, 2) == 4.0
    assert window_score(recs, 10) == 2.75
    assert math.isnan(window_score([], 2))


def test_short_scbo_run_on_ant(best_state):
    init = fresh_init_state(60, 8, CFG, seed=1)
    search = SCBO(initial_points=(0.0, 0.5, 1.0), num_evaluations=4, seed=0)
    res = evolve_policy(search, _factory(), best_state, init, epochs_bo=2)
    assert len(res.trials) == 4
    assert res.total_epochs == 8 and res.total_frames == 8 * 32
    assert isinstance(res.best_state, TrainedPolicy) and len(res.best_state.records) == 2
    assert res.best_score == max(t.score for t in res.trials)
    assert len(res.posterior["mean"]) == len(res.posterior["alpha"])
    # training continues from the best trial's state
    tr = _factory()()
    tr.load_state_dict(res.best_state.state)
    assert tr.epoch == 2
    tr.learn(1)


def test_failed_candidate_scores_nan_but_counts_its_epochs(best_state):
    class NaNLater:
        name = "nan_later"

        def __call__(self, state):
            x = torch.where(state["progress_buf"] > 10, float("nan"), 1.0)
            return x, {"x": x}

    def make():
        task = make_task("ant", num_envs=4, seed=0)
        return PPOTrainer(task, NaNLater(), CFG, seed=0)

    init = fresh_init_state(60, 8, CFG, seed=1)
    from roska.evolution.policy import make_evaluate

    res = make_evaluate(make, best_state, init, epochs=3, score_window=1)(0.5)
    assert math.isnan(res.score) and res.epochs == 1 and res.state is None
    with pytest.raises(Exception, match="non-finite|NaN|nan"):
        FixedAlpha(0.5).run(make_evaluate(make, best_state, init, epochs=3, score_window=1))
