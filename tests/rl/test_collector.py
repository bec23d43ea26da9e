"""RolloutCollector: torchrl's Collector's data, entry for entry and bit for bit."""

import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs import StepCounter, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from roska.config import PPOConfig
from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.actor_critic import build_actor_critic
from roska.rl.collector import RolloutCollector
from roska.rl.env import TaskEnv, make_env

CFG = PPOConfig(horizon=8, actor_hidden=[16], critic_hidden=[16])


def _stack(name, n, steps, seed, obs_norm=True):
    # short episodes and a wide initial policy: truncations and falls inside a few epochs
    task = make_task(name, num_envs=n, seed=seed, max_episode_steps=steps)
    task.seed(seed)
    return make_env(task, builtin_reward("human", task), obs_norm=obs_norm)


def _flat(td):
    return {k: v for k, v in td.items(True, True)}


def _assert_same(a, b, what):
    fa, fb = _flat(a), _flat(b)
    assert set(fa) == set(fb), f"{what}: keys {set(fa) ^ set(fb)}"
    for k in fa:
        assert fa[k].dtype == fb[k].dtype and fa[k].shape == fb[k].shape, (what, k)
        assert torch.equal(fa[k], fb[k]), f"{what}: {k} differs"


@pytest.mark.parametrize(
    ("name", "n", "steps", "obs_norm"),
    [("ant", 6, 11, True), ("ant", 3, 5, False), ("franka_cabinet", 4, 7, True)],
)
def test_the_same_epochs_as_torchrls_collector_bit_for_bit(name, n, steps, obs_norm):
    torch.manual_seed(0)
    actor, _ = build_actor_critic(
        make_task(name, num_envs=1).observation_dim, make_task(name, num_envs=1).action_dim, CFG
    )
    with torch.no_grad():
        actor.net.log_std.fill_(0.5)  # wide actions: the ant falls too, not only truncations
    ref_env, env = _stack(name, n, steps, 3, obs_norm), _stack(name, n, steps, 3, obs_norm)
    ref = Collector(
        ref_env, actor, frames_per_batch=n * CFG.horizon, total_frames=-1, use_buffers=False,
        auto_register_policy_transforms=False,
    )  # fmt: skip
    lean = RolloutCollector(env, actor, CFG.horizon)
    epochs = 4
    torch.manual_seed(7)
    with set_exploration_type(ExplorationType.RANDOM):
        want = [ref.rollout() for _ in range(epochs)]
    torch.manual_seed(7)
    got = [lean.rollout() for _ in range(epochs)]
    done = torch.stack([d.get(("next", "done")) for d in want])
    assert done.sum() >= n, "the comparison should cross several resets"
    for i, (w, g) in enumerate(zip(want, got, strict=True)):
        _assert_same(w, g, f"epoch {i}")
    carrier = lean.state_dict()
    _assert_same(
        ref._carrier, type(ref._carrier)(carrier["carrier"], batch_size=[n]), "carrier"
    )
    assert int(ref._traj_pool.state_dict()["traj_id"]) == int(carrier["traj_pool"]["traj_id"])
    if obs_norm:
        for k, v in ref_env.transform[2].state_dict().items():
            assert torch.equal(v, env.transform[2].state_dict()[k]), k
    ref.shutdown()


def test_a_state_carries_the_episodes_on_exactly():
    torch.manual_seed(0)
    actor, _ = build_actor_critic(60, 8, CFG)
    env = _stack("ant", 4, 9, 1)
    lean = RolloutCollector(env, actor, 8)
    lean.rollout()
    state, task_state = lean.state_dict(), env.base_env.task.state_dict()
    norm = {k: v.clone() for k, v in env.transform[2].state_dict().items()}
    rng = torch.get_rng_state()
    want = lean.rollout()
    fresh_env = _stack("ant", 4, 9, 5)
    fresh = RolloutCollector(fresh_env, actor, 8)
    fresh_env.base_env.task.load_state_dict(task_state)
    fresh_env.transform[2].load_state_dict(norm)
    fresh.load_state_dict(state)
    torch.set_rng_state(rng)
    got = fresh.rollout()
    _assert_same(want, got, "after loading")
    assert got.get(("next", "done")).any(), "the epoch should cross a reset"


def test_a_state_of_another_task_is_refused_and_nothing_changes():
    actor, _ = build_actor_critic(60, 8, CFG)
    ant = RolloutCollector(_stack("ant", 4, 9, 1), actor, 8)
    other = RolloutCollector(_stack("ant", 5, 9, 1), actor, 8)
    before = other.state_dict()
    with pytest.raises(ValueError, match="does not fit this env"):
        other.load_state_dict(ant.state_dict())
    _assert_same(
        type(ant.rollout())(before["carrier"], batch_size=[5]),
        type(ant.rollout())(other.state_dict()["carrier"], batch_size=[5]),
        "unchanged",
    )


def test_an_env_stack_it_would_misread_is_refused():
    task = make_task("ant", num_envs=2)
    env = TransformedEnv(TaskEnv(task), StepCounter())
    actor, _ = build_actor_critic(60, 8, CFG)
    with pytest.raises(TypeError, match="RolloutCollector needs the env of make_env"):
        RolloutCollector(env, actor, 8)


def test_after_a_swap_to_other_terms_the_carried_terms_are_a_resets():
    from roska.rl.env import reward_transform

    torch.manual_seed(0)
    actor, _ = build_actor_critic(60, 8, CFG)
    env = _stack("ant", 4, 9, 1)
    lean = RolloutCollector(env, actor, 8)
    lean.rollout()
    sparse = builtin_reward("sparse", env.base_env.task)
    reward_transform(env).set_reward(sparse)
    k = len(reward_transform(env).term_names)
    assert k != 7
    data = lean.rollout()
    assert data.get(("next", "reward_terms")).shape == (4, 8, k)
    assert torch.equal(data.get("reward_terms")[:, 0], torch.zeros(4, k))
    carried = data.get(("next", "reward_terms"))[:, :-1]
    reset = data.get(("next", "done"))[:, :-1]
    assert torch.equal(data.get("reward_terms")[:, 1:], torch.where(reset, 0.0, carried))
