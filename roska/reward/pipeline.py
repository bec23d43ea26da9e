"""From an LLM reply (or a ``.py`` file) to a compiled, dry-run reward.

``reply --extract--> code --static checks--> --compile--> CompiledReward --dry run--> accepted``

Generated code is data: everything is written to the run directory given as ``workdir``, never
into the package: ``<name>.reply.md``, the reply as received; ``<name>.py``, the code as extracted,
kept also when it is rejected (the execution-error feedback can quote it), and rewritten as the
module compiled once it passes the static checks (the same lines, ``@torch.jit.script`` commented
out). Only code that passed the static checks is ever imported.

Each step raises a :class:`~roska.reward.errors.RewardError` subclass whose ``feedback`` is the
execution-error feedback for that candidate.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from roska.envs.base import BatchedTask, FieldSpec
from roska.envs.card import TaskCard
from roska.envs.registry import make_task
from roska.records import DryRunRecord, RewardCheck, sha256_file
from roska.reward.checks import read_source
from roska.reward.compile import (
    CompiledReward,
    check_name,
    compile_reward,
    dry_run,
    load_function,
    save_function,
)
from roska.reward.errors import RewardError
from roska.reward.extract import extract_code

#: what a reward is checked against: a task, its card (a run's task with its kwargs) or its name
RewardTask = BatchedTask | TaskCard | str


def _fresh_task(
    task: BatchedTask | str, num_envs: int, seed: int, kwargs: Mapping[str, Any] | None = None
) -> BatchedTask:
    kwargs = dict(kwargs or {})
    if isinstance(task, str):
        return make_task(task, num_envs=num_envs, seed=seed, nthread=1, **kwargs)
    # A fresh copy of the task's class, so the given task's episodes, which may be training,
    # are not disturbed.
    return type(task)(num_envs=num_envs, seed=seed, nthread=1, **kwargs)


def sample_reward_state(
    task: BatchedTask | str,
    num_envs: int = 16,
    steps: int = 20,
    seed: int = 0,
    kwargs: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A realistic batch of reward-input state: a real env after a few random steps.

    Copies that end their episode are reset on the way, so the batch mixes fresh and running
    episodes, as training does.

    Args:
        task: a task name (``"humanoid"``) or a task, whose class is instantiated afresh.
        num_envs: batch size ``N``.
        steps: random-action steps before the state is taken.
        seed: seeds the task and the actions.
        kwargs: the task's constructor kwargs (a run's ``task.kwargs``: the dry run must see
            the task the run trains on).

    Returns:
        ``{name: tensor [N, ...] or float}`` for every field of the task's
        ``reward_state_spec`` (tensors cloned), plus ``task_score [N]`` of the last step, as the
        reward transform passes it.
    """
    env = _fresh_task(task, num_envs, seed, kwargs)
    try:
        return _rollout_state(env, steps, seed)
    finally:
        env.close()


def _rollout_state(env: BatchedTask, steps: int, seed: int) -> dict[str, Any]:
    n = env.num_envs
    env.reset()
    gen = torch.Generator().manual_seed(seed)
    score = torch.zeros(n)
    for _ in range(steps):
        out = env.step(torch.rand(n, env.action_dim, generator=gen) * 2 - 1)
        score = out.task_score
        done = out.terminated | out.truncated
        if bool(done.any()):
            env.reset(done)
    state = {
        k: v.clone() if isinstance(v, torch.Tensor) else v for k, v in env.reward_state.items()
    }
    state["task_score"] = score.clone()
    return state


def _spec_and_state(
    task: RewardTask, state: Mapping[str, Any] | None, num_envs: int
) -> tuple[Mapping[str, FieldSpec], Mapping[str, Any], int]:
    spec: Mapping[str, FieldSpec]
    if isinstance(task, str):
        env = _fresh_task(task, num_envs if state is None else 1, 0)
        try:
            spec = env.reward_state_spec
            if state is None:
                state = _rollout_state(env, 20, 0)
        finally:
            env.close()
    else:
        spec = task.reward_state_spec
        if state is None:
            if isinstance(task, TaskCard):
                state = sample_reward_state(task.name, num_envs=num_envs, kwargs=task.kwargs)
            else:
                state = sample_reward_state(task, num_envs=num_envs)
    return spec, state, _batch_size(state, spec)


def _batch_size(state: Mapping[str, Any], spec: Mapping[str, FieldSpec]) -> int:
    for k, s in spec.items():
        if s.kind == "tensor" and s.batched and isinstance(state.get(k), torch.Tensor):
            return int(state[k].shape[0])
    raise ValueError("the state has no batched tensor field to take the batch size from")


def reward_from_source(
    source: str,
    task: RewardTask,
    workdir: str | os.PathLike[str],
    name: str,
    *,
    state: Mapping[str, Any] | None = None,
    timeout_s: float = 10.0,
    num_envs: int = 16,
    function_name: str = "compute_reward",
) -> CompiledReward:
    """Static checks, compile and dry run of reward code.

    Args:
        source: the reward's Python source.
        task: the task the reward is for (a task, its :class:`~roska.envs.card.TaskCard` or its
            name): its ``reward_state_spec`` gives the valid inputs.
        workdir: the run directory (``<name>.py`` goes there).
        name: the candidate's name.
        state: the batch to dry-run on; sampled with :func:`sample_reward_state` when ``None``
            (pass one to share it between candidates).
        timeout_s: the dry run's time bound.
        num_envs: batch size when the state is sampled here.
        function_name: the conventional name of the reward function.

    Returns:
        The compiled reward, with its dry run's :class:`~roska.reward.compile.DryRunReport` in
        ``report``.

    Raises:
        RewardError: a subclass naming the step and the cause.
    """
    check_name(name)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    # Kept whatever happens next (the feedback on a rejected candidate quotes it); compile_reward
    # writes the same text again once it passed the static checks. It is never imported.
    (workdir / f"{name}.py").write_text(source, encoding="utf-8")
    spec, state, n = _spec_and_state(task, state, num_envs)
    reward = compile_reward(source, spec, workdir, name, function_name=function_name)
    reward.report = dry_run(reward, state, n, timeout_s)
    return reward


