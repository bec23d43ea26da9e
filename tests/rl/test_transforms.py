"""Observation normalisation, return normalisation and the reward slot."""

import pytest
import torch

from roska.envs import make_task
from roska.reward.builtin import builtin_reward
from roska.rl.env import make_env, obs_norm_transform, reward_transform
from roska.rl.transforms import NonFiniteRewardError, ReturnNormalizer, RunningObsNorm


def test_running_obs_norm_matches_batch_statistics():
    norm = RunningObsNorm(2)
    x = torch.tensor([[1.0, 10.0], [3.0, 10.0], [5.0, 40.0], [7.0, 20.0]])
    norm.update(x[:1])
    norm.update(x[1:3])
    norm.update(x[3:])
    assert norm.count.item() == 4
    assert torch.allclose(norm.loc, torch.tensor([4.0, 20.0], dtype=torch.float64))
    # population variance: [5, 150]
    assert torch.allclose(norm.var, torch.tensor([5.0, 150.0], dtype=torch.float64))
    y = norm.normalize(torch.tensor([[4.0 + 5**0.5, 20.0]]))
    assert y.tolist()[0] == pytest.approx([1.0, 0.0], abs=1e-6)
    assert norm.normalize(torch.tensor([[1e6, 0.0]]))[0, 0].item() == 5.0  # clipped


def test_obs_norm_observe_is_chans_update_then_normalise_bit_for_bit():
    """observe() against the formulas written out with 0-d tensors (the statistics' own
    float64 arithmetic), over 300 batches: the same bits, in the statistics and the output."""
    g = torch.Generator().manual_seed(0)
    norm = RunningObsNorm(5)
    loc, var, count = torch.zeros(5, dtype=torch.float64), torch.ones(5, dtype=torch.float64), \
        torch.tensor(0.0, dtype=torch.float64)
    for i in range(300):
        x = torch.randn(7, 5, generator=g) * (1 + i % 4) + i % 3
        y = norm.observe(x)
        xd = x.double()
        b, total = 7, count + 7
        delta = xd.mean(0) - loc
        loc = loc + delta * (b / total)
        var = (var * count + xd.var(0, unbiased=False) * b + delta**2 * (count * b / total)) / total
        count = total
        ref = ((xd - loc) / torch.sqrt(var + 1e-8)).clamp(-5.0, 5.0).float()
        assert torch.equal(y, ref) and y.dtype == torch.float32
    assert torch.equal(norm.loc, loc) and torch.equal(norm.var, var)
    assert float(norm.count) == 300 * 7


def test_return_normalizer_by_hand():
    rn = ReturnNormalizer(num_envs=1, gamma=0.5)
    r = torch.tensor([[1.0, 1.0, 1.0]])
    done = torch.tensor([[False, True, False]])
    out = rn(r, done)
    # running returns: 1, 1.5 (episode ends), 1 -> mean 7/6, population var 1/18
    assert rn.var.item() == pytest.approx(1.0 / 18.0)
    assert out[0, 0].item() == pytest.approx(1.0 / (1.0 / 18.0) ** 0.5, rel=1e-6)
    assert rn.ret.item() == pytest.approx(1.0)


def test_obs_norm_updates_while_collecting_and_freezes():
    task = make_task("ant", num_envs=4)
    env = make_env(task, builtin_reward("human", task))
    norm = obs_norm_transform(env)
    env.rollout(3, break_when_any_done=False)
    assert norm.count.item() == 12
    norm.frozen = True
    env.rollout(3, break_when_any_done=False)
    assert norm.count.item() == 12


