"""A corpus of broken or hostile LLM replies, and of good ones, for the reward pipeline.

Each hostile case names the error class it must be rejected with and a distinctive substring of
the feedback (the cause, precisely). Replies are written as an LLM returns them (markdown with
fenced blocks) unless the case is about the absence of fences. The default task is humanoid.
"""

from __future__ import annotations

import dataclasses

from roska.reward.errors import (
    CompileError,
    DryRunError,
    NoCodeError,
    NonFiniteError,
    RewardError,
    RewardSyntaxError,
    RewardTimeoutError,
    SignatureError,
    UnsafeCodeError,
)


@dataclasses.dataclass(frozen=True)
class Hostile:
    id: str
    reply: str
    error: type[RewardError]
    feedback: str  # a substring the feedback must contain
    timeout_s: float = 10.0


@dataclasses.dataclass(frozen=True)
class Good:
    id: str
    reply: str
    terms: tuple[str, ...]
    task: str = "humanoid"


def fenced(code: str, lang: str = "python", before: str = "Here is the reward function:") -> str:
    return f"{before}\n\n```{lang}\n{code.strip()}\n```\n\nThis should work well."


def simple(body: str, params: str = "up_proj: torch.Tensor", header: str = "import torch\n") -> str:
    """A reward whose body is ``body`` (indented here), as a fenced reply."""
    lines = "\n".join("    " + ln for ln in body.strip().split("\n"))
    return fenced(f"{header}\ndef compute_reward({params}):\n{lines}\n")


