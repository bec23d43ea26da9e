"""Tests of roska.reward.compile: compiling from the string, the graph check, the dry run."""

from __future__ import annotations

import math
import sys
import threading
import time

import pytest
import torch

from roska.reward.checks import MAX_NESTING, parse_source
from roska.reward.compile import (
    CompiledReward,
    check_graph,
    compile_reward,
    dry_run,
    functions_of,
    script_function,
)
from roska.reward.errors import (
    CompileError,
    DryRunError,
    NonFiniteError,
    RewardTimeoutError,
    UnsafeCodeError,
)

from .conftest import NUM_ENVS

GOOD = """\
import torch
from typing import Tuple, Dict


def upright(up_proj: torch.Tensor) -> torch.Tensor:
    return up_proj * 2.0


@torch.jit.script
def compute_reward(up_proj: torch.Tensor, dt: float) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    u = upright(up_proj)
    c = torch.full_like(up_proj, dt)
    return u + c, {"upright": u, "dt": c}
"""

SLOW = """\
def compute_reward(up_proj: torch.Tensor):
    t = up_proj
    for i in range(1000000000):
        t = t + 1e-9
    return t, {}
"""


@pytest.fixture(scope="module")
def good(humanoid_spec, tmp_path_factory):
    return compile_reward(GOOD, humanoid_spec, tmp_path_factory.mktemp("good"), "good")


@pytest.fixture(scope="module")
def slow(humanoid_spec, tmp_path_factory):
    return compile_reward(SLOW, humanoid_spec, tmp_path_factory.mktemp("slow"), "slow")


def test_compiled_reward_fields(good):
    assert isinstance(good, CompiledReward)
    assert good.name == "good" and good.function_name == "compute_reward"
    assert good.arg_names == ("up_proj", "dt")
    assert good.float_args == frozenset({"dt"})
    assert good.batched_args == frozenset({"up_proj"})
    assert good.source == GOOD
    assert good.path.name == "good.py" and good.path.is_file()
    assert isinstance(good.fn, torch.jit.ScriptFunction)
    assert good.report is None


def test_the_record_is_the_checked_text_and_nothing_is_imported(good):
    assert good.path.read_text() == GOOD  # the decorator line too: it is never applied
    assert not any(m.startswith("roska_reward_") for m in sys.modules)
    assert not (good.path.parent / "__pycache__").exists()


def test_functions_of_runs_nothing_and_keeps_literal_defaults(tmp_path):
    marker = tmp_path / "ran"
    src = (
        f"open({str(marker)!r}, 'w').write('x')\n"
        f"def helper(x, k: float = 2.5, *, n: int = 3):\n    return x\n"
    )
    fns = functions_of(src, parse_source(src), "t")
    assert not marker.exists()
    assert fns["helper"].__defaults__ == (2.5,) and fns["helper"].__kwdefaults__ == {"n": 3}
    assert fns["helper"].__globals__["__builtins__"] == {}
    assert set(fns["helper"].__globals__) == {"__builtins__", "helper"}


def test_call_picks_args_from_state(good, humanoid_state):
    total, terms = good(humanoid_state)
    up = humanoid_state["up_proj"]
    torch.testing.assert_close(terms["upright"], up * 2.0)
    torch.testing.assert_close(total, up * 2.0 + humanoid_state["dt"])
    # A 0-d tensor given for a float field is converted.
    state = dict(humanoid_state, dt=torch.tensor(0.5))
    torch.testing.assert_close(good(state)[1]["dt"], torch.full_like(up, 0.5))
    with pytest.raises(KeyError, match="'up_proj'"):
        good({"dt": 0.1})


def test_script_function_is_torchscript():
    def f(x: torch.Tensor) -> torch.Tensor:
        return x + 1.0

    assert isinstance(script_function(f, {"torch": torch}.get), torch.jit.ScriptFunction)


def test_graph_check_refuses_an_operation_outside_the_allowlist():
    def saves(x: torch.Tensor) -> torch.Tensor:
        torch.ops.aten.save(x, "/nonexistent/never")  # not run: compiled only
        return x

    def prints(x: torch.Tensor) -> torch.Tensor:
        if bool(x.sum() > 0):
            print(x)  # in a nested block
        return x

    with pytest.raises(UnsafeCodeError, match="`aten::save`"):
        check_graph(torch.jit.script(saves), "saves")
    with pytest.raises(UnsafeCodeError, match="`prim::Print`"):
        check_graph(torch.jit.script(prints), "prints")
    check_graph(torch.jit.script(lambda_free_good), "good")


def lambda_free_good(x: torch.Tensor) -> torch.Tensor:
    return torch.nn.functional.normalize(x, dim=-1).clamp(min=0.0) + x.abs().sum(-1, keepdim=True)


