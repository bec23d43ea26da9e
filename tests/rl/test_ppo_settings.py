"""Per-task PPO settings after rl_games: Hydra selection, the rl_games loss terms by hand,
value normalisation, the shared trunk (state round trips, fusion, evaluation), a learning smoke."""

import math
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from tensordict import TensorDict

from roska.config import PPOConfig, register_configs, to_dataclass
from roska.envs import make_task
from roska.evolution.policy import fresh_init_state, fused_start
from roska.reward.builtin import builtin_reward
from roska.rl.actor_critic import DeterministicPolicy, build_actor_critic, normal_log_prob
from roska.rl.trainer import PPOTrainer, normalize_values
from roska.rl.transforms import ValueNormalizer
from roska.rl.update import UpdateBatch, bounds_loss, clip_ppo_loss

CONF = Path(__file__).resolve().parents[2] / "conf"
TASKS = ("ant", "humanoid", "shadow_hand", "shadow_hand_upside_down", "allegro_hand",
         "franka_cabinet")
SMALL_SHARED = PPOConfig(
    horizon=8, num_minibatches=2, ppo_epochs=2, actor_hidden=[32, 16], critic_hidden=[32, 16],
    shared_trunk=True, clip_value=True, bounds_loss_coef=1e-4, normalize_value=True,
    reward_scale=0.01,
)


def _compose(*overrides):
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return to_dataclass(compose(config_name="config", overrides=list(overrides)))


def _trainer(cfg=SMALL_SHARED, seed=0, n=4, name="ant"):
    task = make_task(name, num_envs=n, seed=seed, nthread=1)
    return PPOTrainer(task, builtin_reward("human", task), cfg, seed=seed)


# -- Hydra: every task selects its own PPO config --------------------------------------------

# rl_games (IsaacGymEnvs cfg/train/<Task>PPO.yaml): units, batch / minibatch_size, mini_epochs,
# learning_rate, kl_threshold, critic_coef / 2, grad clipping
RL_GAMES = {
    "ant": ([256, 128, 64], 2, 4, 3e-4, 0.008, 1.0, math.inf),
    "humanoid": ([400, 200, 100], 4, 5, 5e-4, 0.008, 2.0, 1.0),
    "shadow_hand": ([512, 512, 256, 128], 4, 5, 5e-4, 0.016, 2.0, 1.0),
    "shadow_hand_upside_down": ([512, 512, 256, 128], 4, 5, 5e-4, 0.016, 2.0, 1.0),
    "allegro_hand": ([512, 256, 128], 4, 5, 5e-4, 0.016, 2.0, 1.0),
    "franka_cabinet": ([256, 128, 64], 8, 8, 5e-4, 0.008, 2.0, 1.0),
}


@pytest.mark.parametrize("task", TASKS)
def test_every_task_selects_its_own_ppo_config(task):
    ppo = _compose(f"task={task}").ppo
    units, minibatches, epochs, lr, kl, critic, grad = RL_GAMES[task]
    assert (ppo.actor_hidden, ppo.critic_hidden) == (units, units)
    assert (ppo.num_minibatches, ppo.ppo_epochs, ppo.lr, ppo.kl_threshold) == (
        minibatches, epochs, lr, kl)
    assert (ppo.critic_coeff, ppo.max_grad_norm) == (critic, grad)
    assert ppo.shared_trunk and ppo.clip_value and ppo.normalize_value
    assert (ppo.bounds_loss_coef, ppo.reward_scale, ppo.normalize_reward) == (1e-4, 0.01, True)
    assert (ppo.gamma, ppo.lmbda, ppo.clip_epsilon, ppo.entropy_coeff) == (0.99, 0.95, 0.2, 0.0)
    assert ppo.horizon == 32  # roska's CPU epoch: num_envs x 32 frames for every task


def test_the_command_line_still_chooses():
    assert _compose("task=shadow_hand", "ppo=default").ppo == PPOConfig()  # today's settings
    assert _compose("ppo=default", "task=shadow_hand").ppo == PPOConfig()
    franka = _compose("task=franka_cabinet", "ppo.lr=1e-3", "ppo.shared_trunk=false").ppo
    assert franka.lr == 1e-3 and not franka.shared_trunk and franka.num_minibatches == 8
    assert _compose("task=humanoid", "ppo=ant").ppo == _compose("task=ant").ppo


