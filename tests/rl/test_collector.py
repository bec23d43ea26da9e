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
from roska.rl.env import TaskEnv, make_env, reward_transform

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


class _Counted:
    """``reward`` with its calls counted (the rows of each call noted)."""

    def __init__(self, reward):
        self.inner, self.name, self.rows = reward, reward.name, []

    def __call__(self, state):
        self.rows.append(int(state["task_score"].shape[0]))
        return self.inner(state)


def _twins(name, n, steps, reward_of_task, obs_norm=True):
    """A torchrl collector and a lean one over twin stacks with the reward ``reward_of_task``."""
    torch.manual_seed(0)
    actor, _ = build_actor_critic(
        make_task(name, num_envs=1).observation_dim, make_task(name, num_envs=1).action_dim, CFG
    )
    with torch.no_grad():
        actor.net.log_std.fill_(0.5)
    envs = []
    for _ in range(2):
        task = make_task(name, num_envs=n, seed=3, max_episode_steps=steps)
        task.seed(3)
        envs.append(make_env(task, reward_of_task(task), obs_norm=obs_norm))
    ref = Collector(
        envs[0], actor, frames_per_batch=n * CFG.horizon, total_frames=-1, use_buffers=False,
        auto_register_policy_transforms=False,
    )  # fmt: skip
    return ref, RolloutCollector(envs[1], actor, CFG.horizon), envs


def _epochs(ref, lean, epochs):
    torch.manual_seed(7)
    with set_exploration_type(ExplorationType.RANDOM):
        want = [ref.rollout() for _ in range(epochs)]
    torch.manual_seed(7)
    got = [lean.rollout() for _ in range(epochs)]
    ref.shutdown()
    return want, got


def test_the_reward_is_one_call_per_epoch_after_the_first_epochs_check():
    ref, lean, envs = _twins("ant", 6, 11, lambda t: _Counted(builtin_reward("human", t)))
    want, got = _epochs(ref, lean, 3)
    for i, (w, g) in enumerate(zip(want, got, strict=True)):
        _assert_same(w, g, f"epoch {i}")
    rows = reward_transform(envs[1]).reward.rows
    h = CFG.horizon
    # the probe of the terms (6 rows); epoch 0: the check (steps 0 and h-1 together, then
    # each alone) and the batch; epochs 1 and 2: the batch alone
    assert rows == [6, 2 * 6, 6, 6, 6 * h, 6 * h, 6 * h]


class _Centred:
    """Couples the copies: the torso height minus its mean over the batch."""

    name = "centred"

    def __call__(self, state):
        z = state["torso_position"][:, 2]
        r = z - z.mean()
        return r, {"centred": r}


def test_a_reward_that_couples_the_copies_is_computed_step_by_step(caplog):
    ref, lean, envs = _twins("ant", 5, 9, lambda t: _Counted(_Centred()), obs_norm=False)
    with caplog.at_level("WARNING", logger="roska.rl.transforms"):
        want, got = _epochs(ref, lean, 3)
    for i, (w, g) in enumerate(zip(want, got, strict=True)):
        _assert_same(w, g, f"epoch {i}")  # torchrl's per-step rewards, bit for bit
    assert [r.message.count("couples the copies") for r in caplog.records] == [1]
    rows = reward_transform(envs[1]).reward.rows
    h = CFG.horizon
    # probe; epoch 0: the check's two steps together and alone, the other h-2 steps; then
    # per step: never the epoch's 5 x h rows
    assert rows == [5, 2 * 5, 5, 5] + [5] * (h - 2) + [5] * (2 * h)


class _Pairwise:
    """Couples the copies through a pairwise term (each copy's mean distance to the others'
    torsos), as a reward over the batch might: its memory grows with the square of the rows,
    so it refuses (as a worker's memory ceiling would) more rows than the ``limit``."""

    name = "pairwise"

    def __init__(self, limit):
        self.limit = limit

    def __call__(self, state):
        p = state["torso_position"]
        if p.shape[0] > self.limit:
            raise MemoryError(f"{p.shape[0]} x {p.shape[0]} distances")
        r = torch.cdist(p, p).mean(1)
        return r, {"spread": r}


def test_a_pairwise_reward_is_found_coupled_before_the_epochs_rows(caplog):
    h = CFG.horizon
    ref, lean, envs = _twins("ant", 4, 9, lambda t: _Counted(_Pairwise(limit=2 * 4)),
                             obs_norm=False)
    with caplog.at_level("WARNING", logger="roska.rl.transforms"):
        want, got = _epochs(ref, lean, 2)  # the old order gave it 4 x h rows: a RewardFailure
    for i, (w, g) in enumerate(zip(want, got, strict=True)):
        _assert_same(w, g, f"epoch {i}")
    assert [r.message.count("couples the copies") for r in caplog.records] == [1]
    assert max(reward_transform(envs[1]).reward.rows) == 2 * 4 < 4 * h


class _NaNAt:
    """Zero, except NaN after the ``step``-th step of an episode (``progress_buf``)."""

    name = "nan_at"

    def __init__(self, step):
        self.step = step

    def __call__(self, state):
        r = torch.zeros_like(state["task_score"])
        r[state["progress_buf"] == self.step] = float("nan")
        return r, {"r": r}


def test_a_non_finite_reward_in_the_epochs_call_names_the_copies_and_steps():
    from roska.rl.transforms import NonFiniteRewardError

    task = make_task("ant", num_envs=4, seed=0)
    env = make_env(task, _NaNAt(step=5), obs_norm=False)
    actor, _ = build_actor_critic(60, 8, CFG)
    lean = RolloutCollector(env, actor, CFG.horizon)
    with pytest.raises(NonFiniteRewardError, match=r"nan_at.*in 4 of 32 copy-steps \(4 copies "
                       r"x 8 steps\); non-finite terms: \{'r': 4\}"):
        lean.rollout()


class _Sleeps:
    """Sleeps ``sleep_s`` in each call over more than ``rows`` rows (the epoch's call)."""

    name = "sleeps"

    def __init__(self, rows, sleep_s):
        self.rows, self.sleep_s = rows, sleep_s

    def __call__(self, state):
        import time

        if state["task_score"].shape[0] > self.rows:
            time.sleep(self.sleep_s)
        x = torch.zeros_like(state["task_score"])
        return x, {"zero": x}


def test_the_time_limit_holds_per_step_of_the_epochs_call():
    from roska.rl.transforms import RewardTooSlowError

    actor, _ = build_actor_critic(60, 8, CFG)
    task = make_task("ant", num_envs=2, seed=0)
    # 0.2 s for 8 steps: 25 ms a step, over a 10 ms limit on 8 >= 3 steps in a row
    env = make_env(task, _Sleeps(rows=2, sleep_s=0.2), obs_norm=False, reward_max_step_ms=10)
    with pytest.raises(RewardTooSlowError, match=r"sleeps.*took 2\d ms per step.*limit 10 ms"):
        RolloutCollector(env, actor, CFG.horizon).rollout()
    # 0.04 s for 8 steps: 5 ms a step, within the limit
    twin = make_task("ant", num_envs=2, seed=0)
    env = make_env(twin, _Sleeps(rows=2, sleep_s=0.04), obs_norm=False, reward_max_step_ms=10)
    RolloutCollector(env, actor, CFG.horizon).rollout()
