"""Tests of roska.llm.cache: keys, hits and misses, replay without the API, atomic writes."""

import json
import os

import pytest

from roska.llm.base import CacheMissError, DesignRequest, LLMRequestError, Reply
from roska.llm.cache import CachedDesigner, ResponseCache, cache_key

MSGS = [{"role": "user", "content": "write a reward"}]


class Counting:
    """A designer that numbers its replies and counts its calls."""

    model = "fake-model"
    temperature = 0.8

    def __init__(self):
        self.calls = 0

    def generate(self, request):
        self.calls += 1
        return [
            Reply(
                text=f"reply {self.calls}.{i}",
                model=self.model,
                prompt_tokens=11,
                completion_tokens=7 + i,
                cost_usd=0.001,
                latency_s=0.5,
            )
            for i in range(request.n)
        ]


def test_key_is_stable_and_sensitive():
    k = cache_key("m", MSGS, 2, 1.0, 0)
    assert k == cache_key("m", [dict(MSGS[0])], 2, 1.0, 0) and len(k) == 64
    assert k != cache_key("m", MSGS, 2, 0.9, 0)  # temperature
    assert k != cache_key("m2", MSGS, 2, 1.0, 0)  # model
    assert k != cache_key("m", MSGS, 3, 1.0, 0)  # n
    assert k != cache_key("m", MSGS, 2, 1.0, 1)  # seed
    assert k != cache_key("m", [{"role": "user", "content": "other"}], 2, 1.0, 0)


def test_miss_then_hit(tmp_path):
    inner = Counting()
    d = CachedDesigner(inner, ResponseCache(tmp_path))
    req = DesignRequest(MSGS, n=2, seed=0)
    first = d.generate(req)
    assert inner.calls == 1 and not any(r.cached for r in first)
    again = d.generate(req)
    assert inner.calls == 1 and (d.hits, d.misses) == (1, 1)
    assert [r.text for r in again] == [r.text for r in first]
    assert all(r.cached for r in again)
    assert [(r.prompt_tokens, r.completion_tokens, r.cost_usd) for r in again] == [
        (11, 7, 0.001),
        (11, 8, 0.001),
    ]
    d.generate(DesignRequest(MSGS, n=2, seed=1))  # another seed: a miss
    assert inner.calls == 2 and len(d.cache) == 2


def test_temperature_changes_the_key(tmp_path):
    cache = ResponseCache(tmp_path)
    inner = Counting()
    CachedDesigner(inner, cache).generate(DesignRequest(MSGS, 1, 0))
    inner.temperature = 0.2
    CachedDesigner(inner, cache).generate(DesignRequest(MSGS, 1, 0))
    assert inner.calls == 2 and len(cache) == 2


def test_replay_without_the_api(tmp_path):
    cache = ResponseCache(tmp_path)
    recorded = CachedDesigner(Counting(), cache).generate(DesignRequest(MSGS, 3, 0))
    replay = CachedDesigner(None, cache, model="fake-model", temperature=0.8, replay=True)
    out = replay.generate(DesignRequest(MSGS, 3, 0))
    assert [r.text for r in out] == [r.text for r in recorded] and all(r.cached for r in out)
    with pytest.raises(CacheMissError, match="no recorded response"):
        replay.generate(DesignRequest([{"role": "user", "content": "new"}], 3, 0))


def test_litellm_run_replays_offline(tmp_path):
    from roska.llm.litellm_client import LiteLLMClient

    cache = ResponseCache(tmp_path)
    live = CachedDesigner(LiteLLMClient("gpt-4o", mock_response="```python\nx = 1\n```"), cache)
    first = live.generate(DesignRequest(MSGS, 2, 4))

    def no_network(**kw):
        raise AssertionError("the API must not be called on replay")

    again = CachedDesigner(LiteLLMClient("gpt-4o", completion_fn=no_network), cache)
    out = again.generate(DesignRequest(MSGS, 2, 4))
    assert [r.text for r in out] == [r.text for r in first]
    assert all(r.cached for r in out) and out[0].cost_usd == first[0].cost_usd
    with pytest.raises(LLMRequestError):  # a miss goes to the (failing) API
        again.generate(DesignRequest(MSGS, 2, 5))


def test_entry_contents(tmp_path):
    cache = ResponseCache(tmp_path / "sub")
    d = CachedDesigner(Counting(), cache)
    req = DesignRequest(MSGS, 1, 9)
    d.generate(req)
    entry = json.loads(cache.path(d.key(req)).read_text())
    assert entry["request"]["seed"] == 9 and entry["request"]["messages"] == MSGS
    assert entry["replies"][0]["cached"] is False and entry["replies"][0]["text"] == "reply 1.0"


def test_atomic_write(tmp_path, monkeypatch):
    cache = ResponseCache(tmp_path)
    r1 = [Reply(text="old", model="m")]
    p = cache.put("k" * 64, r1)
    assert [f.name for f in tmp_path.iterdir()] == [p.name]  # no temporary file left

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        cache.put("k" * 64, [Reply(text="new", model="m")])
    monkeypatch.undo()
    assert [f.name for f in tmp_path.iterdir()] == [p.name]  # temp file cleaned up
    assert cache.get("k" * 64)[0].text == "old"  # old entry intact


def test_unreadable_or_mismatched_entries_are_misses(tmp_path):
    cache = ResponseCache(tmp_path)
    cache.path("a" * 64).write_text("{not json")
    assert cache.get("a" * 64) is None
    cache.put("b" * 64, [Reply(text="one", model="m")])
    assert cache.get("b" * 64, n=2) is None and cache.get("b" * 64, n=1)[0].text == "one"


def test_replayed_cost_is_counted_apart_from_spent_cost(tmp_path):
    from roska.records import LLMUsage

    cache = ResponseCache(tmp_path)
    live = CachedDesigner(Counting(), cache)
    usage = LLMUsage()
    for r in live.generate(DesignRequest(MSGS, 2, 0)):  # asked: paid by this run
        usage.add(r)
    replay = CachedDesigner(None, cache, model="fake-model", temperature=0.8, replay=True)
    for r in replay.generate(DesignRequest(MSGS, 2, 0)):  # read back: paid by the first run
        usage.add(r)
    assert usage.replies == 4 and usage.cached_replies == 2
    assert usage.cost_usd_spent == pytest.approx(0.002)
    assert usage.cost_usd_replayed == pytest.approx(0.002)
    assert usage.cost_usd == pytest.approx(0.004)  # the old key: every reply's cost
    assert usage.prompt_tokens == 44 and usage.completion_tokens == 4 * 7 + 2
    # a summary written before these keys existed still loads (they default to 0)
    old = {k: v for k, v in usage.to_json().items() if not k.startswith("cost_usd_")}
    assert LLMUsage.from_json(old).cost_usd_spent == 0.0
