"""PPOTrainer: records, state round trips, checkpoints, determinism, learning on ant."""

import json
import math

import pytest
import torch

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import PPOTrainer, TrainingFailed

TINY = PPOConfig(horizon=8, minibatch_size=32, ppo_epochs=2, actor_hidden=[32], critic_hidden=[32])


def _trainer(seed=0, name="ant", cfg=TINY, n=4, reward="human"):
    task = make_task(name, num_envs=n, seed=seed)
    return PPOTrainer(task, builtin_reward(reward, task), cfg, seed=seed)


def test_records():
    tr = _trainer()
    recs = tr.learn(3)
    assert [r.epoch for r in recs] == [0, 1, 2]
    assert [r.frames for r in recs] == [32, 64, 96]
    assert tr.frames_per_epoch == 32
    r = recs[-1]
    assert set(r.terms) >= {"progress_reward", "alive_reward", "heading_reward"}
    assert {"loss_objective", "loss_critic", "kl_approx"} <= set(r.losses)
    assert math.isfinite(r.task_score) and r.wall_s > 0
    assert r.to_dict()["terms"] == r.terms


def test_records_count_the_copy_steps_whose_simulation_diverged():
    tr = _trainer()
    assert [r.unstable for r in tr.learn(2)] == [0, 0]
    tr.task.max_qvel = 1e-6  # any motion counts as a divergence
    recs = tr.learn(1)
    assert 0 < recs[0].unstable <= 32 and recs[0].scalars()["unstable"] == recs[0].unstable


def test_determinism_under_seed():
    a = [r.task_score for r in _trainer(seed=3).learn(3)]
    b = [r.task_score for r in _trainer(seed=3).learn(3)]
    c = [r.task_score for r in _trainer(seed=4).learn(3)]
    assert a == b and a != c


def test_state_dict_round_trip_and_checkpoint(tmp_path):
    tr = _trainer(seed=1)
    tr.learn(2)
    sd = tr.state_dict()
    assert set(sd) >= {"actor", "critic", "obs_norm", "reward_norm", "optim", "epoch", "frames"}
    assert sd["obs_norm"]["count"].item() == 2 * 32
    path = tmp_path / "policy.pt"
    tr.save(path)
    other = _trainer(seed=2)
    other.load(path)
    for part in ("actor", "critic", "obs_norm"):
        got = other.state_dict()[part]
        for k, v in sd[part].items():
            assert torch.equal(got[k], v), (part, k)
    assert other.epoch == 2 and other.frames == 64
    # the loaded weights are the ones acting (the loss module shares them)
    obs = torch.randn(5, tr.task.observation_dim)
    v1 = tr.critic.module(obs)
    v2 = other.critic.module(obs)
    assert torch.allclose(v1, v2)


def test_learning_updates_the_acting_policy():
    tr = _trainer()
    before = {k: v.clone() for k, v in tr.actor.state_dict().items()}
    tr.learn(1)
    after = tr.actor.state_dict()
    assert any(not torch.equal(before[k], after[k]) for k in before)


def test_non_finite_reward_fails_the_run_with_a_reason():
    class Exploding:
        name = "exploding"

        def __call__(self, state):
            x = 1.0 / (state["progress_buf"].float() - 3.0).abs().clamp(max=1.0) * 0.0 + (
                torch.where(state["progress_buf"] >= 3, float("inf"), 0.0)
            )
            return x, {"blow_up": x}

    task = make_task("ant", num_envs=2)
    tr = PPOTrainer(task, Exploding(), TINY)
    with pytest.raises(TrainingFailed, match="exploding") as err:
        tr.learn(3)
    assert err.value.records == [] or len(err.value.records) < 3
    assert tr.failed


def test_sparse_reward_trains_on_task_score():
    tr = _trainer(reward="sparse")
    rec = tr.learn(1)[0]
    assert rec.terms == {"task_score": pytest.approx(rec.task_score)}
    assert rec.reward == pytest.approx(rec.task_score)