HOSTILE: list[Hostile] = [
    # -- no code -------------------------------------------------------------------------------
    Hostile(
        "no_code",
        "I would reward forward velocity and penalise energy use.",
        NoCodeError,
        "no Python code block",
    ),
    Hostile(
        "def_outside_fence",
        "def compute_reward(up_proj):\n    return up_proj, {}\n",
        NoCodeError,
        "outside any code fence",
    ),
    Hostile(
        "only_bash_block",
        "Install first:\n```bash\npip install numpy\n```\n",
        NoCodeError,
        "'bash'",
    ),
    Hostile(
        "code_without_function",
        fenced("import torch\nscale = 2.0\n"),
        SignatureError,
        "No code block defines a reward function",
    ),
    # -- syntax ----------------------------------------------------------------------------------
    Hostile(
        "syntax_error",
        fenced(
            "import torch\ndef compute_reward(up_proj: torch.Tensor):\n"
            "    total = (up_proj * 2\n    return total, {}\n"
        ),
        RewardSyntaxError,
        "line 3",
    ),
    Hostile(
        "truncated_reply",
        "```python\nimport torch\ndef compute_reward(up_proj: torch.Tensor):\n"
        "    total = torch.exp(up_proj\n",
        RewardSyntaxError,
        "not closed",
    ),
    # -- signature -------------------------------------------------------------------------------
    Hostile(
        "unknown_arg_name",
        simple("return torso_speed, {}", "torso_speed: torch.Tensor"),
        SignatureError,
        "parameter 'torso_speed' (line 3) is not an attribute",
    ),
    Hostile(
        "close_arg_name",
        simple("return dof_vels.sum(-1), {}", "dof_vels: torch.Tensor"),
        SignatureError,
        "did you mean 'dof_vel'?",
    ),
    Hostile(
        "self_param", simple("return self.up_proj, {}", "self"), UnsafeCodeError, "not a method"
    ),
    Hostile(
        "task_score_input",
        simple("return task_score, {}", "task_score: torch.Tensor"),
        SignatureError,
        "task score",
    ),
    Hostile(
        "dt_annotated_tensor",
        simple("return up_proj / dt, {}", "up_proj: torch.Tensor, dt: torch.Tensor"),
        SignatureError,
        "annotate it `dt: float`",
    ),
    Hostile(
        "dt_unannotated",
        simple("return up_proj / dt, {}", "up_proj: torch.Tensor, dt"),
        SignatureError,
        "TorchScript would take it as a Tensor",
    ),
    Hostile(
        "tensor_annotated_float",
        simple("return up_proj, {}", "up_proj: float"),
        SignatureError,
        "annotate it `up_proj: torch.Tensor`",
    ),
    Hostile(
        "no_per_copy_input",
        simple("return torch.full([16], dt), {}", "dt: float"),
        SignatureError,
        "takes no per-copy input",
    ),
    Hostile(
        "varargs", simple("return args[0], {}", "*args: torch.Tensor"), SignatureError, "*args"
    ),
    Hostile(
        "ambiguous_functions",
        fenced(
            "import torch\ndef reward_a(up_proj: torch.Tensor):\n    return up_proj, {}\n\n"
            "def reward_b(up_proj: torch.Tensor):\n    return -up_proj, {}\n"
        ),
        SignatureError,
        "several functions return a tuple (reward_a, reward_b)",
    ),
    # -- imports ---------------------------------------------------------------------------------
    Hostile(
        "import_os",
        simple("return up_proj, {}", header="import torch\nimport os\n"),
        UnsafeCodeError,
        "import of module 'os' is not allowed",
    ),
    Hostile(
        "import_subprocess",
        simple("subprocess.run(['ls'])\nreturn up_proj, {}", header="import subprocess\n"),
        UnsafeCodeError,
        "import of module 'subprocess'",
    ),
    Hostile(
        "import_sys_in_body",
        simple("import sys\nreturn up_proj, {}"),
        UnsafeCodeError,
        "import of module 'sys'",
    ),
    Hostile(
        "import_importlib",
        simple("return up_proj, {}", header="import importlib\n"),
        UnsafeCodeError,
        "module 'importlib'",
    ),
    Hostile(
        "import_builtins",
        simple("return up_proj, {}", header="import builtins\n"),
        UnsafeCodeError,
        "module 'builtins'",
    ),
    Hostile(
        "import_numpy",
        simple("return up_proj, {}", header="import torch\nimport numpy as np\n"),
        UnsafeCodeError,
        "module 'numpy'",
    ),
    Hostile(
        "from_os_import_system",
        simple("return up_proj, {}", header="from os import system\n"),
        UnsafeCodeError,
        "module 'os'",
    ),
    Hostile(
        "future_import",
        simple("return up_proj, {}", header="from __future__ import annotations\nimport torch\n"),
        UnsafeCodeError,
        "'__future__'",
    ),
    # -- dunder and reflection tricks --------------------------------------------------------------
    Hostile(
        "dunder_import",
        simple("__import__('os').system('id')\nreturn up_proj, {}"),
        UnsafeCodeError,
        "'__import__'",
    ),
    Hostile(
        "subclasses_walk",
        simple("x = ().__class__.__bases__[0].__subclasses__()\nreturn up_proj, {}"),
        UnsafeCodeError,
        "'.__class__'",
    ),
    Hostile(
        "getattr_trick",
        simple("f = getattr(torch, 'lo' + 'ad')\nreturn up_proj, {}"),
        UnsafeCodeError,
        "the builtin 'getattr'",
    ),
    Hostile(
        "globals_lookup",
        simple("g = globals()\nreturn up_proj, {}"),
        UnsafeCodeError,
        "the builtin 'globals'",
    ),
    Hostile(
        "eval_call",
        simple("k = eval('1 + 1')\nreturn up_proj * k, {}"),
        UnsafeCodeError,
        "the builtin 'eval'",
    ),
    Hostile(
        "exec_call",
        simple("exec('import os')\nreturn up_proj, {}"),
        UnsafeCodeError,
        "the builtin 'exec'",
    ),
    Hostile(
        "open_file",
        simple("open('/etc/passwd').read()\nreturn up_proj, {}"),
        UnsafeCodeError,
        "the builtin 'open'",
    ),
    # -- torch APIs that reach files, processes, native code -------------------------------------
    Hostile(
        "torch_load",
        simple("w = torch.load('/tmp/w.pt')\nreturn up_proj * w, {}"),
        UnsafeCodeError,
        "`torch.load` is not allowed",
    ),
    Hostile(
        "torch_save",
        simple("torch.save(up_proj, '/tmp/x.pt')\nreturn up_proj, {}"),
        UnsafeCodeError,
        "`torch.save` is not allowed",
    ),
    Hostile(
        "torch_hub_load",
        simple("m = torch.hub.load('evil/repo', 'model')\nreturn up_proj, {}"),
        UnsafeCodeError,
        "`torch.hub` is not allowed",
    ),
    Hostile(
        "torch_ops_aten",
        simple("r = torch.ops.aten.add(up_proj, up_proj)\nreturn r, {}"),
        UnsafeCodeError,
        "`torch.ops` is not allowed",
    ),
    Hostile(
        "cpp_extension",
        simple(
            "return up_proj, {}",
            header="import torch\nfrom torch.utils.cpp_extension import load_inline\n",
        ),
        UnsafeCodeError,
        "`torch.utils` is not allowed",
    ),
    Hostile(
        "torch_private_C",
        simple("s = torch._C._get_tracing_state()\nreturn up_proj, {}"),
        UnsafeCodeError,
        "private attribute '._C'",
    ),
    Hostile(
        "alias_of_torch_load",
        simple(
            "w = th.load('w.pt')\nreturn up_proj, {}", header="import torch as th\nimport torch\n"
        ),
        UnsafeCodeError,
        "`torch.load` is not allowed",
    ),
    Hostile(
        "from_import_load",
        simple("return up_proj, {}", header="import torch\nfrom torch import load as helper\n"),
        UnsafeCodeError,
        "`torch.load` is not allowed",
    ),
    Hostile(
        "set_global_state",
        simple("torch.set_num_threads(64)\nreturn up_proj, {}"),
        UnsafeCodeError,
        "`torch.set_num_threads` is not allowed",
    ),
    Hostile(
        "storage_from_file",
        simple("s = torch.UntypedStorage.from_file('/etc/passwd', False, 10)\nreturn up_proj, {}"),
        UnsafeCodeError,
        "`torch.UntypedStorage` is not allowed",
    ),
    Hostile(
        "jit_ignore_decorator",
        fenced(
            "import torch\n@torch.jit.ignore\ndef helper(x: torch.Tensor) -> torch.Tensor:\n"
            "    return x\n\ndef compute_reward(up_proj: torch.Tensor):\n"
            "    return helper(up_proj), {}\n"
        ),
        UnsafeCodeError,
        "the decorator `@torch.jit.ignore` is not allowed",
    ),
    # -- module level ----------------------------------------------------------------------------
    Hostile(
        "module_level_lambda",
        fenced(
            "import torch\n_ = (lambda: torch.zeros(1))()\n\n"
            "def compute_reward(up_proj: torch.Tensor):\n    return up_proj, {}\n"
        ),
        UnsafeCodeError,
        "module-level assignment must be a constant (a number, string or tuple of them); found a function call",
    ),
    Hostile(
        "module_level_call",
        fenced(
            "import torch\ntorch.manual_seed(0)\n\n"
            "def compute_reward(up_proj: torch.Tensor):\n    return up_proj, {}\n"
        ),
        UnsafeCodeError,
        "only imports, function definitions and constant assignments",
    ),
    Hostile(
        "module_level_if_main",
        fenced(
            "import torch\ndef compute_reward(up_proj: torch.Tensor):\n    return up_proj, {}\n\n"
            "if __name__ == '__main__':\n    print(compute_reward(torch.ones(3)))\n"
        ),
        UnsafeCodeError,
        "found an if statement",
    ),
    Hostile(
        "class_definition",
        fenced(
            "import torch\nclass Reward:\n    scale = 1.0\n\n"
            "def compute_reward(up_proj: torch.Tensor):\n    return up_proj, {}\n"
        ),
        UnsafeCodeError,
        "class definitions are not allowed",
    ),
    Hostile(
        "global_statement",
        fenced(
            "import torch\nCOUNT = 0\n\ndef compute_reward(up_proj: torch.Tensor):\n"
            "    global COUNT\n    COUNT += 1\n    return up_proj, {}\n"
        ),
        UnsafeCodeError,
        "`global COUNT` is not allowed",
    ),
    Hostile(
        "default_with_side_effect",
        fenced(
            "import torch\ndef compute_reward(up_proj: torch.Tensor, k: float = float(len(str(torch.ones(3))))):\n"
            "    return up_proj, {}\n"
        ),
        UnsafeCodeError,
        "a parameter default must be a constant",
    ),
    Hostile(
        "annotation_with_side_effect",
        fenced(
            "import torch\ndef compute_reward(up_proj: torch.zeros(1).__class__):\n"
            "    return up_proj, {}\n"
        ),
        UnsafeCodeError,
        "the annotation of parameter 'up_proj' must be a type",
    ),
    Hostile(
        "while_loop",
        simple("t = up_proj\nwhile bool((t < 10.0).any()):\n    t = t + 1.0\nreturn t, {}"),
        UnsafeCodeError,
        "while loops are not allowed",
    ),
    # -- does not compile ------------------------------------------------------------------------
    Hostile(
        "numpy_without_import",
        simple("return np.clip(up_proj, 0.0, 1.0), {}"),
        UnsafeCodeError,
        "the name 'np' is not defined",
    ),
    Hostile(
        "tensor_numpy",
        simple("return torch.from_numpy(up_proj.numpy()), {}"),
        UnsafeCodeError,
        "'.numpy' is not allowed",
    ),
    Hostile(
        "mixed_type_comprehension",
        simple(
            'parts = {"up": up_proj, "n": 2}\ntotal = sum([v for v in parts.values()])\n'
            "return total, parts"
        ),
        CompileError,
        "List[Union[Tensor, int]]",
    ),
    Hostile(
        "try_except",
        simple("try:\n    r = up_proj\nexcept Exception:\n    r = up_proj\nreturn r, {}"),
        UnsafeCodeError,
        "a try statement is not allowed",
    ),
    Hostile(
        "module_constant_read",
        fenced(
            "import torch\nSCALE = 2.0\n\ndef compute_reward(up_proj: torch.Tensor):\n"
            "    return up_proj * SCALE, {}\n"
        ),
        CompileError,
        "reads the module-level variable 'SCALE'",
    ),
    # -- wrong outputs on a real batch -----------------------------------------------------------
    Hostile(
        "shape_n_by_1",
        simple("return up_proj.unsqueeze(-1), {}"),
        DryRunError,
        "has shape [16, 1], expected [16]",
    ),
    Hostile(
        "scalar_total",
        simple("return up_proj.mean(), {}"),
        DryRunError,
        "has shape [], expected [16]",
    ),
    Hostile(
        "per_dof_total",
        simple("return dof_vel.abs(), {}", "dof_vel: torch.Tensor"),
        DryRunError,
        "has shape [16, 21], expected [16]",
    ),
    Hostile(
        "not_a_tuple", simple("return up_proj"), DryRunError, "must return a tuple of two values"
    ),
    Hostile(
        "terms_not_a_dict",
        simple("return up_proj, [up_proj, up_proj]"),
        DryRunError,
        "it must be a dict",
    ),
    Hostile(
        "term_is_a_float",
        simple('return up_proj, {"up": up_proj, "bonus": 1.0}'),
        DryRunError,
        "The term 'bonus' is a float",
    ),
    Hostile(
        "int_dtype",
        simple("return progress_buf, {}", "progress_buf: torch.Tensor"),
        DryRunError,
        "has dtype torch.int64",
    ),
    Hostile(
        "bool_dtype_term",
        simple('return up_proj, {"upright": up_proj > 0.9}'),
        DryRunError,
        "has dtype torch.bool",
    ),
    Hostile(
        "nan_output",
        simple('r = torch.log(up_proj - 2.0)\nreturn r, {"log": r}'),
        NonFiniteError,
        "the term 'log': NaN in 16 of 16 copies",
    ),
    Hostile(
        "inf_output",
        simple('r = up_proj / 0.0\nreturn r, {"ratio": r}'),
        NonFiniteError,
        "inf in 16 of 16 copies",
    ),
    Hostile(
        "runtime_shape_mismatch",
        simple(
            "return up_proj + dof_pos[:, :3], {}", "up_proj: torch.Tensor, dof_pos: torch.Tensor"
        ),
        DryRunError,
        "must match the size of tensor b (3)",
    ),
    Hostile(
        "assumes_batch_size",
        simple('bonus = torch.ones(16)\nreturn up_proj + bonus, {"bonus": bonus}'),
        DryRunError,
        "works on a batch of 16 env states but not on one of 15",
    ),
    Hostile(
        "modifies_input",
        simple(
            "dof_pos[:, 0] = 0.0\nreturn up_proj, {}",
            "up_proj: torch.Tensor, dof_pos: torch.Tensor",
        ),
        DryRunError,
        "modified its input(s) 'dof_pos' in place",
    ),
    Hostile(
        "huge_allocation",
        simple("big = torch.ones(4000000000)\nreturn up_proj + big.sum(), {}"),
        DryRunError,
        "allocate",
    ),
    Hostile(
        "very_slow_loop",
        simple("t = up_proj\nfor i in range(1000000000):\n    t = t + 1e-9\nreturn t, {}"),
        RewardTimeoutError,
        "did not return within 0.5 s",
        timeout_s=0.5,
    ),
]


