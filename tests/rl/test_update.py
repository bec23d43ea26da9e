"""The fast update's loss equals torchrl's ClipPPOLoss, term by term and in its gradients."""

import pytest
import torch

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import LOSS_TERMS, PPOTrainer
from roska.rl.update import UpdateBatch, clip_ppo_loss, normal_log_prob

SETTINGS = {
    "separate": dict(),
    "rl_games": dict(shared_trunk=True, clip_value=True, bounds_loss_coef=1e-2, normalize_value=True),
    "entropy": dict(entropy_coeff=0.01, clip_value=True),
}


def _trainer(**kw) -> PPOTrainer:
    cfg = PPOConfig(horizon=8, actor_hidden=[32, 16], critic_hidden=[32, 16], **kw)
    task = make_task("ant", num_envs=8, seed=0)
    return PPOTrainer(task, builtin_reward("human", task), cfg, seed=3)


def _grads(tr: PPOTrainer, loss: torch.Tensor) -> list[torch.Tensor]:
    params = list(tr.loss.parameters())
    return list(torch.autograd.grad(loss, params, allow_unused=False))


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_loss_and_gradients_equal_clip_ppo_loss(name):
    tr = _trainer(**SETTINGS[name])
    tr.learn(1)  # move the policy away from its init: ratios differ from 1, some clip
    data = tr.collect()
    tr.prepare(data)
    # perturb the policy so that ratios spread and clipping happens
    with torch.no_grad():
        for p in tr.actor.parameters():
            p.add_(0.3 * torch.randn_like(p))
    flat = data.reshape(-1)
    idx = torch.randperm(flat.shape[0], generator=torch.Generator().manual_seed(0))[:48]
    ref = tr.loss(flat[idx])
    batch = UpdateBatch.from_data(data).permuted(idx)
    loc, scale, value = tr.forward(batch.observation)
    out = clip_ppo_loss(loc, scale, value, batch, **tr._loss_kwargs)
    keys = [k for k in (*LOSS_TERMS, "kl_approx", "clip_fraction", "value_clip_fraction") if k in ref.keys()]
    assert sorted(k for k in out if k in keys) == sorted(keys)
    assert float(ref["clip_fraction"]) > 0  # the clipped branch is exercised
    for k in keys:
        torch.testing.assert_close(out[k], ref[k].reshape(()), rtol=1e-5, atol=1e-6, msg=k)
    total_ref = sum(ref[k] for k in LOSS_TERMS if k in ref.keys())
    total = sum(out[k] for k in LOSS_TERMS if k in out)
    for g, g_ref in zip(_grads(tr, total), _grads(tr, total_ref), strict=True):
        torch.testing.assert_close(g, g_ref, rtol=1e-4, atol=1e-6)


def test_shared_trunk_runs_once():
    tr = _trainer(shared_trunk=True)
    assert tr.forward.shared
    calls = []
    trunk = tr.forward.trunk
    handle = trunk.register_forward_hook(lambda *a: calls.append(1))
    tr.forward(torch.zeros(5, tr.task.observation_dim))
    handle.remove()
    assert calls == [1]
    assert not _trainer().forward.shared


def test_normal_log_prob_by_hand():
    # log N(1; 0, 2) = -1/8 - log 2 - log sqrt(2 pi); two dims sum
    x = torch.tensor([[1.0, 0.0]])
    lp = normal_log_prob(x, torch.zeros(1, 2), torch.full((1, 2), 2.0))
    half_log_2pi = 0.5 * torch.log(torch.tensor(2 * torch.pi))
    expected = (-1 / 8 - torch.log(torch.tensor(2.0)) - half_log_2pi) + (
        -torch.log(torch.tensor(2.0)) - half_log_2pi
    )
    torch.testing.assert_close(lp, expected.reshape(1))


def test_minibatches_cover_a_permutation_once():
    n = 10
    b = UpdateBatch(
        observation=torch.arange(n).float().unsqueeze(-1), action=torch.zeros(n, 1),
        log_prob=torch.arange(n).float(), advantage=torch.zeros(n, 1),
        value_target=torch.zeros(n, 1), state_value=torch.zeros(n, 1),
    )
    perm = torch.tensor([3, 1, 4, 0, 9, 2, 6, 5, 8, 7])
    mbs = list(b.permuted(perm).minibatches(4))
    assert len(mbs) == 2  # the last partial minibatch (2 rows) is dropped, as before
    assert mbs[0].log_prob.tolist() == [3, 1, 4, 0] and mbs[1].log_prob.tolist() == [9, 2, 6, 5]