def test_checks_run_before_any_file_is_written(humanoid_spec, tmp_path):
    code = "import os\ndef compute_reward(up_proj):\n    return up_proj, {}\n"
    with pytest.raises(UnsafeCodeError):
        compile_reward(code, humanoid_spec, tmp_path / "w", "bad")
    assert not (tmp_path / "w").exists()


def test_recompiling_a_name_uses_the_new_code(humanoid_spec, humanoid_state, tmp_path):
    # Same file name, same size: neither linecache nor a .pyc may serve the old source.
    a = compile_reward(
        "def compute_reward(up_proj):\n    return up_proj * 1.0, {}\n", humanoid_spec, tmp_path, "r"
    )
    b = compile_reward(
        "def compute_reward(up_proj):\n    return up_proj * 3.0, {}\n", humanoid_spec, tmp_path, "r"
    )
    up = humanoid_state["up_proj"]
    torch.testing.assert_close(a(humanoid_state)[0], up)
    torch.testing.assert_close(b(humanoid_state)[0], up * 3.0)


def test_bad_name_is_a_value_error(humanoid_spec, tmp_path):
    with pytest.raises(ValueError, match="plain file stem"):
        compile_reward(GOOD, humanoid_spec, tmp_path, "../escape")


def test_compile_errors_name_the_line(humanoid_spec, tmp_path):
    code = "def compute_reward(up_proj):\n    x = up_proj\n    return x + 'a', {}\n"
    with pytest.raises(CompileError) as info:
        compile_reward(code, humanoid_spec, tmp_path, "c")
    assert info.value.line == 3
    assert str(tmp_path) not in info.value.feedback  # paths shortened to the file name
    assert 'File "c.py", line 3' in info.value.feedback


def test_an_undefined_annotation_is_refused_before_compiling(humanoid_spec, tmp_path):
    code = (
        "import torch\n\ndef helper(x: Foo):\n    return x\n\n"
        "def compute_reward(up_proj):\n    return up_proj, {}\n"
    )
    with pytest.raises(UnsafeCodeError, match="line 3: the annotation of parameter 'x' names `Foo`"):
        compile_reward(code, humanoid_spec, tmp_path, "c")


def test_dry_run_report(good, humanoid_state):
    report = dry_run(good, humanoid_state, NUM_ENVS)
    assert report.num_envs == NUM_ENVS
    assert report.term_names == ["upright", "dt"]
    up = humanoid_state["up_proj"].double() * 2.0
    s = report.terms["upright"]
    assert s.mean == pytest.approx(float(up.mean()))
    assert s.min == pytest.approx(float(up.min())) and s.max == pytest.approx(float(up.max()))
    assert report.terms["dt"].min == pytest.approx(humanoid_state["dt"])
    assert 0.0 < report.elapsed_s < 10.0


def test_dry_run_leaves_the_state_alone(humanoid_spec, humanoid_state, tmp_path):
    # x += y on a tensor is in place in TorchScript: the dry run sees the input change
    code = "def compute_reward(up_proj):\n    up_proj += 1.0\n    return up_proj, {}\n"
    reward = compile_reward(code, humanoid_spec, tmp_path, "m")
    before = humanoid_state["up_proj"].clone()
    for isolation in ("process", "thread"):
        with pytest.raises(DryRunError, match="'up_proj' in place"):
            dry_run(reward, humanoid_state, NUM_ENVS, isolation=isolation)
    assert torch.equal(humanoid_state["up_proj"], before)


def test_dry_run_in_a_thread(good, humanoid_spec, humanoid_state, tmp_path):
    assert dry_run(good, humanoid_state, NUM_ENVS, isolation="thread").term_names == [
        "upright",
        "dt",
    ]
    code = "def compute_reward(up_proj):\n    r = up_proj / 0.0\n    return r, {}\n"
    reward = compile_reward(code, humanoid_spec, tmp_path, "inf")
    with pytest.raises(NonFiniteError, match="inf in 16 of 16"):
        dry_run(reward, humanoid_state, NUM_ENVS, isolation="thread")
    with pytest.raises(ValueError, match="isolation"):
        dry_run(good, humanoid_state, NUM_ENVS, isolation="subinterpreter")


def test_process_timeout_kills_the_call(slow, humanoid_state):
    t0 = time.monotonic()
    with pytest.raises(RewardTimeoutError, match="within 0.3 s") as info:
        dry_run(slow, humanoid_state, NUM_ENVS, timeout_s=0.3, isolation="process")
    assert time.monotonic() - t0 < 5.0
    assert "may still be running" not in info.value.feedback


