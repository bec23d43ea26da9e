"""Tests of roska.reward.sandbox: static checks and signature."""

from __future__ import annotations

import pytest

from roska.reward.errors import RewardSyntaxError, SignatureError, UnsafeCodeError
from roska.reward.sandbox import RewardSignature, check_source, implicit_names, parse_source


def reward(
    body: str = "return up_proj, {}",
    params: str = "up_proj: torch.Tensor",
    header: str = "import torch",
) -> str:
    lines = "\n".join("    " + ln for ln in body.split("\n"))
    return f"{header}\n\ndef compute_reward({params}):\n{lines}\n"


def test_signature_returned(humanoid_spec):
    sig = check_source(reward(params="up_proj: torch.Tensor, dt: float, dof_pos"), humanoid_spec)
    assert sig == RewardSignature("compute_reward", ("up_proj", "dt", "dof_pos"), 3)


@pytest.mark.parametrize(
    "header, params",
    [
        ("import torch", "up_proj: torch.Tensor"),
        ("from torch import Tensor", "up_proj: Tensor"),
        ("import torch as th", "up_proj: th.Tensor"),
        ("import torch", "up_proj: 'torch.Tensor'"),
        ("", "up_proj: Tensor"),  # implicit
        ("", "up_proj"),  # unannotated tensor
    ],
)
def test_tensor_annotation_forms(humanoid_spec, header, params):
    check_source(reward(params=params, header=header), humanoid_spec)


@pytest.mark.parametrize(
    "code",
    [
        "import torch\nimport math\nimport typing\nfrom typing import Tuple, Dict, List, Optional\n"
        "from torch import Tensor\nimport torch.nn.functional as F\nfrom torch.nn import functional\n"
        "from math import pi, exp as e\n",
        '"""Docstring."""\nSCALE = 2.0\nNAMES = ("a", "b")\nNEG: float = -1.5\nA, B = 1, 2\n',
        "import torch\n@torch.jit.script\ndef f(x: torch.Tensor, k: float = 2.0, n: int = -1) -> torch.Tensor:\n    return x\n",
        "import torch as th\n@th.jit.script\ndef f(x):\n    return th.nn.functional.relu(x).clamp(min=0.0)\n",
        "def f(x):\n    for i in range(3):\n        x = x + float(i)\n    return [y for y in [x]][0]\n",
        "from typing import List\ndef f(x):\n    xs = torch.jit.annotate(List[torch.Tensor], [])\n"
        "    return torch.linalg.norm(x) + torch.special.expit(x)\n",
    ],
)
def test_allowed_code(humanoid_spec, code):
    check_source(code + "\n" + reward(), humanoid_spec)


@pytest.mark.parametrize(
    "code, needle",
    [
        ("import torch.nn", "`torch.nn` is not allowed"),
        ("from torch.nn import Linear", "`torch.nn` is not allowed"),
        ("from torch import jit", "`torch.jit` is not allowed"),
        ("from torch import _C", "private name"),
        ("import torch._dynamo", "private name"),
        ("from typing import *", "import *"),
        ("from . import x", "relative imports"),
        ("import torch as __builtins__", "alias '__builtins__'"),
        ("def f(x):\n    return x.untyped_storage()", "'.untyped_storage'"),
        ("def f(x):\n    return x._version", "private attribute '._version'"),
        ("def f(x):\n    return torch.cuda.is_available()", "`torch.cuda`"),
        ("def f(x):\n    return torch.distributed.is_available()", "`torch.distributed`"),
        ("def f(x):\n    return torch.backends.mkl.is_available()", "`torch.backends`"),
        ("def f(x):\n    return torch.from_file('a')", "`torch.from_file`"),
        ("def f(x):\n    return torch.FloatStorage", "`torch.FloatStorage`"),
        ("def f(x):\n    return torch.jit.fork(x)", "`torch.jit`"),
        ("def f(x):\n    return breakpoint()", "'breakpoint'"),
        ("def f(x):\n    return vars(x)", "'vars'"),
        ("def f(x):\n    nonlocal y\n    return x", "`nonlocal y`"),
        ("def __init__(x):\n    return x", "function name '__init__'"),
        ("def f(__x__):\n    return x", "parameter name '__x__'"),
        ("async def f(x):\n    return x", "async functions"),
        ("def f(x):\n    g = lambda __a__: 1\n    return x", "parameter name '__a__'"),
        ("x = [1, 2]", "found a list"),
        ("x.y = 1", "plain names only"),
        ("for i in range(3):\n    pass", "found a for loop"),
        ("with open('f') as f:\n    pass", "found a with statement"),
        ("try:\n    import os\nexcept ImportError:\n    pass", "found a try statement"),
        ("def f(x) -> print('hi'):\n    return x", "return annotation of 'f' must be a type"),
        ("@staticmethod\ndef f(x):\n    return x", "decorator `@staticmethod`"),
        # modules re-exported by allowed ones are followed to what they are
        ("def f(x):\n    return torch.os.system('id')", "`torch.os` is the module 'os'"),
        ("def f(x):\n    return torch.ctypes.CDLL('x')", "the module 'ctypes'"),
        (
            "import torch.nn.functional as F\ndef f(x):\n    return F.torch.load('x')",
            "`torch.load`",
        ),
        (
            "import torch.nn.functional as F\ndef f(x):\n    return F.np.load('x')",
            "the module 'numpy'",
        ),
        ("import typing\ndef f(x):\n    return typing.sys.modules", "the module 'sys'"),
        ("from torch import os", "the module 'os'"),
        ("from typing import sys as s", "the module 'sys'"),
        ("import torch.os", "the module 'os'"),
        ("def f(x):\n    return torch.hub.torch.zeros(1)", "`torch.hub`"),
    ],
)
def test_refused_code(humanoid_spec, code, needle):
    with pytest.raises(UnsafeCodeError) as info:
        check_source(code + "\n\n" + reward(), humanoid_spec)
    assert needle in info.value.feedback
    assert info.value.line == 1 or "\n" in code