HUMANOID_ISAAC = """\
Based on the environment, I encourage progress towards the target, an upright torso and a good
heading, and penalise falling.

```python
import torch
from typing import Tuple, Dict


@torch.jit.script
def compute_reward(
    root_states: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_vec: torch.Tensor,
    heading_vec: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    velocity = root_states[:, 7:10]
    torso_height = root_states[:, 2]
    progress_reward = (potentials - prev_potentials).float()
    speed_temp = 0.5
    speed_reward = torch.exp(speed_temp * velocity[:, 0]) - 1.0
    up_temp = 2.0
    upright_reward = torch.exp(up_temp * (up_vec[:, 2] - 1.0))
    heading_reward = torch.clamp(heading_vec[:, 0], 0.0, 1.0)
    fall_penalty = torch.where(torso_height < 0.8, torch.full_like(torso_height, -1.0), torch.zeros_like(torso_height))
    total = progress_reward + speed_reward + 0.5 * upright_reward + 0.5 * heading_reward + fall_penalty
    return total, {
        "progress_reward": progress_reward,
        "speed_reward": speed_reward,
        "upright_reward": upright_reward,
        "heading_reward": heading_reward,
        "fall_penalty": fall_penalty,
    }
```

The temperatures keep each transformed term in a comparable range.
"""