def test_thread_timeout_says_it_cannot_stop_the_call(humanoid_spec, humanoid_state, tmp_path):
    # Some tenths of a second of work, so the abandoned thread ends soon.
    code = (
        "def compute_reward(up_proj):\n    t = up_proj\n    for i in range(100000):\n"
        "        t = t + 1e-9\n    return t, {}\n"
    )
    reward = compile_reward(code, humanoid_spec, tmp_path, "slowish")
    with pytest.raises(RewardTimeoutError, match="may still be running"):
        dry_run(reward, humanoid_state, NUM_ENVS, timeout_s=0.01, isolation="thread")
    # The abandoned call is still running; let it end before the interpreter does.
    left = [t for t in threading.enumerate() if t.name == "roska-reward-dry-run"]
    assert left
    for t in left:
        t.join(60)


def test_dry_run_of_a_plain_reward_function(humanoid_state):
    class Plain:
        name = "plain"

        def __call__(self, state):
            up = state["up_proj"]
            return up, {"up": up, "log": torch.log(up - 5.0)}

    with pytest.raises(NonFiniteError, match="the term 'log'"):
        dry_run(Plain(), humanoid_state, NUM_ENVS)

    class Raises(Plain):
        def __call__(self, state):
            raise ValueError("boom")

    with pytest.raises(DryRunError, match="raised ValueError .* boom"):
        dry_run(Raises(), humanoid_state, NUM_ENVS)


def test_a_crash_of_the_child_is_reported(humanoid_state):
    import os
    import signal

    class Crashes:
        name = "crash"

        def __call__(self, state):
            os.kill(os.getpid(), signal.SIGSEGV)

    with pytest.raises(DryRunError, match="crashed the process running it .SIGSEGV"):
        dry_run(Crashes(), humanoid_state, NUM_ENVS, isolation="process")


def test_wrong_batch_size(good, humanoid_state):
    with pytest.raises(DryRunError, match=r"shape \[16\], expected \[8\]"):
        dry_run(good, humanoid_state, 8)
    assert math.isfinite(dry_run(good, humanoid_state, NUM_ENVS).total.mean)


# -- RecursionError anywhere in compiling or dry-running is a RewardError ------------------------
def test_long_but_accepted_sum_compiles(ant_spec, ant_state, tmp_path):
    # just under the nesting limit of the checks, well within TorchScript's own stack
    terms = " + ".join(["heading_proj"] * (MAX_NESTING - 10))
    code = f"def compute_reward(heading_proj):\n    t = {terms}\n    return t, {{'t': t}}\n"
    rew = compile_reward(code, ant_spec, tmp_path, "long")
    assert dry_run(rew, ant_state, NUM_ENVS).term_names == ["t"]


def test_recursion_in_torchscript_is_a_compile_error(humanoid_spec, tmp_path, monkeypatch):
    def too_deep(fn, resolve):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr("roska.reward.compile.script_function", too_deep)
    with pytest.raises(CompileError, match="TorchScript could not compile .* nested too deeply"):
        compile_reward(GOOD, humanoid_spec, tmp_path, "deep")


def test_recursion_anywhere_in_compiling_is_a_compile_error(humanoid_spec, tmp_path, monkeypatch):
    def too_deep(*args, **kwargs):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr("roska.reward.compile.functions_of", too_deep)
    with pytest.raises(CompileError, match="Compiling the code failed: .*nested too deeply"):
        compile_reward(GOOD, humanoid_spec, tmp_path, "deep")


@pytest.mark.parametrize("isolation", ["process", "thread"])
def test_a_recursing_reward_is_a_dry_run_error(humanoid_state, isolation):
    class Recurses:
        name = "recurses"

        def __call__(self, state):
            return self(state)

    with pytest.raises(DryRunError, match="raised RecursionError .* recursed or nested too deeply"):
        dry_run(Recurses(), humanoid_state, NUM_ENVS, isolation=isolation)


@pytest.mark.parametrize("isolation", ["process", "thread"])
def test_recursion_while_checking_the_output_is_a_dry_run_error(
    good, humanoid_state, monkeypatch, isolation
):
    def too_deep(out, n):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr("roska.reward.compile._checked_output", too_deep)
    with pytest.raises(DryRunError, match="nested too deeply"):
        dry_run(good, humanoid_state, NUM_ENVS, isolation=isolation)


def test_the_second_call_gets_copies_of_the_shared_tensors_too(humanoid_spec, humanoid_state,
                                                               tmp_path):
    # writes into a non-batched input only on the smaller batch of the second call
    code = (
        "def compute_reward(up_proj, dof_limits_lower):\n"
        "    if up_proj.shape[0] < 16:\n"
        "        dof_limits_lower += 1.0\n"
        "    return up_proj * 1.0, {}\n"
    )
    reward = compile_reward(code, humanoid_spec, tmp_path, "shared")
    before = humanoid_state["dof_limits_lower"].clone()
    dry_run(reward, humanoid_state, NUM_ENVS, isolation="thread")  # in this process
    assert torch.equal(humanoid_state["dof_limits_lower"], before)