def test_a_task_of_ones_own_gets_default_ppo_or_names_one(tmp_path):
    (tmp_path / "task").mkdir()
    (tmp_path / "task" / "my_ant.yaml").write_text("name: ant\n")
    (tmp_path / "task" / "my_hand.yaml").write_text(
        "defaults:\n  - override /ppo@_global_.ppo: shadow_hand\n\nname: shadow_hand\n")
    path = f"hydra.searchpath=[file://{tmp_path}]"
    assert _compose(path, "task=my_ant").ppo == PPOConfig()
    assert _compose(path, "task=my_hand").ppo == _compose("task=shadow_hand").ppo


def test_every_task_file_has_a_ppo_file():
    tasks = sorted(p.stem for p in (CONF / "task").glob("*.yaml"))
    assert tasks == sorted(TASKS)
    assert all((CONF / "ppo" / f"{t}.yaml").exists() for t in tasks)


def test_shared_trunk_needs_one_hidden_spec():
    with pytest.raises(ValueError, match="ppo.critic_hidden"):
        PPOConfig(shared_trunk=True, critic_hidden=[64]).validate()
    with pytest.raises(ValueError, match="ppo.reward_scale"):
        PPOConfig(reward_scale=0.0).validate()


# -- the loss terms against hand values ------------------------------------------------------


def _hand_loss(cfg, obs, old_value, target):
    """The trainer's loss on a hand batch: loc = obs [B, 2], scale = 1, V(s) = obs[:, 0]."""
    b = obs.shape[0]
    action = torch.zeros(b, 2)
    scale = torch.ones_like(obs)
    batch = UpdateBatch(
        observation=obs, action=action, log_prob=normal_log_prob(action, obs, scale),
        advantage=torch.tensor([[1.0], [-1.0], [0.5]])[:b],
        value_target=target.view(b, 1), state_value=old_value.view(b, 1),
    )
    return clip_ppo_loss(obs, scale, obs[:, :1], batch, cfg)


OBS = torch.tensor([[0.0, 0.5], [1.0, -2.0], [1.5, 0.0]])  # V = [0, 1, 1.5]
OLD = torch.tensor([0.5, 0.5, 1.0])
TARGET = torch.tensor([1.0, 0.0, 3.0])


def test_value_clipping_by_hand():
    cfg = PPOConfig(clip_value=True, critic_coeff=2.0, clip_epsilon=0.2)
    # v - old = [-0.5, 0.5, 0.5] -> clipped predictions [0.3, 0.7, 1.2]
    # errors^2: unclipped [1, 1, 2.25], clipped [0.49, 0.49, 3.24]: the larger, [1, 1, 3.24]
    out = _hand_loss(cfg, OBS, OLD, TARGET)
    assert out["loss_critic"].item() == pytest.approx(2.0 * (1 + 1 + 3.24) / 3)
    assert out["value_clip_fraction"].item() == pytest.approx(1.0)
    plain = _hand_loss(PPOConfig(critic_coeff=2.0), OBS, OLD, TARGET)
    assert plain["loss_critic"].item() == pytest.approx(2.0 * (1 + 1 + 2.25) / 3)
    assert "value_clip_fraction" not in plain and "loss_bounds" not in plain


def test_bounds_loss_by_hand():
    # |loc| beyond 1.1: sample 1 (2.0 -> 0.9^2 = 0.81), sample 2 (1.5 -> 0.4^2 = 0.16)
    assert bounds_loss(OBS).item() == pytest.approx((0.0 + 0.81 + 0.16) / 3)
    assert bounds_loss(-OBS).item() == pytest.approx((0.0 + 0.81 + 0.16) / 3)
    out = _hand_loss(PPOConfig(bounds_loss_coef=0.5), OBS, OLD, TARGET)
    assert out["loss_bounds"].item() == pytest.approx(0.5 * 0.97 / 3)