def test_reward_slot_swaps_and_writes_terms():
    task = make_task("ant", num_envs=4)
    env = make_env(task, builtin_reward("human", task))
    td = env.rollout(2, break_when_any_done=False)
    slot = reward_transform(env)
    assert "progress_reward" in slot.term_names
    terms = slot.terms_of(td["next", "reward_terms"])
    total = torch.stack(list(terms.values())).sum(0)
    fallen = td["next", "terminated"].squeeze(-1)  # a fallen ant's total is the death cost
    assert torch.allclose(total[~fallen], td["next", "reward"].squeeze(-1)[~fallen])
    slot.set_reward(builtin_reward("sparse", task))
    td = env.rollout(2, break_when_any_done=False)
    assert slot.term_names == ["task_score"]
    assert td["next", "reward_terms"].shape == (4, 2, 1)
    assert torch.equal(td["next", "reward"], td["next", "task_score"])


class _NaNAfter:
    name = "nan_after_two"

    def __init__(self):
        self.calls = 0

    def __call__(self, state):
        self.calls += 1
        x = torch.ones_like(state["task_score"])
        if self.calls > 3:  # the probe call, then 2 fine steps
            x = x * float("nan")
        return x, {"bad_term": x}


def test_non_finite_reward_raises_naming_it():
    task = make_task("ant", num_envs=2)
    env = make_env(task, _NaNAfter())
    with pytest.raises(NonFiniteRewardError, match="nan_after_two.*bad_term"):
        env.rollout(5, break_when_any_done=False)


def test_non_finite_term_with_finite_total_is_caught():
    class BadTerm:
        name = "bad_term_reward"

        def __call__(self, state):
            x = torch.ones_like(state["task_score"])
            return x, {"ok": x, "broken": x * float("inf")}

    task = make_task("ant", num_envs=2)
    env = make_env(task, builtin_reward("human", task))
    reward_transform(env).set_reward(BadTerm())
    with pytest.raises(NonFiniteRewardError, match="broken"):
        env.rollout(2, break_when_any_done=False)


def test_reward_that_raises_is_a_reward_failure():
    from roska.rl.transforms import RewardFailure

    class Raising:
        name = "raising"

        def __init__(self):
            self.n = 0

        def __call__(self, state):
            self.n += 1
            if self.n > 1:
                raise RuntimeError("index out of range in reward")
            x = torch.zeros_like(state["task_score"])
            return x, {"x": x}

    task = make_task("ant", num_envs=2)
    env = make_env(task, Raising())
    with pytest.raises(RewardFailure, match="raising.*index out of range"):
        env.rollout(2, break_when_any_done=False)


def test_reward_cannot_write_into_the_task_state():
    class Writer:
        name = "writer"

        def __call__(self, state):
            state["root_states"].zero_()
            x = torch.zeros_like(state["task_score"])
            return x, {"x": x}

    task = make_task("ant", num_envs=2)
    env = make_env(task, builtin_reward("human", task))
    reward_transform(env).set_reward(Writer())
    env.rollout(2, break_when_any_done=False)
    assert task.root_states[:, 2].abs().sum() > 0  # torso heights intact


def test_sparse_reward_trains_on_the_per_step_score_not_the_episode_statistic():
    """FrankaCabinet reports a held success rate as its task score; the sparse reward is the
    step's own success signal."""
    from roska.reward.builtin import SparseReward

    held = torch.tensor([1.0, 1.0, 0.0])
    step = torch.tensor([0.0, 1.0, 0.0])
    total, terms = SparseReward()({"task_score": held, "step_score": step})
    assert torch.equal(total, step) and list(terms) == ["task_score"]
    total, _ = SparseReward()({"task_score": held})  # a state without it: the task score
    assert torch.equal(total, held)
    task = make_task("franka_cabinet", num_envs=2, seed=0, nthread=1)
    env = make_env(task, SparseReward())
    td = env.rollout(3)
    assert td["next", "step_score"].shape == td["next", "task_score"].shape == (2, 3, 1)
    # it reads the scores alone: no field of the task's state is copied for it
    assert reward_transform(env).step_inputs() == {} and reward_transform(env).inputs() == {}


class _Float64Huge:
    name = "float64_huge"

    def __call__(self, state):
        x = torch.full(state["task_score"].shape, 1e300, dtype=torch.float64)  # finite in float64
        return x, {"big": x}


