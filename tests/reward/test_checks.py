"""Tests of roska.reward.checks: static checks and signature."""

from __future__ import annotations

import pytest

from roska.reward.checks import (
    MAX_NESTING,
    RewardSignature,
    check_source,
    implicit_names,
    parse_source,
)
from roska.reward.errors import RewardError, RewardSyntaxError, SignatureError, UnsafeCodeError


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
        ("import torch.nn as nn\ndef f(x):\n    return nn.Linear", "`torch.nn.Linear` is not allowed"),
        ("from torch.nn import Linear", "`torch.nn.Linear` is not allowed"),
        ("import torch.nn as nn\ndef f(x):\n    return nn", "`torch.nn` is not allowed on its own"),
        ("from torch import _C", "private attribute '._C'"),
        ("import torch._dynamo", "private name"),
        ("from typing import *", "import *"),
        ("from . import x", "relative imports"),
        ("import torch as __builtins__", "'__builtins__' is not allowed (dunder)"),
        ("def f(x):\n    return x.untyped_storage()", "'.untyped_storage'"),
        ("def f(x):\n    return x._version", "private attribute '._version'"),
        ("def f(x):\n    return torch.cuda.is_available()", "`torch.cuda`"),
        ("def f(x):\n    return torch.distributed.is_available()", "`torch.distributed`"),
        ("def f(x):\n    return torch.backends.mkl.is_available()", "`torch.backends`"),
        ("def f(x):\n    return torch.from_file('a')", "`torch.from_file`"),
        ("def f(x):\n    return torch.FloatStorage", "`torch.FloatStorage`"),
        ("def f(x):\n    return torch.jit.fork(x)", "`torch.jit.fork` is not allowed"),
        ("def f(x):\n    return breakpoint()", "'breakpoint'"),
        ("def f(x):\n    return vars(x)", "'vars'"),
        ("def f(x):\n    nonlocal y\n    return x", "`nonlocal y`"),
        ("def __init__(x):\n    return x", "'__init__' is not allowed (dunder)"),
        ("def f(__x__):\n    return x", "parameter name '__x__'"),
        ("async def f(x):\n    return x", "async functions"),
        ("def f(x):\n    g = lambda a: 1\n    return x", "a lambda is not allowed"),
        ("x = [1, 2]", "found a list"),
        ("x.y = 1", "plain names only"),
        ("for i in range(3):\n    pass", "found a for loop"),
        ("with open('f') as f:\n    pass", "found a with statement"),
        ("try:\n    import os\nexcept ImportError:\n    pass", "found a try statement"),
        ("def f(x) -> print('hi'):\n    return x", "return annotation of 'f' must be a type"),
        ("@staticmethod\ndef f(x):\n    return x", "decorator `@staticmethod`"),
        # modules re-exported by allowed ones are followed to what they are
        ("def f(x):\n    return torch.os.system('id')", "`torch.os` is not allowed"),
        ("def f(x):\n    return torch.ctypes.CDLL('x')", "`torch.ctypes` is not allowed"),
        (
            "import torch.nn.functional as F\ndef f(x):\n    return F.torch.load('x')",
            "`torch.nn.functional.torch` is not allowed",
        ),
        (
            "import torch.nn.functional as F\ndef f(x):\n    return F.np.load('x')",
            "`torch.nn.functional.np` is not allowed",
        ),
        ("import typing\ndef f(x):\n    return typing.sys.modules", "`typing.sys` is not allowed"),
        ("from torch import os", "`torch.os` is not allowed"),
        ("from typing import sys as s", "`typing.sys` is not allowed"),
        ("import torch.os", "`torch.os` is not allowed"),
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
        check_source(
            reward(params="dof_limits_lower: float", body="return dof_limits_lower, {}"),
            humanoid_spec,
        )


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


# -- output -------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "body",
    [
        "print(up_proj)\nreturn up_proj, {}",
        "print('reward', up_proj.mean())\nreturn up_proj, {}",
        "p = print\nreturn up_proj, {}",
        "for i in range(2):\n    print(i)\nreturn up_proj, {}",
    ],
)
def test_print_is_refused(humanoid_spec, body):
    with pytest.raises(UnsafeCodeError) as info:
        check_source(reward(body=body), humanoid_spec)
    assert "'print'" in info.value.feedback and "must not print" in info.value.feedback


def test_print_as_a_name_of_ones_own_is_refused(humanoid_spec):
    code = "import torch\nfrom torch import tensor as print\n\n" + reward()
    with pytest.raises(UnsafeCodeError, match="the name 'print' is not allowed"):
        check_source(code, humanoid_spec)
    with pytest.raises(UnsafeCodeError, match="the name 'print' is not allowed"):
        check_source("def print(x):\n    return x\n\n" + reward(), humanoid_spec)