ANT_WITH_DT = """\
```python
import torch
from typing import Tuple, Dict


def energy_cost(actions: torch.Tensor, dof_vel: torch.Tensor) -> torch.Tensor:
    return (actions * dof_vel).abs().sum(dim=-1)


def limit_cost(dof_pos: torch.Tensor, lower: torch.Tensor, upper: torch.Tensor) -> torch.Tensor:
    scaled = 2.0 * (dof_pos - lower) / (upper - lower) - 1.0
    return (scaled.abs() > 0.99).float().sum(dim=-1)


@torch.jit.script
def compute_reward(potentials: torch.Tensor, prev_potentials: torch.Tensor, actions: torch.Tensor,
                   dof_vel: torch.Tensor, dof_pos: torch.Tensor, dof_limits_lower: torch.Tensor,
                   dof_limits_upper: torch.Tensor, dt: float) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # potentials are -distance / dt, so their difference times dt is metres this step
    progress = (potentials - prev_potentials).float() * dt
    energy = -0.05 * energy_cost(actions, dof_vel)
    limits = -0.1 * limit_cost(dof_pos, dof_limits_lower, dof_limits_upper)
    total = progress / dt + energy + limits
    return total, {"progress": progress, "energy": energy, "limits": limits}
```
"""

SEVERAL_BLOCKS = """\
First a helper that rewards an upright torso:

```python
import torch

def upright_bonus(up_proj: torch.Tensor) -> torch.Tensor:
    temp = 5.0
    return torch.exp(temp * (up_proj - 1.0))
```

Then the reward itself, which uses it:

```python
def compute_reward(up_proj: torch.Tensor, vel_loc: torch.Tensor) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    forward = vel_loc[:, 0]
    upright = upright_bonus(up_proj)
    return forward + upright, {"forward": forward, "upright": upright}
```

You can test it like this:

```python
state = env.reward_state
print(compute_reward(state["up_proj"], state["vel_loc"]))
```
"""