def test_finiteness_is_checked_after_the_cast_to_float32():
    task = make_task("ant", num_envs=2)
    env = make_env(task, _Float64Huge())
    with pytest.raises(NonFiniteRewardError, match="float64_huge.*float32.*big"):
        env.rollout(2, break_when_any_done=False)


class _Vandal:
    """Writes into every input it gets, tensors and constants alike."""

    name = "vandal"

    def __call__(self, state):
        for v in state.values():
            if isinstance(v, torch.Tensor) and v.dtype.is_floating_point:
                v.add_(100.0)
        x = torch.zeros_like(state["task_score"])
        return x, {"zero": x}


def test_a_reward_writing_into_its_inputs_changes_nothing_of_the_task():
    task = make_task("ant", num_envs=2, seed=0)
    upper = task.dof_limits_upper.clone()
    twin = make_task("ant", num_envs=2, seed=0)
    env = make_env(task, _Vandal(), obs_norm=False)
    ref = make_env(twin, builtin_reward("sparse", twin), obs_norm=False)
    torch.manual_seed(0)
    td = env.rollout(5, break_when_any_done=False)
    torch.manual_seed(0)
    td_ref = ref.rollout(5, break_when_any_done=False)
    assert torch.equal(task.dof_limits_upper, upper)
    assert torch.equal(td["next", "observation"], td_ref["next", "observation"])
    assert torch.equal(task.potentials, twin.potentials)


class _SlowAfter:
    """Fine for ``fast`` calls (the probe included), then ``sleep_s`` per call."""

    name = "slow_after"

    def __init__(self, fast, sleep_s, slow_calls=10**9):
        self.calls, self.fast, self.sleep_s, self.slow_calls = 0, fast, sleep_s, slow_calls

    def __call__(self, state):
        import time

        self.calls += 1
        if self.fast < self.calls <= self.fast + self.slow_calls:
            time.sleep(self.sleep_s)
        x = torch.zeros_like(state["task_score"])
        return x, {"zero": x}


def test_a_reward_slower_than_its_limit_per_step_fails_naming_the_times():
    from roska.rl.transforms import RewardTooSlowError

    task = make_task("ant", num_envs=2)
    env = make_env(task, _SlowAfter(fast=3, sleep_s=0.03), reward_max_step_ms=10)
    with pytest.raises(RewardTooSlowError, match=r"slow_after.*took \d+ ms per step.*limit 10 ms"):
        env.rollout(10, break_when_any_done=False)


def test_one_slow_step_is_a_hiccup_not_a_failure():
    task = make_task("ant", num_envs=2)
    env = make_env(task, _SlowAfter(fast=3, sleep_s=0.03, slow_calls=2), reward_max_step_ms=10)
    env.rollout(10, break_when_any_done=False)  # two slow steps in a row: not three


def test_a_reward_that_names_its_fields_gets_copies_of_those_alone():
    class Reader:
        name = "reader"
        arg_names = ("dof_pos", "task_score", "not_a_field")

        def __init__(self):
            self.seen = []

        def __call__(self, state):
            self.seen.append(sorted(state))
            pos = state["dof_pos"]
            assert pos.data_ptr() != task.dof_pos.data_ptr()  # a copy, not the buffer
            assert torch.equal(pos, task.dof_pos)
            pos.zero_()  # a vandal: writes into its copy
            x = state["task_score"] * 0
            return x, {"x": x}

    task = make_task("ant", num_envs=2, seed=0)
    reader = Reader()
    env = make_env(task, builtin_reward("human", task), obs_norm=False)
    reward_transform(env).set_reward(reader)
    env.rollout(3, break_when_any_done=False)
    assert reader.seen and all(s == ["dof_pos", "step_score", "task_score"] for s in reader.seen)
    assert task.dof_pos.abs().sum() > 0
    reward_transform(env).set_reward(builtin_reward("human", task))  # no names: every field
    state = reward_transform(env).inputs()
    assert list(state) == list(task.reward_state_spec)