@pytest.mark.parametrize(
    "body, needle",
    [
        ("torch.ops.aten.print(up_proj)", "`torch.ops`"),
        ("torch.ops.prim.Print(up_proj)", "`torch.ops`"),
        ("torch.set_printoptions(precision=2)", "`torch.set_printoptions`"),
        ("torch._C._log_api_usage_once('x')", "private attribute '._C'"),
        ("typing.sys.stdout.write('x')", "`typing.sys` is not allowed"),
        ("torch.jit._logging.add_stat_value('x', 1)", "private attribute '._logging'"),
    ],
)
def test_other_output_paths_are_refused(humanoid_spec, body, needle):
    code = reward(body=f"{body}\nreturn up_proj, {{}}", header="import torch\nimport typing")
    with pytest.raises(UnsafeCodeError) as info:
        check_source(code, humanoid_spec)
    assert needle in info.value.feedback


# -- failures of the checks themselves ----------------------------------------------------------
def _long_sum(terms: int, field: str = "up_proj") -> str:
    return (
        "def compute_reward(" + field + ": torch.Tensor) -> "
        "Tuple[torch.Tensor, Dict[str, torch.Tensor]]:\n"
        "    t = " + " + ".join([field] * terms) + "\n    return t, {'t': t}\n"
    )


@pytest.mark.parametrize("terms", [1000, 5000])
def test_deeply_nested_expression_is_a_reward_error(ant_spec, terms):
    # 1000 terms overflowed the recursive walk of the checks, 5000 the parser's own stack
    with pytest.raises(RewardError) as info:
        check_source(_long_sum(terms, "heading_proj"), ant_spec)
    assert not isinstance(info.value, RecursionError)
    assert "nested too deeply" in info.value.feedback
    assert isinstance(info.value, UnsafeCodeError if terms == 1000 else RewardSyntaxError)


def test_nesting_limit(ant_spec):
    check_source(_long_sum(MAX_NESTING - 10, "heading_proj"), ant_spec)
    with pytest.raises(UnsafeCodeError, match=r"line 2: an expression is nested too deeply"):
        check_source(_long_sum(MAX_NESTING + 1, "heading_proj"), ant_spec)


@pytest.mark.parametrize(
    "target, exc, cls",
    [
        ("roska.reward.checks._Checker._name", KeyError("boom"), UnsafeCodeError),
        ("roska.reward.checks._annotation_path", TypeError("boom"), SignatureError),
        ("roska.reward.checks.ast.parse", MemoryError("boom"), RewardSyntaxError),
    ],
)
def test_unexpected_failure_of_a_check_is_a_reward_error(humanoid_spec, monkeypatch, target,
                                                          exc, cls):
    def broken(*args, **kwargs):
        raise exc

    monkeypatch.setattr(target, broken)
    with pytest.raises(cls) as info:
        check_source(reward(), humanoid_spec)
    assert type(exc).__name__ in info.value.feedback and "boom" in info.value.feedback


def test_recursion_error_inside_a_check_is_a_reward_error(humanoid_spec, monkeypatch):
    def broken(*args, **kwargs):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr("roska.reward.checks._Checker._name", broken)
    with pytest.raises(UnsafeCodeError, match="nested too deeply"):
        check_source(reward(), humanoid_spec)