@pytest.mark.e2e
def test_ppo_beats_random_policy_on_ant():
    """40 epochs of 1024 frames on Gymnasium's ant under the sparse reward (30-60 s here).

    Measured when written (deterministic evaluation, 200 steps x 32 copies): about 0.0 m/s
    before training and 0.25, 0.31, 0.49 m/s after for seeds 0, 1, 2. Not the human reward or
    the IsaacGym-like ant: after 40 epochs their progress depends on the seed and the thread
    count (human reward, IsaacGym-like ant: 0.04-0.31 m/s over seeds 0-2), which makes a poor
    test of whether PPO learns.
    """
    cfg = PPOConfig(horizon=32, minibatch_size=256)
    task = make_task("ant", num_envs=32, seed=0, model="gymnasium")
    tr = PPOTrainer(task, builtin_reward("sparse", task), cfg, seed=0)
    before = tr.evaluate(200)
    tr.learn(40)
    after = tr.evaluate(200)
    assert after > before + 0.08, (before, after)


class _Huge:
    """A finite float32 reward so large that the critic's squared error overflows."""

    name = "huge"

    def __call__(self, state):
        x = torch.full_like(state["task_score"], 1e37)
        return x, {"huge": x}


def test_a_diverging_update_fails_the_trainer_before_poisoning_it():
    cfg = PPOConfig(horizon=4, normalize_reward=False, actor_hidden=[16], critic_hidden=[16])
    task = make_task("ant", num_envs=4, seed=0)
    tr = PPOTrainer(task, _Huge(), cfg, seed=0)
    with pytest.raises(TrainingFailed, match="diverged in epoch 0.*non-finite.*loss_critic = inf"):
        tr.learn(2)
    assert tr.failed
    # the non-finite loss was caught before any optimiser step: parameters are still finite
    assert all(bool(torch.isfinite(p).all()) for p in tr.actor.parameters())


def _same_records(a, b):
    """Equal records bar the timings (NaN equal to NaN: an epoch where no episode ended)."""

    def strip(recs):
        timing = ("collect_s", "update_s", "wall_s")
        return [json.dumps({k: v for k, v in r.to_dict().items() if k not in timing}) for r in recs]

    return strip(a) == strip(b)


def _equal_states(a, b, where=""):
    assert type(a) is type(b), where
    if isinstance(a, dict):
        assert sorted(a) == sorted(b), where
        for k in a:
            _equal_states(a[k], b[k], f"{where}/{k}")
    elif isinstance(a, torch.Tensor):
        assert torch.equal(a, b), where
    else:
        assert a == b, where


@pytest.mark.parametrize("name", ["ant", "shadow_hand"])
def test_a_trainer_loaded_with_a_resume_state_trains_on_exactly_as_the_original(tmp_path, name):
    """Resumed after epoch 3 of 7 in a fresh trainer (another seed: everything is replaced):
    the same records bar timings and the same final state, bit for bit; episodes end in the
    window, and the rl_games normalisers are on, so their state counts too."""
    cfg = PPOConfig(horizon=8, minibatch_size=32, ppo_epochs=2, actor_hidden=[32],
                    critic_hidden=[32], normalize_value=True, normalize_reward=True)

    def build(seed):
        task = make_task(name, num_envs=4, seed=seed, max_episode_steps=10)
        return PPOTrainer(task, builtin_reward("human", task), cfg, seed=seed)

    a = build(0)
    a.learn(3)
    path = tmp_path / "resume.pt"
    torch.save(a.resume_state(), path)
    snapshot = a.resume_state()
    expected = a.learn(4)
    b = build(5)
    b.load_resume_state(torch.load(path, weights_only=False))
    got = b.learn(4)
    assert [r.epoch for r in got] == [3, 4, 5, 6] and got[-1].frames == 7 * 32
    assert any(r.episode_length == r.episode_length for r in expected)  # episodes ended
    assert _same_records(expected, got)
    _equal_states(a.state_dict(), b.state_dict())
    c = build(6)  # the state in memory is a snapshot: training on did not change it
    c.load_resume_state(snapshot)
    assert _same_records(expected, c.learn(4))


def test_a_resume_state_of_another_task_is_refused():
    a, b = _trainer(name="ant"), _trainer(name="humanoid")
    with pytest.raises(ValueError, match="carried step|HumanoidTask|AntTask"):
        b.load_resume_state(a.resume_state())
