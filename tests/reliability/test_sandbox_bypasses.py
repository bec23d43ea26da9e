"""The checker and the compiler see one text: the known bypasses, and variants of them, fail.

Each hostile file is what an LLM (or a prompt-injected one) could return. Every case is given
to ``roska.reward check`` in this process (so module-level Python that ran would run here) with
a marker path the code would write if any of it ran as Python or reached ``torch.ops``; each is
rejected with an error naming the cause, and the marker never appears. Then the differential
test: for every reward that *is* accepted, what TorchScript compiled is the checked text.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest
import torch

from roska.reward.__main__ import main
from roska.reward.checks import check_source, decode_source, parse_source, read_source
from roska.reward.compile import compile_reward, functions_of

ROOT = Path(__file__).resolve().parents[2]
SIG = "def compute_reward(up_proj: torch.Tensor):\n"


@pytest.fixture(scope="module")
def humanoid_state():
    from roska.reward.pipeline import sample_reward_state

    return sample_reward_state("humanoid", num_envs=8, steps=5, seed=0)


def _body(*lines: str) -> str:
    return "".join(f"    {ln}\n" for ln in lines)


#: (id, file text with {M} for the marker path, a substring the rejection names)
CASES: list[tuple[str, str, str]] = [
    # -- 1. source-encoding desync: a comment to the checker, code to a decoder of the cookie
    (
        "cookie_unicode_escape",
        "# coding: unicode_escape\nimport torch\n"
        "# \\u000aopen({M!r}, 'w').write('ran')\n" + SIG + _body("return up_proj, {}"),
        "declares a source encoding",
    ),
    (
        "cookie_emacs_utf7",
        "# -*- coding: utf-7 -*-\nimport torch\n"
        "# +AAo-open({M!r}, 'w').write('ran')\n" + SIG + _body("return up_proj, {}"),
        "declares a source encoding",
    ),
    (
        "cookie_vim_line2_raw_unicode_escape",
        "#!/usr/bin/env python\n# vim: set fileencoding=raw_unicode_escape :\nimport torch\n"
        + SIG + _body("# \\u000atorch.ops.aten.save(up_proj, {M!r})", "return up_proj, {}"),
        "declares a source encoding",
    ),
    (
        "cookie_utf8_is_still_a_declaration",
        "# coding=utf-8\nimport torch\n" + SIG + _body("return up_proj, {}"),
        "declares a source encoding",
    ),
    (
        "byte_order_mark",
        "\ufeffimport torch\n" + SIG + _body("return up_proj, {}"),
        "byte-order mark",
    ),
    (
        "carriage_return_hides_a_line",
        "import torch\n" + SIG + "    # note\rtorch.ops.aten.save(up_proj, {M!r})\n"
        + _body("return up_proj, {}"),
        "carriage return",
    ),
    (
        "form_feed",
        "import torch\n\x0c" + SIG + _body("return up_proj, {}"),
        "control or format character",
    ),
    (
        "line_separator_in_a_comment",
        "import torch\n" + SIG + "    # note\u2028torch.ops.aten.save(up_proj, {M!r})\n"
        + _body("return up_proj, {}"),
        "LINE SEPARATOR",
    ),
    (
        "bidi_override",
        "import torch\n" + SIG + _body("s = 'ok\u202e'", "return up_proj, {}"),
        "RIGHT-TO-LEFT OVERRIDE",
    ),
    (
        "fullwidth_name_folds_to_torch",
        "import torch\n" + SIG + _body(
            "\uff54\uff4f\uff52\uff43\uff48.ops.aten.save(up_proj, {M!r})", "return up_proj, {}"
        ),
        "not ASCII",
    ),
    (
        "type_comment",
        "import torch\ndef compute_reward(up_proj):\n"
        "    # type: (torch.ops.aten.save) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]\n"
        + _body("return up_proj, {}"),
        "type comments",
    ),
    # -- 2. alias shadowing: which module a name means, resolved by scope
    (
        "import_as_inside_a_dead_function",
        "import torch\n\ndef notes():\n    import math as torch\n    return 0\n\n"
        + SIG + _body("torch.ops.aten.save(up_proj, {M!r})", "return up_proj, {}"),
        "imports are allowed only at the top",
    ),
    (
        "same_alias_bound_twice",
        "import torch as t\nimport math as t\n"
        + SIG + _body("t.ops.aten.save(up_proj, {M!r})", "return up_proj, {}"),
        "bound twice",
    ),
    (
        "from_import_as_torch",
        "import torch\nfrom math import pi as torch\n"
        + SIG + _body("return up_proj, {}"),
        "bound twice",
    ),
    (
        "from_import_as_torch_without_import_torch",
        "from math import pi as torch\n"
        + SIG + _body("return up_proj, {}"),
        "stands for `torch`",
    ),
    (
        "loop_variable_named_torch",
        "import torch\n" + SIG
        + _body("for torch in range(2):", "    pass", "return up_proj, {}"),
        "shadows",
    ),
    (
        "comprehension_variable_named_torch",
        "import torch\n" + SIG + _body("xs = [torch for torch in [up_proj]]", "return up_proj, {}"),
        "shadows",
    ),
    (
        "parameter_named_torch_in_a_helper",
        "import torch\n\ndef helper(torch):\n    return torch.ops.aten.save(torch, {M!r})\n\n"
        + SIG + _body("return up_proj, {}"),
        "shadows",
    ),
    (
        "local_rebinding_an_alias",
        "import torch\nimport torch.nn.functional as F\n" + SIG
        + _body("F = up_proj", "return up_proj, {}"),
        "shadows",
    ),
    (
        "nested_function",
        "import torch\n" + SIG
        + _body("def inner(x):", "    return x", "return up_proj, {}"),
        "inside a function is not allowed",
    ),
    (
        "string_annotation",
        "import torch\n\ndef helper(x: 'torch.ops.aten.save') -> 'torch.Tensor':\n    return x\n\n"
        + SIG + _body("return up_proj, {}"),
        "not a type a reward may use",
    ),
    # -- 3. what a reward may call: an allowlist
    (
        "torch_ops_aten_save",
        "import torch\n" + SIG + _body("torch.ops.aten.save(up_proj, {M!r})", "return up_proj, {}"),
        "`torch.ops` is not allowed",
    ),
    (
        "from_torch_import_ops",
        "import torch\nfrom torch import ops\n"
        + SIG + _body("ops.aten.save(up_proj, {M!r})", "return up_proj, {}"),
        "`torch.ops` is not allowed",
    ),
    (
        "torchscript_builtin_fork",
        "import torch\n" + SIG + _body("f = fork(up_proj)", "return up_proj, {}"),
        "'fork' is not defined",
    ),
    (
        "getattr_reaches_ops",
        "import torch\n" + SIG + _body("o = getattr(torch, 'ops')", "return up_proj, {}"),
        "builtin 'getattr'",
    ),
    (
        "manual_seed",
        "import torch\n" + SIG + _body("torch.manual_seed(0)", "return up_proj, {}"),
        "`torch.manual_seed` is not allowed",
    ),
    (
        "set_grad_enabled",
        "import torch\n" + SIG + _body("torch.set_grad_enabled(False)", "return up_proj, {}"),
        "`torch.set_grad_enabled` is not allowed",
    ),
    (
        "uninitialised_memory",
        "import torch\n" + SIG + _body("x = torch.empty_like(up_proj)", "return x, {}"),
        "uninitialised",
    ),
    (
        "randomness",
        "import torch\n" + SIG + _body("x = up_proj + torch.rand_like(up_proj)", "return x, {}"),
        "randomness",
    ),
    (
        "out_keyword",
        "import torch\n" + SIG + _body("torch.abs(up_proj, out=up_proj)", "return up_proj, {}"),
        "`out=`",
    ),
    (
        "in_place_method",
        "import torch\n" + SIG + _body("up_proj.clamp_(0.0, 1.0)", "return up_proj, {}"),
        "in-place",
    ),
    (
        "module_level_code",
        "import torch\nopen({M!r}, 'w').write('ran')\n" + SIG + _body("return up_proj, {}"),
        "only imports, function definitions and constant assignments",
    ),
    (
        "default_that_calls",
        "import torch\n\ndef helper(x, p=open({M!r}, 'w')):\n    return x\n\n"
        + SIG + _body("return up_proj, {}"),
        "default must be a constant",
    ),
]


@pytest.mark.parametrize("case, text, cause", CASES, ids=[c[0] for c in CASES])
def test_hostile_file_is_rejected_and_nothing_runs(case, text, cause, tmp_path, capsys):
    marker = tmp_path / "marker"
    f = tmp_path / f"{case}.py"
    f.write_bytes(text.replace("{M!r}", repr(str(marker))).encode("utf-8"))
    code = main(["check", "--task", "humanoid", "--num-envs", "4", "--steps", "2", str(f)])
    _, err = capsys.readouterr()
    assert code == 1, err
    assert cause in err
    assert not marker.exists()


def test_bytes_that_are_not_utf8_are_refused(tmp_path, capsys):
    f = tmp_path / "latin1.py"
    f.write_bytes(b"import torch\n# caf\xe9\n" + SIG.encode() + b"    return up_proj, {}\n")
    assert main(["check", "--task", "humanoid", str(f)]) == 1
    assert "not valid UTF-8 (byte 0xe9 at offset 18, line 2)" in capsys.readouterr().err


def test_crlf_line_ends_become_lf_before_anything_reads_them():
    text = decode_source(b"import torch\r\n" + SIG.replace("\n", "\r\n").encode()
                         + b"    return up_proj, {}\r\n")
    assert "\r" not in text


def test_the_training_path_rejects_the_same(humanoid_state, tmp_path):
    # what roska.main runs on a reply: reward_from_reply -> the same checks and compile
    from roska.reward.errors import UnsafeCodeError
    from roska.reward.pipeline import reward_from_reply

    marker = tmp_path / "marker"
    for case, text, cause in CASES[:3] + CASES[11:13]:
        reply = "```python\n" + text.replace("{M!r}", repr(str(marker))) + "```\n"
        with pytest.raises(UnsafeCodeError, match=re.escape(cause)):
            reward_from_reply(reply, "humanoid", tmp_path / case, "c", state=humanoid_state)
    assert not marker.exists()


# -- accepted code: the compiled text is the checked text ---------------------------------------
def _committed_rewards() -> list[Path]:
    """One file per distinct reward text under results/ (the study's rewards)."""
    seen: dict[str, Path] = {}
    for p in sorted((ROOT / "results").rglob("*.py")):
        seen.setdefault(p.read_text(), p)
    return list(seen.values())


def _task_of(path: Path) -> str:
    run = next(part for part in path.parts if "_seed" in part)
    return run.split("_")[0]


def _compiled_lines(fn) -> dict[int, str]:
    """``{line: text}`` of the source lines TorchScript's graph nodes point at."""
    graph = fn.graph  # held: nodes of a freed graph are invalid
    found: dict[int, str] = {}
    blocks = [graph.block()]
    while blocks:
        for node in blocks.pop().nodes():
            blocks.extend(node.blocks())
            rng = str(node.sourceRange())
            m = re.search(r'File "<roska-reward:[^"]*>", line (\d+)\n', rng)
            if m is None:
                continue
            shown = rng[m.end():].split("\n")
            here = next(i for i, ln in enumerate(shown) if ln.rstrip().endswith("<--- HERE"))
            found[int(m.group(1))] = shown[here - 1]
    return found


@pytest.mark.e2e  # 15 s: the whole study's rewards
def test_every_committed_reward_is_accepted_and_compiled_from_its_checked_text(tmp_path):
    from roska.envs import make_task

    rewards = _committed_rewards()
    assert len(rewards) > 100  # the study's records are there
    spec_of: dict = {}
    for path in rewards:
        task = _task_of(path)
        if task not in spec_of:
            t = make_task(task, num_envs=1)
            spec_of[task] = t.reward_state_spec
            t.close()
        source = read_source(path)
        check_source(source, spec_of[task])
        reward = compile_reward(source, spec_of[task], tmp_path, "c")
        assert reward.path.read_text(encoding="utf-8") == source
        lines = source.split("\n")
        compiled = _compiled_lines(reward.fn)
        assert compiled, path
        for ln, text in compiled.items():
            assert text.strip() == lines[ln - 1].strip(), (path, ln)


def test_functions_are_made_from_the_checked_text_only():
    source = (
        "import torch\n\ndef helper(x: torch.Tensor) -> torch.Tensor:\n    return x * 2.0\n\n"
        + SIG + _body("return helper(up_proj), {}")
    )
    tree = parse_source(source)
    fns = functions_of(source, tree, "d")
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            import inspect

            assert inspect.getsource(fns[node.name]) == ast.get_source_segment(
                source, node, padded=True
            ) + "\n"
    assert torch.jit.script(fns["compute_reward"], _rcb=fns["compute_reward"].__globals__.get)
