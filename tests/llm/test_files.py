"""Tests of roska.llm.files: the designer whose replies are the files of a directory."""

import json
from pathlib import Path

import pytest

from roska.config import LLMConfig
from roska.llm.base import DesignRequest, LLMConfigError, RewardDesigner
from roska.llm.factory import PROVIDERS, make_designer
from roska.llm.files import FileDesigner
from roska.reward.extract import extract_code

CONF = Path(__file__).resolve().parents[2] / "conf"

REWARD = '''\
import torch
from typing import Dict, Tuple


def compute_reward(heading_proj: torch.Tensor) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    """Heading. A docstring may quote markdown:

    ```python
    x = 1
    ```
    """
    heading = heading_proj * 2.0
    return heading, {"heading": heading}
'''

MD = "My analysis.\n\n```python\ndef compute_reward(up_proj):\n    return up_proj, {}\n```\n"


def _request(n):
    return DesignRequest(messages=[{"role": "user", "content": "write a reward"}], n=n)


@pytest.fixture
def rewards(tmp_path):
    d = tmp_path / "rewards"
    d.mkdir()
    (d / "b_heading.py").write_text(REWARD)
    (d / "a_reply.md").write_text(MD)
    (d / "c_broken.py").write_text("def compute_reward(up_proj):\n    return up_proj +\n")
    (d / "notes.txt").write_text("not a reply")
    (d / ".draft.py").write_text("hidden")
    (d / "sub").mkdir()
    (d / "sub" / "d.py").write_text("not at the top level")
    return d


def _texts(replies):
    return [r.text for r in replies]


def test_files_in_name_order(rewards):
    d = FileDesigner(rewards)
    assert isinstance(d, RewardDesigner) and d.model == "roska-files"
    assert d.files == ("a_reply.md", "b_heading.py", "c_broken.py")


def test_md_verbatim_and_py_fenced(rewards):
    md, py, broken = FileDesigner(rewards).generate(_request(3))
    assert md.text == MD
    assert "b_heading.py" in py.text and "````python\n" + REWARD + "````\n" in py.text
    assert broken.text.endswith("```python\ndef compute_reward(up_proj):\n    return up_proj +\n```\n")
    assert "c_broken.py" in broken.note


def test_k_per_request_cycling(rewards):
    d = FileDesigner(rewards)
    one, two, three = (FileDesigner(rewards).reply(i).text for i in range(3))
    assert _texts(d.generate(_request(2))) == [one, two]
    assert _texts(d.generate(_request(2))) == [three, one]  # round the list
    assert _texts(d.generate(_request(4))) == [two, three, one, two]  # K above the file count
    assert d.position == 8


def test_zero_usage(rewards):
    for r in FileDesigner(rewards).generate(_request(3)):
        assert (r.prompt_tokens, r.completion_tokens, r.cost_usd, r.cached) == (0, 0, 0.0, False)


def test_deterministic(rewards):
    a, b = FileDesigner(rewards), FileDesigner(rewards)
    for n in (2, 1, 3):
        assert _texts(a.generate(_request(n))) == _texts(b.generate(_request(n)))


def _store(run_dir, batch, attempt, replies):
    path = run_dir / "rounds" / f"b{batch:02d}" / f"ask{attempt}" / "replies.json"
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps([r.to_dict() for r in replies]))


def test_resumed_run_asks_for_the_same_files(rewards, tmp_path):
    # an uninterrupted run: three asks of K=2 (a re-ask of batch 0 among them), each stored as
    # the orchestrator stores them
    run = tmp_path / "run"
    d = FileDesigner(rewards, run_dir=run)
    asks = []
    for batch, attempt in [(0, 0), (0, 1), (1, 0)]:
        replies = d.generate(_request(2))
        _store(run, batch, attempt, replies)
        asks.append(_texts(replies))
    assert asks[1] != asks[0]  # a re-ask of the same round gets the next files
    # the same run killed after two asks: a new process's designer carries on with the third
    resumed = tmp_path / "resumed"
    d = FileDesigner(rewards, run_dir=resumed)
    for batch, attempt in [(0, 0), (0, 1)]:
        _store(resumed, batch, attempt, d.generate(_request(2)))
    fresh = FileDesigner(rewards, run_dir=resumed)
    assert fresh.position == 4
    assert _texts(fresh.generate(_request(2))) == asks[2]
    assert FileDesigner(rewards, run_dir=run).position == 6


def test_resumed_position_counts_stored_replies(rewards, tmp_path):
    d = FileDesigner(rewards)
    _store(tmp_path, 0, 0, d.generate(_request(2)))
    _store(tmp_path, 0, 1, d.generate(_request(2)))
    resumed = FileDesigner(rewards, run_dir=tmp_path)
    assert _texts(resumed.generate(_request(2))) == _texts(d.generate(_request(2)))


@pytest.mark.parametrize("where", ["empty", "missing", "file", "no_replies"])
def test_bad_path_is_a_config_error(tmp_path, where):
    if where == "empty":
        path, needle = "", "llm.path"
    elif where == "missing":
        path = str(tmp_path / "nowhere")
        needle = f"llm.path {path!r} does not exist"
    elif where == "file":
        (tmp_path / "r.py").write_text("x = 1\n")
        path = str(tmp_path / "r.py")
        needle = f"llm.path {path!r} is not a directory"
    else:
        (tmp_path / "notes.txt").write_text("no replies here")
        (tmp_path / "sub").mkdir()
        (tmp_path / "sub" / "r.py").write_text("x = 1\n")
        path = str(tmp_path)
        needle = f"llm.path {path!r} holds no *.md or *.py files"
    with pytest.raises(LLMConfigError) as info:
        make_designer(LLMConfig(provider="files", path=path), None)
    assert needle in str(info.value)


def test_make_designer_and_config(rewards, tmp_path):
    from hydra import compose, initialize_config_dir

    from roska.config import register_configs, to_dataclass

    assert "files" in PROVIDERS
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = to_dataclass(
            compose(config_name="config", overrides=["llm=files", f"llm.path={rewards}"])
        )
    assert cfg.llm.provider == "files" and cfg.llm.path == str(rewards)
    d = make_designer(cfg.llm, tmp_path / "run")
    assert isinstance(d, FileDesigner) and d.run_dir == tmp_path / "run"
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = to_dataclass(compose(config_name="config", overrides=["llm=files"]))
    with pytest.raises(LLMConfigError, match="llm.path"):
        make_designer(cfg.llm, None)


def test_py_reply_extracts_to_the_file_and_passes_the_pipeline(rewards, tmp_path):
    from roska.reward.pipeline import reward_from_reply

    d = FileDesigner(rewards)
    md, py, broken = d.generate(_request(3))
    assert extract_code(py.text) == REWARD
    assert "def compute_reward(up_proj):" in extract_code(md.text)
    reward = reward_from_reply(py.text, "ant", tmp_path / "cands", "k1")
    assert reward.report is not None and reward.report.term_names == ["heading"]