# -- memory reached unchecked ---------------------------------------------------------------------
@pytest.mark.parametrize(
    "body, api",
    [
        # sparse tensors (indices unchecked)
        ("torch.sparse_coo_tensor(i, v, (3,))", "sparse_coo_tensor"),
        ("torch.sparse_csr_tensor(i, i, v, (3, 3))", "sparse_csr_tensor"),
        ("torch.sparse_csc_tensor(i, i, v, (3, 3))", "sparse_csc_tensor"),
        ("torch.sparse_bsr_tensor(i, i, v, (3, 3))", "sparse_bsr_tensor"),
        ("torch.sparse_bsc_tensor(i, i, v, (3, 3))", "sparse_bsc_tensor"),
        ("torch.sparse_compressed_tensor(i, i, v, (3, 3))", "sparse_compressed_tensor"),
        ("torch.sparse.mm(up_proj, up_proj)", "sparse"),
        ("torch.zeros(3, layout=torch.sparse_coo)", "sparse_coo"),
        ("up_proj.to_sparse()", "to_sparse"),
        ("up_proj.to_sparse_csr()", "to_sparse_csr"),
        ("up_proj.to_sparse_coo()", "to_sparse_coo"),
        ("up_proj.sparse_mask(up_proj)", "sparse_mask"),
        ("torch.hspmm(up_proj, up_proj)", "hspmm"),
        # arbitrary strides and offsets
        ("torch.as_strided(up_proj, (2,), (1,), 100)", "as_strided"),
        ("up_proj.as_strided((2,), (1,))", "as_strided"),
        ("up_proj.as_strided_((2,), (1,))", "as_strided_"),
        ("torch.as_strided_scatter(up_proj, up_proj, (2,), (1,))", "as_strided_scatter"),
        ("torch.Tensor.as_strided(up_proj, (2,), (1,))", "as_strided"),
        ("torch.empty_strided((2,), (0,))", "empty_strided"),
        ("up_proj.new_empty_strided((2,), (1,))", "new_empty_strided"),
        ("up_proj.clone().set_(up_proj)", "set_"),
        # resizing in place
        ("up_proj.clone().resize_(100)", "resize_"),
        ("up_proj.clone().resize_as_(up_proj)", "resize_as_"),
        # raw memory
        ("torch.frombuffer(b, dtype=torch.uint8)", "frombuffer"),
        ("torch.from_dlpack(up_proj)", "from_dlpack"),
        ("up_proj.data_ptr()", "data_ptr"),
        ("up_proj.storage()", "storage"),
        ("up_proj.untyped_storage()", "untyped_storage"),
        # unchecked lengths
        ("torch.segment_reduce(up_proj, 'sum', lengths=i, unsafe=True)", "segment_reduce"),
    ],
)
def test_unchecked_memory_apis_are_refused(humanoid_spec, body, api):
    with pytest.raises(UnsafeCodeError) as info:
        check_source(reward(body=f"x = {body}\nreturn up_proj, {{}}"), humanoid_spec)
    fb = info.value.feedback
    assert f"`torch.{api}` is not allowed: " in fb or f"'.{api}' is not allowed: " in fb
    assert any(w in fb for w in ("out of bounds", "raw memory", "uninitialised", "in-place"))


@pytest.mark.parametrize(
    "header, api",
    [
        ("import torch.sparse", "sparse"),
        ("import torch.sparse as S", "sparse"),
        ("from torch.sparse import mm", "sparse"),
        ("from torch import sparse_coo_tensor", "sparse_coo_tensor"),
        ("from torch import as_strided as view", "as_strided"),
        ("from torch import frombuffer", "frombuffer"),
        ("from torch import empty_strided", "empty_strided"),
    ],
)
def test_unchecked_memory_apis_are_refused_on_import(humanoid_spec, header, api):
    with pytest.raises(UnsafeCodeError) as info:
        check_source(reward(header="import torch\n" + header), humanoid_spec)
    assert f".{api}` is not allowed: " in info.value.feedback


@pytest.mark.parametrize(
    "body, needle",
    [
        ("torch._sparse_sum(up_proj)", "private attribute '._sparse_sum'"),
        ("torch._index_put_impl_(up_proj, [i], up_proj, False, True)", "private attribute"),
        ("torch._unsafe_index(up_proj, [i])", "private attribute"),
        ("torch.import_ir_module_from_buffer(a, b, c, d)", "`torch.import_ir_module_from_buffer`"),
        ("torch.fork(f, up_proj)", "`torch.fork`"),
    ],
)
def test_other_unchecked_paths_are_refused(humanoid_spec, body, needle):
    with pytest.raises(UnsafeCodeError) as info:
        check_source(reward(body=f"x = {body}\nreturn up_proj, {{}}"), humanoid_spec)
    assert needle in info.value.feedback


def test_dense_tensor_api_stays_allowed(humanoid_spec):
    body = (
        "a = torch.max(up_proj.unsqueeze(0), dim=0).values\n"
        "b = up_proj.contiguous().view(-1).stride()\n"
        "c = torch.zeros_like(up_proj) + up_proj.new_zeros(up_proj.shape)\n"
        "d = torch.zeros(3, dtype=torch.float32)\n"
        "return a + c, {'a': a}"
    )
    check_source(reward(body=body), humanoid_spec)


def test_the_allowlist_holds_nothing_of_the_refused_kinds():
    from roska.reward import allowlist

    names = {p.rsplit(".", 1)[1] for p in allowlist.PATHS} | allowlist.ATTRIBUTES
    assert not [n for n in names if n.endswith("_") or n.startswith("_")]  # in place, private
    refused = {"empty", "empty_like", "new_empty", "rand", "randn", "rand_like", "normal",
               "bernoulli", "multinomial", "save", "load", "manual_seed", "seed", "ops",
               "set_grad_enabled", "storage", "data_ptr", "as_strided", "from_file", "numpy"}
    assert not names & refused
    ops = allowlist.GRAPH_OPS
    for op in ("aten::save", "aten::empty", "aten::rand", "aten::normal", "aten::manual_seed",
               "aten::set_grad_enabled", "prim::Print", "prim::PythonOp", "aten::as_strided",
               "aten::set_", "prim::fork", "aten::bernoulli"):
        assert op not in ops, op