def test_all_problems_reported_by_line(humanoid_spec):
    code = "import os\nimport torch\n\ndef compute_reward(up_proj):\n    eval('1')\n    return torch.load('x'), {}\n"
    with pytest.raises(UnsafeCodeError) as info:
        check_source(code, humanoid_spec)
    fb = info.value.feedback
    assert fb.index("line 1:") < fb.index("line 5:") < fb.index("line 6:")
    assert info.value.line == 1


def test_safety_before_signature(humanoid_spec):
    with pytest.raises(UnsafeCodeError):
        check_source(reward(params="bogus", body="return open('x'), {}"), humanoid_spec)


def test_syntax_error_details(humanoid_spec):
    with pytest.raises(RewardSyntaxError) as info:
        check_source("import torch\n\ndef compute_reward(x)\n    return x, {}\n", humanoid_spec)
    assert info.value.line == 3
    assert "line 3" in info.value.feedback and "def compute_reward(x)" in info.value.feedback
    with pytest.raises(RewardSyntaxError):
        parse_source("x = 1\0")


def test_signature_lists_every_problem(humanoid_spec):
    params = "up_proj: torch.Tensor, speed: torch.Tensor, dt: torch.Tensor, dof_pos: int"
    with pytest.raises(SignatureError) as info:
        check_source(reward(params=params), humanoid_spec)
    fb = info.value.feedback
    assert "'speed'" in fb and "`dt: float`" in fb and "`dof_pos: torch.Tensor` (found 'int')" in fb
    assert "Valid input names: actions," in fb and "velocity." in fb
    assert "task_score" not in fb.split("Valid input names:")[1]


def test_unbatched_field_described(humanoid_spec):
    with pytest.raises(SignatureError, match=r"is a tensor \[21\] in the environment"):
        check_source(reward(params="dof_limits_lower: float"), humanoid_spec)


def test_keyword_only_parameters_refused(humanoid_spec):
    with pytest.raises(SignatureError, match="keyword-only"):
        check_source(reward(params="*, up_proj: torch.Tensor"), humanoid_spec)


def test_missing_reward_function(humanoid_spec):
    with pytest.raises(SignatureError, match=r"functions found: helper"):
        check_source("def helper(x):\n    return x\n", humanoid_spec)
    with pytest.raises(SignatureError, match="defines no function"):
        check_source("X = 1\n", humanoid_spec)


def test_custom_function_name(humanoid_spec):
    code = reward().replace("compute_reward", "reward_fn")
    assert check_source(code, humanoid_spec).function_name == "reward_fn"  # the tuple rule
    assert check_source(code, humanoid_spec, function_name="reward_fn").arg_names == ("up_proj",)


def test_implicit_names():
    tree = parse_source(
        "import math\ndef f(x: Tensor) -> Tuple[Tensor, Dict[str, Tensor]]:\n    return torch.exp(x * math.pi), {}\n"
    )
    assert implicit_names(tree) == ["Dict", "Tensor", "Tuple", "torch"]
