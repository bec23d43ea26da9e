"""The policy: the one sampler against torchrl's ProbabilisticActor, the log-std rule, the
checkpoint layout, and the one loader (the same actions from a trainer state and a policy file)."""

import math
from types import SimpleNamespace

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import IndependentNormal, ProbabilisticActor

from roska.config import PPOConfig
from roska.rl.actor_critic import (
    LOG_PROB_KEY,
    DeterministicPolicy,
    build_actor_critic,
    normal_log_prob,
    policy_from_state,
)
from roska.rl.checkpoint import load_policy, policy_meta, save_policy
from roska.rl.evaluate import evaluate_policy

SMALL = PPOConfig(actor_hidden=[8], critic_hidden=[8], init_log_std=-0.4)


def _torchrl_actor(net):
    """torchrl's Gaussian actor over ``net``: the reference for roska's sampler."""
    return ProbabilisticActor(
        TensorDictModule(net, in_keys=["observation"], out_keys=["loc", "scale"]),
        in_keys=["loc", "scale"], distribution_class=IndependentNormal, return_log_prob=True,
        default_interaction_type=ExplorationType.RANDOM,
    )


def test_normal_log_prob_by_hand():
    # log N(1; 0, 2) = -1/8 - log 2 - log sqrt(2 pi); two dims sum
    x = torch.tensor([[1.0, 0.0]])
    lp = normal_log_prob(x, torch.zeros(1, 2), torch.full((1, 2), 2.0))
    half_log_2pi = 0.5 * torch.log(torch.tensor(2 * torch.pi))
    expected = (-1 / 8 - torch.log(torch.tensor(2.0)) - half_log_2pi) + (
        -torch.log(torch.tensor(2.0)) - half_log_2pi
    )
    torch.testing.assert_close(lp, expected.reshape(1))


def test_the_log_std_is_clamped_to_minus_5_and_2():
    actor, _ = build_actor_critic(3, 3, SMALL)
    with torch.no_grad():
        actor.net.log_std.copy_(torch.tensor([-7.0, 0.5, 3.0]))
    loc, scale = actor.net(torch.zeros(2, 3))
    assert scale.shape == loc.shape == (2, 3)
    torch.testing.assert_close(scale[0], torch.tensor([math.exp(-5.0), math.exp(0.5), math.exp(2.0)]))


@pytest.mark.parametrize("kind", [None, ExplorationType.RANDOM])
def test_the_sampler_draws_what_torchrls_actor_draws(kind):
    actor, _ = build_actor_critic(5, 3, SMALL)
    ref = _torchrl_actor(actor.net)
    obs = torch.randn(7, 5)
    outs = []
    for module in (actor, ref):
        torch.manual_seed(11)
        with set_exploration_type(kind), torch.no_grad():
            outs.append(module(TensorDict(observation=obs, batch_size=[7])))
    mine, theirs = outs
    assert torch.equal(mine["action"], theirs["action"])  # the same draw, bit for bit
    assert torch.equal(mine[LOG_PROB_KEY], theirs[LOG_PROB_KEY])
    torch.manual_seed(11)
    action, log_prob = actor.sample(obs)
    assert torch.equal(action, mine["action"]) and torch.equal(log_prob, mine[LOG_PROB_KEY])


def test_deterministic_exploration_acts_by_the_mean():
    actor, _ = build_actor_critic(5, 3, SMALL)
    ref = _torchrl_actor(actor.net)
    obs = torch.randn(4, 5)
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        mine = actor(TensorDict(observation=obs, batch_size=[4]))
        theirs = ref(TensorDict(observation=obs, batch_size=[4]))
    assert torch.equal(mine["action"], actor.net(obs)[0])
    assert torch.equal(mine["action"], theirs["action"])
    torch.testing.assert_close(mine[LOG_PROB_KEY], theirs[LOG_PROB_KEY])


@pytest.mark.parametrize("shared", [False, True])
def test_the_state_dict_keeps_torchrls_actor_layout(shared):
    """Checkpoints written when the actor was torchrl's ProbabilisticActor load unchanged."""
    cfg = PPOConfig(actor_hidden=[8, 4], critic_hidden=[8, 4], shared_trunk=shared)
    actor, _ = build_actor_critic(5, 3, cfg)
    theirs = _torchrl_actor(actor.net).state_dict()
    assert list(actor.state_dict()) == list(theirs)
    assert list(actor.state_dict())[0] == "module.0.module.log_std"
    fresh, _ = build_actor_critic(5, 3, cfg)
    fresh.load_state_dict(theirs)
    assert all(torch.equal(v, theirs[k]) for k, v in fresh.state_dict().items())