def test_value_normalisation_and_clipped_critic_loss_by_hand():
    """Old values [1, 3] and targets [5, 7]: the statistics take in all four (mean 4, var 5)."""
    data = TensorDict(state_value=torch.tensor([[1.0], [3.0]]),
                      value_target=torch.tensor([[5.0], [7.0]]), batch_size=[2])
    norm = ValueNormalizer()
    normalize_values(data, norm)
    assert (norm.mean.item(), norm.var.item(), norm.count.item()) == (4.0, 5.0, 4.0)
    s = math.sqrt(5.0 + 1e-5)
    assert data["state_value"].view(-1).tolist() == pytest.approx([-3 / s, -1 / s])
    assert data["value_target"].view(-1).tolist() == pytest.approx([1 / s, 3 / s])
    # the critic predicts normalised values, V = [0, 1]; clipped to old + 0.2 both times:
    # (-3/s + 0.2 - 1/s)^2 = (-1/s + 0.2 - 3/s)^2 = (0.2 - 4/s)^2, larger than the unclipped
    cfg = PPOConfig(clip_value=True, critic_coeff=1.0)
    out = _hand_loss(cfg, OBS[:2], data["state_value"], data["value_target"])
    assert out["loss_critic"].item() == pytest.approx((0.2 - 4 / s) ** 2, rel=1e-5)


def test_value_normalizer_clips_and_inverts():
    norm = ValueNormalizer()
    norm.update(torch.tensor([[2.0], [4.0]]))
    norm.update(torch.tensor([[6.0]]))
    assert norm.mean.item() == pytest.approx(4.0) and norm.var.item() == pytest.approx(8 / 3)
    x = torch.tensor([[1.0], [4.0], [7.0]])
    assert torch.allclose(norm.denormalize(norm.normalize(x)), x, atol=1e-6)
    assert norm.normalize(torch.tensor([[1e6]])).item() == 5.0
    assert norm.denormalize(torch.tensor([[1e6]])).item() == pytest.approx(4 + 5 * norm.scale())


def test_prepare_feeds_gae_denormalised_values_and_normalises_them():
    tr = _trainer(PPOConfig(horizon=8, actor_hidden=[16], critic_hidden=[16],
                            normalize_value=True))
    tr.learn(1)  # statistics away from (0, 1)
    data = tr.collect()
    before = ValueNormalizer()
    before.load_state_dict(tr.value_norm.state_dict())
    with torch.no_grad():
        raw = before.denormalize(tr.critic.module(data["observation"]))
    tr.prepare(data)
    target = data["advantage"] + raw  # GAE: value_target = advantage + V(s), in return units
    both = torch.cat([raw.reshape(-1), target.reshape(-1)]).double()
    before.update(both.view(-1, 1).float())
    assert torch.allclose(tr.value_norm.mean, before.mean)
    assert torch.allclose(tr.value_norm.var, before.var)
    assert torch.allclose(data["state_value"], tr.value_norm.normalize(raw), atol=1e-5)
    assert torch.allclose(data["value_target"], tr.value_norm.normalize(target), atol=1e-5)
    tr.close()


def test_reward_scale_and_the_return_normaliser():
    """rl_games' scale alone scales the rewards; roska's return normaliser then cancels it."""
    rewards = {}
    for scale, normed in ((1.0, False), (0.01, False), (1.0, True), (0.01, True)):
        cfg = PPOConfig(horizon=8, actor_hidden=[16], critic_hidden=[16], reward_scale=scale,
                        normalize_reward=normed)
        tr = _trainer(cfg)
        data = tr.collect()
        tr.prepare(data)
        rewards[scale, normed] = data["next", "reward"]
        tr.close()
    assert torch.allclose(rewards[0.01, False], 0.01 * rewards[1.0, False])
    assert torch.allclose(rewards[0.01, True], rewards[1.0, True], rtol=1e-4)


# -- the shared trunk ------------------------------------------------------------------------


def test_shared_trunk_has_the_separate_heads_shapes_and_one_trunk():
    td = TensorDict(observation=torch.randn(5, 60), batch_size=[5])
    separate = build_actor_critic(60, 8, PPOConfig(actor_hidden=[32, 16], critic_hidden=[32, 16]))
    shared = build_actor_critic(60, 8, SMALL_SHARED)
    shapes = []
    for actor, critic in (separate, shared):
        out = critic(actor(td.clone()))
        shapes.append({k: tuple(out[k].shape) for k in
                       ("action", "action_log_prob", "state_value")})
        assert tuple(actor.net(td["observation"])[1].shape) == (5, 8)  # the scale
    assert shapes[0] == shapes[1] == {"action": (5, 8), "action_log_prob": (5,),
                                      "state_value": (5, 1)}
    actor, critic = shared
    trunk = actor.net.mlp[0]
    assert critic.module[0] is trunk
    unique = {id(p): p for p in [*actor.parameters(), *critic.parameters()]}
    # trunk 60-32-16, mean head 16-8, log_std 8, value head 16-1
    assert sum(p.numel() for p in unique.values()) == (
        60 * 32 + 32 + 32 * 16 + 16 + 16 * 8 + 8 + 8 + 16 + 1)