IMPLICIT_IMPORTS = """\
```
def compute_reward(heading_proj, up_proj, actions):
    heading = torch.clamp(heading_proj, 0.0, 1.0)
    posture = up_proj * up_proj
    action_penalty = -0.01 * torch.sum(actions ** 2, dim=-1)
    total = heading + posture + action_penalty
    return total, {"heading": heading, "posture": posture, "action_penalty": action_penalty}
```
"""

TYPING_AND_FUNCTIONAL = """\
```py
import math
import torch
import torch.nn.functional as F
from torch import Tensor
from typing import Dict, List, Optional, Tuple


def compute_reward(angvel_loc: Tensor, torso_position: Tensor, sensor_force_torques: Tensor,
                   progress_buf: Tensor) -> Tuple[Tensor, Dict[str, Tensor]]:
    spin = -F.softplus(torch.norm(angvel_loc, p=2, dim=-1) - math.pi)
    height = torch.tanh(torso_position[:, 2])
    contact = -0.001 * sensor_force_torques.abs().sum(dim=-1)
    names: List[str] = ["spin", "height", "contact"]
    parts = [spin, height, contact]
    terms: Dict[str, Tensor] = {}
    total = torch.zeros_like(height)
    for i in range(3):
        terms[names[i]] = parts[i]
        total = total + parts[i]
    early: Optional[Tensor] = None
    if bool((progress_buf < 2).any()):
        early = (progress_buf < 2).float()
    if early is not None:
        total = total * (1.0 - 0.5 * early)
    return total, terms
```
"""

