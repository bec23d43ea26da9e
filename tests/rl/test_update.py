"""The update's loss equals torchrl's ClipPPOLoss, term by term and in its gradients, plus
rl_games' bounds loss (torchrl has none: checked by hand)."""

import dataclasses
import math

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.envs.utils import ExplorationType
from torchrl.modules import IndependentNormal, ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.actor_critic import GaussianPolicyNet, actor_critic_parameters, normal_log_prob
from roska.rl.trainer import LOSS_TERMS, PPOTrainer
from roska.rl.update import (
    ActorCriticForward,
    UpdateBatch,
    bounds_loss,
    clip_ppo_loss,
    native_bfloat16,
)

SETTINGS = {
    "separate": dict(),
    "rl_games": dict(shared_trunk=True, clip_value=True, bounds_loss_coef=1e-2, normalize_value=True),
    "entropy": dict(entropy_coeff=0.01, clip_value=True),
}
COMPARED = (*LOSS_TERMS, "kl_approx", "clip_fraction", "value_clip_fraction")


def torchrl_loss(net: nn.Module, critic: ValueOperator, cfg: PPOConfig) -> ClipPPOLoss:
    """torchrl's ClipPPOLoss over the same networks, configured as clip_ppo_loss reads ``cfg``:
    the reference (l2 critic loss, advantages standardised per minibatch, value clipping at
    ``clip_epsilon`` with ``clip_value``)."""
    actor = ProbabilisticActor(
        TensorDictModule(net, in_keys=["observation"], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"], distribution_class=IndependentNormal, return_log_prob=True,
        default_interaction_type=ExplorationType.RANDOM,
    )
    return ClipPPOLoss(
        actor, critic, clip_epsilon=cfg.clip_epsilon, clip_value=cfg.clip_value,
        entropy_bonus=cfg.entropy_coeff > 0,
        entropy_coeff=cfg.entropy_coeff if cfg.entropy_coeff > 0 else None,
        critic_coeff=cfg.critic_coeff, loss_critic_type="l2", normalize_advantage=True,
    )


def _reference(net: nn.Module, critic: ValueOperator, td: TensorDict, cfg: PPOConfig) -> dict:
    """torchrl's terms on ``td``, plus (where enabled) the bounds loss of the policy's mean on
    ``td``'s observations (a second pass: a graph of its own)."""
    ref = {k: v.reshape(()) for k, v in torchrl_loss(net, critic, cfg)(td).items()}
    if cfg.bounds_loss_coef > 0:
        ref["loss_bounds"] = cfg.bounds_loss_coef * bounds_loss(net(td["observation"])[0])
    return ref


def _assert_equal_with_gradients(out: dict, ref: dict, params: list) -> None:
    keys = [k for k in COMPARED if k in ref]
    assert sorted(k for k in out if k in COMPARED) == sorted(keys)
    for k in keys:
        torch.testing.assert_close(out[k], ref[k], rtol=1e-5, atol=1e-6, msg=k)
    total = sum(out[k] for k in LOSS_TERMS if k in out)
    total_ref = sum(ref[k] for k in LOSS_TERMS if k in ref)
    grads = torch.autograd.grad(total, params)
    grads_ref = torch.autograd.grad(total_ref, params)
    for g, g_ref in zip(grads, grads_ref, strict=True):
        torch.testing.assert_close(g, g_ref, rtol=1e-4, atol=1e-6)


def _trainer(**kw) -> PPOTrainer:
    cfg = PPOConfig(horizon=8, actor_hidden=[32, 16], critic_hidden=[32, 16], **kw)
    task = make_task("ant", num_envs=8, seed=0)
    return PPOTrainer(task, builtin_reward("human", task), cfg, seed=3)


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_loss_and_gradients_equal_clip_ppo_loss_on_training_data(name):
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
    batch = UpdateBatch.from_data(data).permuted(idx)
    loc, scale, value = tr.forward(batch.observation)
    out = clip_ppo_loss(loc, scale, value, batch, tr.cfg)
    ref = _reference(tr.actor.net, tr.critic, flat[idx], tr.cfg)
    assert float(ref["clip_fraction"]) > 0  # the clipped branch is exercised
    _assert_equal_with_gradients(out, ref, tr._params)
    tr.close()


# -- a hand-built batch: loc = obs (identity mean), V(s) = obs[:, 0] --------------------------

OBS = torch.tensor([[0.0, 0.5], [1.0, -2.0], [1.5, 0.0], [-1.3, 0.2]])
ACTION = torch.tensor([[0.2, 0.1], [0.9, -1.5], [1.0, 0.3], [-1.0, 0.0]])
#: log pi - log pi_old per row: rows 0 and 1 fall outside [log 0.8, log 1.2], rows 2 and 3 do not
LOG_RATIO = torch.tensor([-0.5, 0.3, -0.05, 0.0])
ADVANTAGE = torch.tensor([[1.0], [-1.0], [0.5], [2.0]])
OLD_VALUE = torch.tensor([[0.5], [0.5], [1.0], [-1.0]])
TARGET = torch.tensor([[1.0], [0.0], [3.0], [-2.0]])
LOG_STD = torch.tensor([-0.5, 0.3])


def _hand_networks():
    mean = nn.Linear(2, 2)
    value = nn.Linear(2, 1)
    with torch.no_grad():
        mean.weight.copy_(torch.eye(2))
        mean.bias.zero_()
        value.weight.copy_(torch.tensor([[1.0, 0.0]]))
        value.bias.zero_()
    net = GaussianPolicyNet(mean, 2, 0.0)
    with torch.no_grad():
        net.log_std.copy_(LOG_STD)
    return net, ValueOperator(value, in_keys=["observation"])


def _hand_batch(net):
    with torch.no_grad():
        loc, scale = net(OBS)
        old_log_prob = normal_log_prob(ACTION, loc, scale) - LOG_RATIO
    return UpdateBatch(observation=OBS, action=ACTION, log_prob=old_log_prob,
                       advantage=ADVANTAGE, value_target=TARGET, state_value=OLD_VALUE)


HAND_SETTINGS = {
    "plain": PPOConfig(),
    "value_clip": PPOConfig(clip_value=True, critic_coeff=2.0),
    "entropy": PPOConfig(entropy_coeff=0.05),
    "bounds": PPOConfig(bounds_loss_coef=0.5, clip_epsilon=0.1),
    "all": PPOConfig(clip_value=True, entropy_coeff=0.01, bounds_loss_coef=1e-2, critic_coeff=0.5),
}


@pytest.mark.parametrize("name", sorted(HAND_SETTINGS))
def test_loss_and_gradients_equal_clip_ppo_loss_on_a_hand_batch(name):
    cfg = HAND_SETTINGS[name]
    net, critic = _hand_networks()
    batch = _hand_batch(net)
    loc, scale = net(OBS)
    out = clip_ppo_loss(loc, scale, critic.module(OBS), batch, cfg)
    td = TensorDict(observation=OBS, action=ACTION, action_log_prob=batch.log_prob,
                    advantage=ADVANTAGE, state_value=OLD_VALUE, value_target=TARGET,
                    batch_size=[4])
    ref = _reference(net, critic, td, cfg)
    _assert_equal_with_gradients(out, ref, [*net.parameters(), *critic.parameters()])
    # the hand values: the ratios of rows 0 and 1 are clipped (at eps = 0.2 and 0.1 alike)
    assert out["clip_fraction"].item() == 0.5
    assert out["kl_approx"].item() == pytest.approx(-float(LOG_RATIO.mean()))
    if cfg.bounds_loss_coef:
        # |loc| beyond 1.1: 2.0 (0.9^2), 1.5 (0.4^2), 1.3 (0.2^2), over 4 rows
        assert out["loss_bounds"].item() == pytest.approx(cfg.bounds_loss_coef * 1.01 / 4)
    if cfg.entropy_coeff:
        h = 2 * (0.5 + 0.5 * math.log(2 * math.pi)) + float(LOG_STD.sum())
        assert out["loss_entropy"].item() == pytest.approx(-cfg.entropy_coeff * h)


def test_the_optimiser_gets_the_parameters_in_clip_ppo_losss_order():
    """Adam's and the gradient clip's order (it decides the float sums): as ClipPPOLoss
    listed them when it held the networks, actor first, a shared trunk once."""
    for shared in (False, True):
        tr = _trainer(shared_trunk=shared)
        ref = list(torchrl_loss(tr.actor.net, tr.critic, tr.cfg).parameters())
        mine = actor_critic_parameters(tr.actor, tr.critic)
        assert [id(p) for p in mine] == [id(p) for p in ref]
        assert [id(p) for p in tr._params] == [id(p) for p in ref]
        tr.close()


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


def test_fields_are_the_dataclass_fields_in_order_and_not_copies():
    n = 4
    b = UpdateBatch(*(torch.full((n, 1), float(i)) for i in range(6)))
    names = [f.name for f in dataclasses.fields(UpdateBatch)]
    assert len(b.fields()) == len(names)
    assert all(x is getattr(b, k) for x, k in zip(b.fields(), names, strict=True))  # in order
    mb = next(b.minibatches(2))
    assert mb.observation.data_ptr() == b.observation.data_ptr()  # views, no copies


# -- ppo.update_precision=bfloat16 -------------------------------------------------------------


def _flat_grad(total: torch.Tensor, params: list) -> torch.Tensor:
    return torch.cat([g.reshape(-1) for g in torch.autograd.grad(total, params)])


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_bfloat16_terms_and_gradient_are_float32s_within_the_stated_tolerance(name):
    """The stated tolerance of the bfloat16 update: on the same minibatch of training data,
    every loss term within 2 % (relative, or 1e-3 absolute) of float32's and the gradient's
    cosine with float32's above 0.999 and its norm within 2 % (measured: cosine 0.99998,
    norm 0.996-1.0004, the mean 4e-4 off); the products really run in
    bfloat16 (the mean differs from float32's, by at most a bfloat16 rounding's worth)."""
    tr = _trainer(**SETTINGS[name])
    tr.learn(1)
    data = tr.collect()
    tr.prepare(data)
    batch = UpdateBatch.from_data(data).permuted(torch.randperm(data.numel())[:64])
    half = ActorCriticForward(tr.actor.net, tr.critic.module, "bfloat16")
    (loc32, scale32, value32), (loc16, scale16, value16) = (
        f(batch.observation) for f in (tr.forward, half)
    )
    assert loc16.dtype == value16.dtype == scale16.dtype == torch.float32
    assert 0 < float((loc16 - loc32).detach().abs().max()) < 0.05
    out32 = clip_ppo_loss(loc32, scale32, value32, batch, tr.cfg)
    out16 = clip_ppo_loss(loc16, scale16, value16, batch, tr.cfg)
    for k in LOSS_TERMS:
        if k in out32:
            torch.testing.assert_close(out16[k], out32[k], rtol=2e-2, atol=1e-3, msg=k)
    g32 = _flat_grad(sum(out32[k] for k in LOSS_TERMS if k in out32), tr._params)
    g16 = _flat_grad(sum(out16[k] for k in LOSS_TERMS if k in out16), tr._params)
    assert float(torch.nn.functional.cosine_similarity(g16, g32, dim=0)) > 0.999
    assert abs(float(g16.norm() / g32.norm()) - 1) < 0.02
    tr.close()


def test_a_bfloat16_update_is_deterministic_and_not_float32s():
    def trained(precision):
        tr = _trainer(update_precision=precision, **SETTINGS["rl_games"])
        tr.learn(2)
        state = {k: v.clone() for k, v in tr.actor.state_dict().items()}
        tr.close()
        return state

    a, b, c = trained("bfloat16"), trained("bfloat16"), trained("float32")
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], c[k]) for k in a)
    assert all(v.dtype == torch.float32 for v in a.values())


def test_native_bfloat16_reads_the_cpu_flags(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nflags\t\t: fpu sse2 avx2 avx512f avx512_bf16\n")
    assert native_bfloat16(info) is True
    info.write_text("processor\t: 0\nflags\t\t: fpu sse2 avx2 fma\n")
    assert native_bfloat16(info) is False
    info.write_text("processor\t: 0\n")
    assert native_bfloat16(info) is None
    assert native_bfloat16(tmp_path / "absent") is None


def test_an_unknown_precision_is_refused():
    tr = _trainer()
    with pytest.raises(ValueError, match="precision must be one of"):
        ActorCriticForward(tr.actor.net, tr.critic.module, "float16")
    tr.close()
