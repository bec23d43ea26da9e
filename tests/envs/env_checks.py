"""Checks shared by the task tests (a plain module: tests/envs is not a package)."""

import torch


def assert_state_matches_spec(task) -> None:
    """Every reward-input field exists with its spec's kind, full shape and dtype, and is finite."""
    state = task.reward_state
    assert set(state) == set(task.reward_state_spec)
    n = task.num_envs
    for name, spec in task.reward_state_spec.items():
        v = state[name]
        if spec.kind == "float":
            assert isinstance(v, float), name
        else:
            assert tuple(v.shape) == spec.full_shape(n), name
            assert v.dtype == spec.dtype, name
            assert torch.isfinite(v.double()).all(), name
