"""Tests of roska.reward.extract: which code an LLM reply yields."""

from __future__ import annotations

import ast

import pytest

from roska.reward.errors import NoCodeError, RewardSyntaxError, SignatureError
from roska.reward.extract import code_blocks, extract_code

REWARD = "def compute_reward(up_proj):\n    return up_proj, {}\n"


def _defs(code: str) -> list[str]:
    return [n.name for n in ast.parse(code).body if isinstance(n, ast.FunctionDef)]


@pytest.mark.parametrize("tag", ["python", "py", "Python3", "", "python title='reward.py'"])
def test_fence_tags(tag):
    assert extract_code(f"Text.\n```{tag}\n{REWARD}```\nMore text.") == REWARD


def test_tilde_and_indented_fences_and_crlf():
    assert extract_code(f"~~~python\n{REWARD}~~~\n") == REWARD
    indented = "1. The reward:\n\n   ```python\n   def compute_reward(up_proj):\n       return up_proj, {}\n   ```\n"
    assert extract_code(indented) == REWARD
    assert (
        extract_code(f"```python\r\n{REWARD.replace(chr(10), chr(13) + chr(10))}```\r\n") == REWARD
    )


def test_longer_fence_may_contain_a_shorter_one():
    reply = f"````python\n{REWARD}# ```\n````\n"
    assert extract_code(reply) == REWARD + "# ```\n"


def test_other_languages_are_not_code():
    blocks = code_blocks(f"```bash\nls\n```\n```python\n{REWARD}```\n")
    assert [b.lang for b in blocks] == ["bash", "python"]
    assert [b.is_python for b in blocks] == [False, True]
    with pytest.raises(NoCodeError, match="'json'"):
        extract_code('```json\n{"a": 1}\n```')


def test_no_fence_is_never_the_whole_text():
    with pytest.raises(NoCodeError, match="outside any code fence"):
        extract_code(REWARD)
    with pytest.raises(NoCodeError, match="no Python code block"):
        extract_code("Use the velocity.")
    with pytest.raises(NoCodeError):
        extract_code("```python\n\n```")  # an empty block


def test_unclosed_fence_runs_to_the_end():
    assert extract_code(f"Here:\n```python\n{REWARD}") == REWARD
    blocks = code_blocks(f"```python\n{REWARD}")
    assert not blocks[0].closed
    with pytest.raises(RewardSyntaxError, match="not closed") as info:
        extract_code("```python\ndef compute_reward(up_proj):\n    return (up_proj,\n")
    assert info.value.line == 2


def test_last_complete_definition_wins():
    reply = (
        "Draft:\n```python\ndef compute_reward(up_proj):\n    return up_proj, {'v': 1}\n```\n"
        "Final:\n```python\ndef compute_reward(heading_proj):\n    return heading_proj, {}\n```\n"
        "The signature to use:\n```python\ndef compute_reward(heading_proj):\n    ...\n```\n"
    )
    code = extract_code(reply)
    assert "heading_proj, {}" in code and "..." not in code


def test_broken_final_block_loses_to_a_complete_earlier_one():
    reply = f"```python\n{REWARD}```\n```python\ndef compute_reward(up_proj:\n```\n"
    assert extract_code(reply) == REWARD


def test_broken_reward_block_reports_its_syntax_error():
    reply = (
        "```python\ndef helper(x):\n    return x * 2, x\n```\n"
        "```python\ndef compute_reward(up_proj):\n    return helper(up_proj\n```\n"
    )
    with pytest.raises(RewardSyntaxError, match="never closed"):
        extract_code(reply)


def test_helpers_from_other_blocks():
    reply = (
        "```python\nimport torch\n\ndef scale(x: torch.Tensor) -> torch.Tensor:\n    return inner(x)\n\n"
        "def inner(x: torch.Tensor) -> torch.Tensor:\n    return x * 2.0\n\n"
        "def unused(x: torch.Tensor) -> torch.Tensor:\n    return x\n```\n"
        "```python\nfrom typing import Tuple, Dict\n\ndef compute_reward(up_proj: torch.Tensor):\n"
        "    s = scale(up_proj)\n    return s, {'s': s}\n```\n"
        "```python\nprint(compute_reward(torch.ones(3)))\ndef scale(x):\n    return -x\n```\n"
    )
    code = extract_code(reply)
    # imports first, then the helpers (transitively, in reply order), then the reward block
    assert _defs(code) == ["scale", "inner", "compute_reward"]
    assert code.index("import torch") < code.index("from typing") < code.index("def scale")
    assert "return -x" not in code  # never from a block that runs something
    assert "print" not in code


def test_helper_defined_in_the_reward_block_is_not_duplicated():
    reply = (
        "```python\ndef helper(x):\n    return x\n```\n"
        "```python\ndef helper(x):\n    return x + 1.0\n\ndef compute_reward(up_proj):\n"
        "    return helper(up_proj), {}\n```\n"
    )
    code = extract_code(reply)
    assert _defs(code) == ["helper", "compute_reward"] and "x + 1.0" in code


def test_reward_by_tuple_return_when_not_named():
    reply = (
        "```python\ndef helper(x):\n    return x * 2\n\ndef my_reward(up_proj):\n"
        "    return helper(up_proj), {}\n```\n"
    )
    assert _defs(extract_code(reply)) == ["helper", "my_reward"]
    two = (
        "```python\ndef a(x):\n    return x, {}\n```\n```python\ndef b(x):\n    return x, {}\n```\n"
    )
    with pytest.raises(SignatureError, match=r"several functions return a tuple \(a, b\)"):
        extract_code(two)
    assert "def a" in extract_code(two, function_name="a")


def test_code_without_reward():
    with pytest.raises(SignatureError, match="No code block defines a reward function"):
        extract_code("```python\nimport torch\nx = 1\n```")