# -- one loader: a trainer state and a policy file act alike ---------------------------------

#: obs [2] -> normalise -> relu(identity) -> 0.1 x0 - 0.25 x1 + 0.1: the mean by hand
TINY = PPOConfig(actor_hidden=[2], critic_hidden=[2], activation="relu")
OBS = torch.tensor([[3.0, 1.0], [21.0, 1.0]])
# statistics loc [1, -2], var [4, 9]: OBS normalises to [1, 1] and [10, 1]


def _hand_state():
    actor, critic = build_actor_critic(2, 1, TINY)
    net = actor.net
    with torch.no_grad():
        net.mlp[0].weight.copy_(torch.eye(2))
        net.mlp[0].bias.zero_()
        net.mlp[2].weight.copy_(torch.tensor([[0.1, -0.25]]))
        net.mlp[2].bias.fill_(0.1)
    obs_norm = {"loc": torch.tensor([1.0, -2.0], dtype=torch.float64),
                "var": torch.tensor([4.0, 9.0], dtype=torch.float64),
                "count": torch.tensor(10.0, dtype=torch.float64)}
    return {"actor": actor.state_dict(), "critic": critic.state_dict(), "obs_norm": obs_norm,
            "value_norm": {}}


def test_a_policy_with_observation_normalisation_acts_alike_from_a_state_and_a_file(tmp_path):
    state = _hand_state()
    # the trainer's normaliser (clip 5): [1, 1] -> 0.1 - 0.25 + 0.1; [10, 1] -> [5, 1] -> 0.35
    default = torch.tensor([[-0.05], [0.35]])
    torch.testing.assert_close(DeterministicPolicy(state, 2, 1, TINY)(OBS), default)
    # a policy file whose normaliser clips at 2: [10, 1] -> [2, 1] -> 0.2 - 0.25 + 0.1
    meta = policy_meta("ant", {}, TINY, 2, 1)
    meta["obs_norm"]["clip"] = 2.0
    save_policy(tmp_path / "actor.pt", state, meta)
    loaded = load_policy(tmp_path / "actor.pt")
    clipped = torch.tensor([[-0.05], [0.05]])
    via_file = loaded.deterministic()(OBS)
    via_state = DeterministicPolicy(loaded.state, 2, 1, TINY, loaded.obs_norm_settings)(OBS)
    torch.testing.assert_close(via_file, clipped)
    assert torch.equal(via_file, via_state)
    # the loaded actor and normaliser (what export reads) agree
    with torch.no_grad():
        loc, _ = loaded.actor.net(loaded.obs_norm.normalize(OBS))
    assert torch.equal(loc.clamp(-1, 1), via_file)
    # a file with the default settings acts as the trainer state does
    save_policy(tmp_path / "default.pt", state, policy_meta("ant", {}, TINY, 2, 1))
    assert torch.equal(load_policy(tmp_path / "default.pt").deterministic()(OBS),
                       DeterministicPolicy(state, 2, 1, TINY)(OBS))


class _RecordingTask:
    """One copy observing OBS[1] for one step; records the action it is given."""

    observation_dim, action_dim, num_envs, episode_fitness = 2, 1, 1, "mean"

    def __init__(self):
        self.actions = []

    def reset(self, seed=None):
        return OBS[1:]

    def step(self, actions, human_reward=True):
        self.actions.append(actions.clone())
        return SimpleNamespace(observation=OBS[1:], step_score=actions[:, 0],
                               terminated=torch.ones(1, dtype=torch.bool),
                               truncated=torch.zeros(1, dtype=torch.bool))


def test_the_held_out_evaluation_takes_the_files_normaliser_settings():
    state = _hand_state()
    task = _RecordingTask()
    ev = evaluate_policy(state, task, TINY, episodes=1, seed=0, obs_norm={"clip": 2.0})
    assert ev.episode_scores == pytest.approx([0.05])
    assert evaluate_policy(state, task, TINY, episodes=1, seed=0).episode_scores == (
        pytest.approx([0.35]))


def test_a_state_that_does_not_fit_is_refused():
    state = _hand_state()
    with pytest.raises(RuntimeError):
        policy_from_state(state, 3, 1, TINY)
    with pytest.raises(TypeError):
        policy_from_state(state, 2, 1, TINY, obs_norm={"nope": 1.0})
