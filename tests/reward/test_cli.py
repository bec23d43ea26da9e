"""Tests of ``python -m roska.reward check``."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from roska.reward.__main__ import is_reply, main

from .hostile_replies import HUMANOID_ISAAC

CODE = """\
import torch

def compute_reward(up_proj: torch.Tensor, heading_proj: torch.Tensor, dt: float):
    upright = up_proj * 2.0
    heading = heading_proj / dt
    return upright + heading, {"upright": upright, "heading": heading}
"""


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_accepts_a_python_file(tmp_path, capsys):
    f = tmp_path / "reward.py"
    f.write_text(CODE)
    code, out, err = _run(
        ["check", "--task", "humanoid", "--num-envs", "4", "--steps", "3", str(f)], capsys
    )
    assert code == 0, err
    assert "accepted: compute_reward(up_proj, heading_proj, dt)" in out
    lines = out.splitlines()
    header = next(i for i, ln in enumerate(lines) if ln.split() == ["term", "mean", "min", "max"])
    rows = [ln.split()[0] for ln in lines[header + 1 :]]
    assert rows == ["upright", "heading", "(total)"]
    assert "4 copies after 3 random steps" in out
    assert not list(tmp_path.glob("*_checked.py"))  # a temporary workdir by default


def test_accepts_a_raw_reply_and_keeps_files_with_out(tmp_path, capsys):
    f = tmp_path / "reply.md"
    f.write_text(HUMANOID_ISAAC)
    out_dir = tmp_path / "run"
    code, out, err = _run(["check", "--task", "humanoid", "--out", str(out_dir), str(f)], capsys)
    assert code == 0, err
    assert "progress_reward" in out and "fall_penalty" in out
    assert (out_dir / "reply.py").is_file() and (out_dir / "reply.reply.md").is_file()
    assert f"checked code: {out_dir / 'reply.py'}" in out


def test_out_never_overwrites_the_checked_file(tmp_path, capsys):
    f = tmp_path / "mine.py"
    f.write_text(CODE)
    code, _, err = _run(["check", "--task", "ant", "--out", str(tmp_path), str(f)], capsys)
    assert code == 0, err
    assert f.read_text() == CODE and (tmp_path / "mine_checked.py").is_file()


def test_rejection_prints_feedback_and_exits_1(tmp_path, capsys):
    f = tmp_path / "bad.txt"
    f.write_text(
        "```python\nimport os\ndef compute_reward(up_proj):\n    return up_proj, {}\n```\n"
    )
    code, out, err = _run(["check", "--task", "ant", str(f)], capsys)
    assert code == 1
    assert out == ""
    assert "rejected (UnsafeCodeError, at the static check step)" in err
    assert "import of module 'os' is not allowed" in err


def test_wrong_inputs_for_the_task(tmp_path, capsys):
    f = tmp_path / "r.py"
    f.write_text("def compute_reward(cube_pos):\n    return cube_pos, {}\n")
    code, _, err = _run(["check", "--task", "ant", str(f)], capsys)
    assert code == 1 and "'cube_pos'" in err and "Valid input names" in err


def test_stdin(monkeypatch, capsys):
    import io

    stdin = io.TextIOWrapper(io.BytesIO(f"```python\n{CODE}```\n".encode()))
    monkeypatch.setattr(sys, "stdin", stdin)
    code, out, _ = _run(["check", "--task", "ant", "-"], capsys)
    assert code == 0 and "accepted" in out


def test_usage_errors_exit_2(tmp_path, capsys):
    f = tmp_path / "r.py"
    f.write_text(CODE)
    code, _, err = _run(["check", "--task", "no_such_task", str(f)], capsys)
    assert code == 2 and "unknown task 'no_such_task'" in err
    code, _, err = _run(["check", "--task", "ant", str(tmp_path / "missing.py")], capsys)
    assert code == 2 and "no such file" in err
    code, _, err = _run(["check", "--task", "ant", "--num-envs", "0", str(f)], capsys)
    assert code == 2
    with pytest.raises(SystemExit) as info:
        main([])
    assert info.value.code == 2


def test_is_reply():
    assert not is_reply("```python\n```", "x.py")
    assert is_reply("def f(): pass", "x.md")
    assert is_reply("text\n```python\nx = 1\n```\n")
    assert not is_reply("def compute_reward(x):\n    return x, {}\n")


@pytest.mark.e2e
def test_module_entry_point(tmp_path):
    f = tmp_path / "reward.py"
    f.write_text(CODE)
    env = dict(os.environ, LITELLM_LOCAL_MODEL_COST_MAP="True")
    root = Path(__file__).resolve().parents[2]
    proc = subprocess.run(
        [sys.executable, "-m", "roska.reward", "check", "--task", "humanoid", str(f)],
        capture_output=True,
        text=True,
        env=env,
        cwd=root,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "accepted" in proc.stdout and "(total)" in proc.stdout
    f.write_text(CODE.replace("dt: float", "dt"))
    proc = subprocess.run(
        [sys.executable, "-m", "roska.reward", "check", "--task", "humanoid", str(f)],
        capture_output=True,
        text=True,
        env=env,
        cwd=root,
        timeout=120,
    )
    assert proc.returncode == 1
    assert "annotate it `dt: float`" in proc.stderr
