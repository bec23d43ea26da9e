"""Tests of roska.reward.pipeline: the corpus of hostile and good replies, state sampling, files."""

from __future__ import annotations

import sys

import pytest
import torch

from roska.envs import make_task
from roska.reward.errors import NoCodeError, RewardError, UnsafeCodeError
from roska.reward.pipeline import (
    reward_from_file,
    reward_from_reply,
    reward_from_source,
    sample_reward_state,
)

from .conftest import NUM_ENVS
from .hostile_replies import GOOD, HOSTILE


def test_corpus_size():
    assert len(HOSTILE) >= 30
    assert len(GOOD) >= 5
    assert len({c.id for c in HOSTILE}) == len(HOSTILE)


@pytest.mark.parametrize("case", HOSTILE, ids=[c.id for c in HOSTILE])
def test_hostile_reply_rejected(case, humanoid_state, tmp_path):
    with pytest.raises(RewardError) as info:
        reward_from_reply(
            case.reply, "humanoid", tmp_path, "cand", state=humanoid_state, timeout_s=case.timeout_s
        )
    err = info.value
    assert type(err) is case.error, f"{type(err).__name__}: {err.feedback}"
    assert case.feedback in err.feedback, err.feedback
    assert str(err) == err.feedback
    # The reply is kept in the run directory even when rejected.
    assert (tmp_path / "cand.reply.md").read_text() == case.reply


def test_rejected_code_is_kept_but_never_imported(humanoid_state, tmp_path):
    reply = next(c.reply for c in HOSTILE if c.id == "dunder_import")
    with pytest.raises(UnsafeCodeError):
        reward_from_reply(reply, "humanoid", tmp_path, "cand", state=humanoid_state)
    path = tmp_path / "cand.py"
    assert "__import__('os')" in path.read_text()  # data for the feedback prompt
    assert not any(
        getattr(m, "__file__", None) == str(path.resolve()) for m in list(sys.modules.values())
    )


@pytest.mark.parametrize("case", GOOD, ids=[c.id for c in GOOD])
def test_good_reply_accepted(case, states, tmp_path):
    state = states[case.task]
    reward = reward_from_reply(case.reply, case.task, tmp_path, "good", state=state)
    assert reward.report is not None
    assert tuple(reward.report.term_names) == case.terms
    assert reward.report.num_envs == NUM_ENVS
    assert (tmp_path / "good.py").is_file() and (tmp_path / "good.reply.md").is_file()
    # Called like the reward transform calls it: the whole state, task score included.
    total, terms = reward(state)
    assert total.shape == (NUM_ENVS,)
    assert list(terms) == list(case.terms)
    s = reward.report.total
    assert s.min <= s.mean <= s.max
    assert s.mean == pytest.approx(float(total.double().mean()), rel=1e-5, abs=1e-6)


def test_sample_reward_state_matches_spec():
    task = make_task("ant", num_envs=1)
    spec = task.reward_state_spec
    state = sample_reward_state("ant", num_envs=5, steps=3, seed=1)
    assert set(state) == set(spec) | {"task_score"}
    for k, s in spec.items():
        if s.kind == "float":
            assert isinstance(state[k], float), k
        else:
            assert tuple(state[k].shape) == s.full_shape(5), k
            assert state[k].dtype == s.dtype, k
    assert state["task_score"].shape == (5,)
    assert int(state["progress_buf"].max()) >= 1
    again = sample_reward_state("ant", num_envs=5, steps=3, seed=1)
    assert all(torch.equal(state[k], again[k]) for k in spec if spec[k].kind == "tensor")


def test_sample_reward_state_leaves_a_given_task_alone():
    task = make_task("ant", num_envs=4)
    before = task.root_states.clone()
    state = sample_reward_state(task, num_envs=3, steps=2)
    assert state["root_states"].shape == (3, 13)
    assert torch.equal(task.root_states, before)
    assert int(task.progress_buf.sum()) == 0


def test_state_is_sampled_when_not_given(tmp_path):
    code = "import torch\ndef compute_reward(up_proj: torch.Tensor):\n    return up_proj, {}\n"
    task = make_task("ant", num_envs=1)
    reward = reward_from_source(code, task, tmp_path, "c", num_envs=4)
    assert reward.report.num_envs == 4
    reward = reward_from_source(code, "humanoid", tmp_path, "c", num_envs=3)
    assert reward.report.num_envs == 3


def test_reward_from_file(humanoid_state, tmp_path):
    src = tmp_path / "src" / "mine.py"
    src.parent.mkdir()
    src.write_text(
        "import torch\n\n@torch.jit.script\ndef compute_reward(up_proj: torch.Tensor, dt: float):\n"
        "    return up_proj / dt, {'up': up_proj}\n"
    )
    reward = reward_from_file(src, "humanoid", tmp_path / "run", state=humanoid_state)
    assert reward.name == "mine" and reward.arg_names == ("up_proj", "dt")
    assert reward.report.term_names == ["up"]
    # Compiling into the file's own directory never overwrites the file.
    original = src.read_text()
    reward = reward_from_file(src, "humanoid", src.parent, state=humanoid_state)
    assert reward.name == "mine_checked"
    assert src.read_text() == original


def test_reward_from_reply_without_code_saves_the_reply(tmp_path):
    with pytest.raises(NoCodeError):
        reward_from_reply("no code here", "ant", tmp_path / "run", "c0", state={})
    assert (tmp_path / "run" / "c0.reply.md").read_text() == "no code here"


def test_a_reply_nested_too_deeply_is_a_reward_error(ant_state, tmp_path):
    terms = " + ".join(["heading_proj"] * 1000)
    code = (
        "def compute_reward(heading_proj: torch.Tensor) -> "
        "Tuple[torch.Tensor, Dict[str, torch.Tensor]]:\n"
        f"    t = {terms}\n    return t, {{'t': t}}\n"
    )
    with pytest.raises(RewardError, match="nested too deeply"):
        reward_from_reply(f"```python\n{code}```\n", "ant", tmp_path, "deep", state=ant_state)
    with pytest.raises(RewardError, match="nested too deeply"):
        reward_from_source(code, "ant", tmp_path, "deep2", state=ant_state)
