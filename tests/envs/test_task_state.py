"""A task's state_dict: a fresh instance loaded with it steps exactly as the original would."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import torch

from roska.envs.registry import TASKS, make_task

N, K, M, T = 3, 17, 30, 12  # copies, steps before the snapshot, after it, episode length


def _actions(task, steps: int, seed: int) -> list[torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return [torch.rand(task.num_envs, task.action_dim, generator=g) * 2 - 1 for _ in range(steps)]


def _run(task, actions) -> list[dict[str, torch.Tensor]]:
    """Step under ``actions``, resetting finished copies as the adapters do; what each step gave."""
    out = []
    for a in actions:
        s = task.step(a)
        done = s.terminated | s.truncated
        obs = task.reset(done) if done.any() else s.observation
        out.append({
            "obs": obs.clone(), "score": s.task_score.clone(), "human": s.human_reward.clone(),
            "done": done.clone(), **{f"rs/{k}": v.clone() if isinstance(v, torch.Tensor) else
                                     torch.tensor(v) for k, v in task.reward_state.items()},
        })
    return out


@pytest.mark.parametrize("name", sorted(TASKS))
def test_a_fresh_task_loaded_with_a_state_continues_bit_for_bit(name: str) -> None:
    a = make_task(name, num_envs=N, seed=3, max_episode_steps=T)
    _run(a, _actions(a, K, 0))
    # through bytes, as a checkpoint file would carry it
    state = pickle.loads(pickle.dumps(a.state_dict()))
    after = _actions(a, M, 1)
    expected = _run(a, after)
    b = make_task(name, num_envs=N, seed=99, max_episode_steps=T)  # another seed: all replaced
    b.load_state_dict(state)
    got = _run(b, after)
    assert any(bool(s["done"].any()) for s in expected), "the window should include resets"
    for t, (e, g) in enumerate(zip(expected, got, strict=True)):
        for key in e:
            assert torch.equal(e[key], g[key]), f"step {t}: {key} differs"


def test_a_state_of_another_configuration_is_refused_and_changes_nothing() -> None:
    ant = make_task("ant", num_envs=N, max_episode_steps=T)
    before = ant.state_dict()
    with pytest.raises(ValueError, match="humanoid|HumanoidTask"):
        ant.load_state_dict(make_task("humanoid", num_envs=N).state_dict())
    with pytest.raises(ValueError, match="with 4 copies"):
        make_task("ant", num_envs=4).load_state_dict(before)
    with pytest.raises(ValueError, match="physics of shape"):
        ant.load_state_dict(make_task("ant", num_envs=N, model="gymnasium").state_dict())
    np.testing.assert_array_equal(ant.batch.state, before["physics"])


def test_the_loaded_task_still_detects_a_divergence() -> None:
    """MuJoCo's warning counters are the new batch's, not the saved ones."""
    a = make_task("ant", num_envs=N, max_episode_steps=T)
    a._warn_count = np.full(N, 10**6)  # a saved count far above a fresh batch's
    b = make_task("ant", num_envs=N, max_episode_steps=T)
    b.load_state_dict(a.state_dict())
    assert (b._warn_count == b._bad_warning_count()).all()
    b._qvel[0, :] = 1e6  # beyond max_qvel after the step
    assert bool(b.step(torch.zeros(N, b.action_dim)).unstable[0])


def test_a_tasks_own_history_in_plain_containers_is_saved_too() -> None:
    """A task of your own keeping history in a dict and a list of tensors: carried over."""
    from roska.envs.locomotion import AntTask

    class Counting(AntTask):
        def step(self, actions, human_reward=True):
            out = super().step(actions, human_reward)
            self.history["score_sum"] = self.history["score_sum"] + out.task_score
            self.recent = [*self.recent[-2:], out.task_score.clone()]
            return out

        def _init_fields(self):
            super()._init_fields()
            self.history, self.recent = {"score_sum": torch.zeros(self.num_envs)}, []

    a = Counting(num_envs=N, max_episode_steps=T)
    _run(a, _actions(a, K, 0))
    b = Counting(num_envs=N, max_episode_steps=T)
    b.load_state_dict(pickle.loads(pickle.dumps(a.state_dict())))
    assert torch.equal(a.history["score_sum"], b.history["score_sum"])
    assert len(b.recent) == 3 and all(torch.equal(x, y) for x, y in zip(a.recent, b.recent, strict=True))
