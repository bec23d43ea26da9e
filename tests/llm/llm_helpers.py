"""Helpers of the roska.llm tests: synthetic specs and states, scripting reward replies."""

import importlib.util
import inspect
import itertools
import re
from pathlib import Path

import torch

from roska.envs.base import FieldSpec

_counter = itertools.count()


#: IsaacGymEnvs-style reward-input specs of the manipulation families (used until those tasks
#: are registered in roska.envs, and alongside them afterwards)
SYNTHETIC_SPECS = {
    "shadow_hand": {
        "object_pos": FieldSpec((3,)),
        "object_rot": FieldSpec((4,)),
        "object_linvel": FieldSpec((3,)),
        "object_angvel": FieldSpec((3,)),
        "goal_pos": FieldSpec((3,)),
        "goal_rot": FieldSpec((4,)),
        "fingertip_pos": FieldSpec((5, 3)),
        "dof_pos": FieldSpec((24,)),
        "dof_vel": FieldSpec((24,)),
        "actions": FieldSpec((20,)),
        "progress_buf": FieldSpec((), dtype=torch.int64),
        "dt": FieldSpec((), kind="float"),
    },
    "franka_cabinet": {
        "franka_grasp_pos": FieldSpec((3,)),
        "franka_grasp_rot": FieldSpec((4,)),
        "drawer_grasp_pos": FieldSpec((3,)),
        "drawer_grasp_rot": FieldSpec((4,)),
        "franka_lfinger_pos": FieldSpec((3,)),
        "franka_rfinger_pos": FieldSpec((3,)),
        "cabinet_dof_pos": FieldSpec((4,)),
        "cabinet_dof_vel": FieldSpec((4,)),
        "dof_pos": FieldSpec((9,)),
        "dof_vel": FieldSpec((9,)),
        "actions": FieldSpec((9,)),
        "dt": FieldSpec((), kind="float"),
    },
}


def synthetic_state(spec, num_envs=6, seed=0):
    """Random reward-input state for ``spec`` (unit quaternions, small positions)."""
    g = torch.Generator().manual_seed(seed)
    out = {}
    for name, f in spec.items():
        if f.kind == "float":
            out[name] = 1.0 / 60.0
            continue
        shape = f.full_shape(num_envs)
        if f.dtype == torch.int64:
            out[name] = torch.randint(0, 100, shape, generator=g)
            continue
        x = 0.2 * torch.randn(shape, generator=g)
        if f.shape == (4,):
            x = x / x.norm(dim=-1, keepdim=True)
        out[name] = x
    return out


def extract_python(text):
    """The single fenced python block of a reply (the offline designer writes exactly one)."""
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1, f"expected one python block, got {len(blocks)}"
    return blocks[0]


def script_code(code, directory: Path):
    """``torch.jit.script`` the ``compute_reward`` of ``code``, loaded from a real file."""
    path = Path(directory) / f"reward_{next(_counter)}.py"
    path.write_text(code)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    params = list(inspect.signature(module.compute_reward).parameters)
    return torch.jit.script(module.compute_reward), params


def check_reward_runs(text, state, num_envs, directory):
    """Script a reply's code and run it on ``state``; assert finite ``[N]`` total and terms."""
    fn, params = script_code(extract_python(text), directory)
    total, terms = fn(*[state[p] for p in params])
    assert total.shape == (num_envs,)
    assert total.dtype == torch.float32
    assert torch.isfinite(total).all()
    assert len(terms) >= 1
    acc = torch.zeros(num_envs)
    for name, t in terms.items():
        assert t.shape == (num_envs,), name
        assert torch.isfinite(t).all(), name
        acc = acc + t
    torch.testing.assert_close(acc, total)
    return params, terms
