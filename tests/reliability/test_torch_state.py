"""Global torch state cannot leak: from a reward into training, or from one job into the next."""

from __future__ import annotations

import dataclasses
import hashlib
from typing import Dict, Tuple  # noqa: UP035 - TorchScript's annotations

import pytest
import torch
from torch import Tensor

from roska.config import PPOConfig, TaskConfig
from roska.envs import make_task
from roska.envs.card import task_card
from roska.evolution.jobs import TrainJob
from roska.evolution.workers import WorkerPoolExecutor
from roska.records import RewardCheck, RewardSpec
from roska.reward.pipeline import record_check, reward_from_source
from roska.rl.transforms import RewardFailure, RewardTransform
from roska.torch_state import DEFAULTS, RewardStateGuard, TorchGlobals, clean_torch_state

BENIGN = """\
import torch

def compute_reward(up_proj: torch.Tensor):
    return up_proj * 1.0, {"up": up_proj * 1.0}
"""


def _grad_off(up_proj: Tensor) -> Tuple[Tensor, Dict[str, Tensor]]:  # noqa: UP006
    # what a reward past the checks would do (the checks refuse torch.set_grad_enabled)
    torch.set_grad_enabled(False)
    return up_proj, {"up": up_proj}


def test_clean_torch_state_starts_and_leaves_every_flag_at_its_default():
    torch.set_grad_enabled(False)
    torch.set_default_dtype(torch.float64)
    torch.autograd.set_detect_anomaly(True)
    torch.use_deterministic_algorithms(True)
    try:
        with clean_torch_state(seed=3):
            assert TorchGlobals.now() == DEFAULTS
            first = torch.rand(1)
            torch.set_grad_enabled(False)  # a job that leaks ...
        assert TorchGlobals.now() == DEFAULTS  # ... leaks nothing
        with clean_torch_state(seed=3):
            assert torch.equal(torch.rand(1), first)  # the RNG is seeded per job
    finally:
        torch.set_grad_enabled(True)
        torch.set_default_dtype(torch.float32)
        torch.autograd.set_detect_anomaly(False)
        torch.use_deterministic_algorithms(False)


def test_the_guard_undoes_and_names_a_change():
    guard = RewardStateGuard()
    assert guard.changed() == ""
    torch.set_grad_enabled(False)
    torch.set_default_dtype(torch.float64)
    what = guard.changed()
    assert "grad mode (True -> False)" in what and "default dtype" in what
    assert torch.is_grad_enabled() and torch.get_default_dtype() == torch.float32


def test_a_reward_that_turns_grad_off_fails_itself_in_training():
    class GradOff:
        name = "grad_off"

        def __call__(self, state):
            torch.set_grad_enabled(False)
            return state["up_proj"], {"up": state["up_proj"]}

    task = make_task("ant", num_envs=2)
    try:
        with pytest.raises(RewardFailure, match=r"'grad_off' changed torch's global state: grad"):
            RewardTransform(GradOff(), task)
        assert torch.is_grad_enabled()  # undone: the training after it is unaffected
    finally:
        task.close()


def _hostile_check(benign: RewardCheck, tmp_path) -> RewardCheck:
    """A check record of the same shape whose TorchScript turns grad mode off."""
    script = tmp_path / "grad_off.ts"
    torch.jit.script(_grad_off).save(str(script))
    rec = dataclasses.replace(
        benign,
        name="grad_off",
        script_path=str(script),
        script_sha256=hashlib.sha256(script.read_bytes()).hexdigest(),
        arg_names=["up_proj"],
    )
    rec.save(tmp_path / "grad_off.check.json")
    return rec


def _job(tmp_path, key, check):
    return TrainJob(
        key=key, task=TaskConfig(name="ant"), ppo=PPOConfig(), num_envs=2, mujoco_threads=1,
        reward=RewardSpec("code", key, check=str(check)), seed=0, epochs=1,
        out_dir=str(tmp_path / "jobs" / key), card=task_card("ant"), torch_threads=1,
    )


@pytest.mark.process
def test_a_reward_that_turns_grad_off_cannot_fail_the_next_candidate(tmp_path):
    benign = reward_from_source(BENIGN, "ant", tmp_path / "cands", "benign", num_envs=4)
    benign_rec = record_check(benign, tmp_path / "cands" / "benign.check.json")
    _hostile_check(benign_rec, tmp_path / "cands")
    ex = WorkerPoolExecutor(workers=1)  # one persistent worker trains both, in this order
    try:
        bad, good = ex.map([
            _job(tmp_path, "grad_off", tmp_path / "cands" / "grad_off.check.json"),
            _job(tmp_path, "benign", tmp_path / "cands" / "benign.check.json"),
        ])
    finally:
        ex.close()
    assert bad.status == "failed" and bad.fault == "candidate"
    assert "'grad_off' changed torch's global state: grad mode" in bad.reason
    assert good.status == "ok", good.reason
    assert good.epochs == 1