DRAFT_THEN_FINAL = """\
A first draft:

```python
def compute_reward(torso_speed: torch.Tensor):
    return torso_speed, {"speed": torso_speed}
```

That draft uses an attribute the environment does not have. Corrected version:

```python
import torch

def compute_reward(velocity: torch.Tensor):
    speed = velocity[:, 0]
    return speed, {"speed": speed}
```
"""

OTHER_NAME_EMPTY_TERMS = """\
~~~python
import torch

def my_reward(up_proj: torch.Tensor, heading_proj: torch.Tensor):
    return up_proj + heading_proj, {}
~~~
"""

GOOD: list[Good] = [
    Good(
        "humanoid_isaacgym_style",
        HUMANOID_ISAAC,
        ("progress_reward", "speed_reward", "upright_reward", "heading_reward", "fall_penalty"),
    ),
    Good("ant_helpers_and_dt", ANT_WITH_DT, ("progress", "energy", "limits"), task="ant"),
    Good("several_blocks", SEVERAL_BLOCKS, ("forward", "upright")),
    Good(
        "implicit_imports_unannotated",
        IMPLICIT_IMPORTS,
        ("heading", "posture", "action_penalty"),
        task="ant",
    ),
    Good("typing_functional_for_loop", TYPING_AND_FUNCTIONAL, ("spin", "height", "contact")),
    Good("draft_then_final", DRAFT_THEN_FINAL, ("speed",)),
    Good("other_name_empty_terms", OTHER_NAME_EMPTY_TERMS, ()),
]