def test_shared_trunk_state_round_trip_and_checks(tmp_path):
    tr = _trainer(seed=1)
    tr.learn(2)
    sd = tr.state_dict()
    assert sd["value_norm"]["count"].item() == 2 * 2 * 32  # old values and targets, 2 epochs
    tr.save(tmp_path / "policy.pt")
    other = _trainer(seed=2)
    other.load(tmp_path / "policy.pt")
    for part in ("actor", "critic", "obs_norm", "reward_norm", "value_norm"):
        got = other.state_dict()[part]
        assert all(torch.equal(got[k], v) for k, v in sd[part].items()), part
    obs = torch.randn(5, tr.task.observation_dim)
    assert torch.allclose(tr.critic.module(obs), other.critic.module(obs))
    assert other.critic.module[0] is other.actor.net.mlp[0]  # still one trunk
    other.learn(1)
    bad = {**sd, "critic": {k: v + 1.0 if k.startswith("module.0.") else v
                            for k, v in sd["critic"].items()}}
    with pytest.raises(ValueError, match="shared trunk"):
        other.load_state_dict(bad)
    plain = _trainer(PPOConfig(horizon=8, actor_hidden=[32, 16], critic_hidden=[32, 16],
                               shared_trunk=True))
    with pytest.raises(ValueError, match="normalize_value"):
        plain.load_state_dict(sd)
    for t in (tr, other, plain):
        t.close()


def test_fusion_keeps_the_trunk_shared_and_the_value_statistics():
    tr = _trainer()
    tr.learn(1)
    best = tr.state_dict()
    tr.close()
    init = fresh_init_state(60, 8, SMALL_SHARED, seed=7)
    fused = fused_start(best, init, 0.5)
    assert fused["value_norm"].keys() == best["value_norm"].keys()
    assert all(torch.equal(fused["value_norm"][k], v) for k, v in best["value_norm"].items())
    start = _trainer()
    start.load_state_dict(fused)  # the fused actor and critic still agree on the trunk
    trunk = start.critic.module[0][0].weight
    key = "module.0.0.weight"  # the critic's trunk (module.0), first layer
    assert torch.equal(trunk, 0.5 * best["critic"][key] + 0.5 * init["critic"][key])
    assert torch.equal(start.actor.net.mlp[0][0].weight, trunk)
    assert torch.equal(start.value_norm.count, best["value_norm"]["count"])
    start.learn(1)
    start.close()


def test_deterministic_policy_reads_a_shared_trunk_checkpoint():
    tr = _trainer()
    tr.learn(1)
    policy = DeterministicPolicy(tr.state_dict(), 60, 8, SMALL_SHARED)
    obs = torch.randn(6, 60)
    with torch.no_grad():
        loc, _ = tr.actor.net(policy.norm.normalize(obs))
    assert torch.allclose(policy(obs), loc.clamp(-1, 1))
    tr.close()


# -- learning smoke with an Isaac config -----------------------------------------------------


def test_ant_rl_games_config_trains():
    cfg = _compose("task=ant").ppo
    tr = _trainer(cfg, n=8)
    assert tr.frames_per_epoch == 8 * 32 and tr.minibatch_size(tr.frames_per_epoch) == 128
    recs = tr.learn(4)
    for r in recs:
        assert math.isfinite(r.task_score)
        assert {"loss_objective", "loss_critic", "loss_bounds", "value_clip_fraction",
                "kl_approx"} <= set(r.losses)
        assert all(math.isfinite(v) for v in r.losses.values())
    assert tr.value_norm.count.item() == 4 * 2 * 8 * 32
    assert len({r.lr for r in recs}) > 1  # the adaptive schedule moved
    tr.close()