def reward_from_reply(
    reply: str,
    task: RewardTask,
    workdir: str | os.PathLike[str],
    name: str,
    *,
    state: Mapping[str, Any] | None = None,
    timeout_s: float = 10.0,
    num_envs: int = 16,
    function_name: str = "compute_reward",
) -> CompiledReward:
    """Extract, check, compile and dry-run the reward of an LLM reply.

    The reply is saved as ``workdir/<name>.reply.md`` first (also when it is rejected), the
    compiled code as ``workdir/<name>.py``. Arguments as :func:`reward_from_source`.

    Raises:
        RewardError: a subclass naming the step and the cause (``NoCodeError`` for a reply
            without a code block).
    """
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / f"{name}.reply.md").write_text(reply, encoding="utf-8")
    code = extract_code(reply, function_name)
    return reward_from_source(
        code,
        task,
        workdir,
        name,
        state=state,
        timeout_s=timeout_s,
        num_envs=num_envs,
        function_name=function_name,
    )


def reward_from_file(
    path: str | os.PathLike[str],
    task: RewardTask,
    workdir: str | os.PathLike[str],
    name: str | None = None,
    *,
    state: Mapping[str, Any] | None = None,
    timeout_s: float = 10.0,
    num_envs: int = 16,
    function_name: str = "compute_reward",
) -> CompiledReward:
    """Check, compile and dry-run the reward in a ``.py`` file.

    Args:
        path: the file.
        name: the candidate's name (default: the file's stem). When ``workdir/<name>.py`` would
            be ``path`` itself, ``_checked`` is appended, so the file is never overwritten.
        Others: as :func:`reward_from_source`.
    """
    path = Path(path)
    source = read_source(path)
    name = name or path.stem
    if (Path(workdir) / f"{name}.py").resolve() == path.resolve():
        name = f"{name}_checked"
    return reward_from_source(
        source,
        task,
        workdir,
        name,
        state=state,
        timeout_s=timeout_s,
        num_envs=num_envs,
        function_name=function_name,
    )


def record_check(reward: CompiledReward, check_path: str | os.PathLike[str]) -> RewardCheck:
    """Save a reward that passed its checks as a :class:`~roska.records.RewardCheck`.

    The compiled TorchScript function is saved beside the record (``<name>.ts``), so a job
    loads it with ``torch.jit.load`` instead of re-running the static checks, the compile and
    the dry run.

    Args:
        reward: a dry-run reward (:func:`reward_from_reply`/:func:`reward_from_source`).
        check_path: where the record goes (``<name>.check.json`` by convention).
    """
    if reward.report is None:
        raise ValueError(f"reward {reward.name!r} has not passed its dry run")
    check_path = Path(check_path)
    script = check_path.with_name(f"{reward.name}.ts")
    save_function(reward.fn, script)
    report = dataclasses.asdict(reward.report)
    rec = RewardCheck(
        name=reward.name,
        code_path=str(Path(reward.path).resolve()),
        sha256=sha256_file(reward.path),
        script_path=str(script.resolve()),
        script_sha256=sha256_file(script),
        function_name=reward.function_name,
        arg_names=list(reward.arg_names),
        dry_run=DryRunRecord.from_json(report),
    )
    rec.save(check_path)
    return rec


def load_checked_reward(
    check_path: str | os.PathLike[str], spec: Mapping[str, FieldSpec]
) -> CompiledReward:
    """The reward of a :class:`~roska.records.RewardCheck`, after verifying its hashes.

    Nothing is checked, compiled or dry-run again: the code and the TorchScript file must be
    the bytes that passed (their SHA-256 equal the record's), and the signature must still name
    fields of ``spec``.

    Raises:
        RecordError: the record is missing or of another schema version.
        RewardError: a file changed since it was checked, or the signature does not fit
            ``spec``.
    """
    rec = RewardCheck.load(check_path)
    for what, path, digest in (("code", rec.code_path, rec.sha256),
                               ("TorchScript file", rec.script_path, rec.script_sha256)):
        if not Path(path).is_file():
            raise RewardError(f"reward {rec.name!r}: its checked {what} `{path}` is missing")
        if sha256_file(path) != digest:
            raise RewardError(
                f"reward {rec.name!r}: its {what} `{path}` changed after it was checked "
                "(SHA-256 differs from its check record); check it again"
            )
    unknown = [a for a in rec.arg_names if a not in spec]
    if unknown:
        raise RewardError(f"reward {rec.name!r} takes {unknown}, which the task's state lacks")
    fn = load_function(rec.script_path)
    return CompiledReward(
        rec.name,
        rec.function_name,
        tuple(rec.arg_names),
        Path(rec.code_path).read_text(encoding="utf-8"),
        Path(rec.code_path),
        fn,
        frozenset(a for a in rec.arg_names if spec[a].kind == "float"),
        frozenset(a for a in rec.arg_names if spec[a].kind == "tensor" and spec[a].batched),
    )


__all__ = [
    "RewardTask",
    "load_checked_reward",
    "record_check",
    "reward_from_file",
    "reward_from_reply",
    "reward_from_source",
    "sample_reward_state",
]
