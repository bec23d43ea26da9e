"""Tests of roska.llm.litellm_client, offline: litellm's own mocking, or a fake completion."""

import litellm
import pytest

from roska.llm.base import DesignRequest, LLMRequestError, MissingAPIKeyError
from roska.llm.litellm_client import (
    LiteLLMClient,
    check_api_key,
    is_retryable,
    supports_n,
)

MSGS = [{"role": "system", "content": "be brief"}, {"role": "user", "content": "write a reward"}]
REPLY = "Here it is.\n```python\ndef compute_reward(x: torch.Tensor):\n    return x, {}\n```"


def _req(n, seed=None):
    return DesignRequest(messages=MSGS, n=n, seed=seed)


class Spy:
    """A completion function around ``litellm.completion`` with ``mock_response``.

    Records the kwargs of every call; the queued errors are raised by litellm itself (passed as
    ``mock_response``), then it mocks the reply text.
    """

    def __init__(self, errors=(), text=REPLY, choices=None):
        self.errors = list(errors)
        self.text = text
        self.choices = choices
        self.calls = []

    def __call__(self, **kwargs):
        self.calls.append(kwargs)
        kw = dict(kwargs)
        if self.errors:  # litellm's mocking raises an exception given as mock_response
            kw["mock_response"] = self.errors.pop(0)
            return litellm.completion(**kw)
        if self.choices is not None:  # a provider that returns fewer choices than asked
            kw.pop("n", None)
        kw["mock_response"] = self.text
        return litellm.completion(**kw)


def _rate_limit():
    return litellm.RateLimitError(message="slow down", llm_provider="openai", model="gpt-4o")


def test_n_samples_in_one_request():
    c = LiteLLMClient("gpt-4o", temperature=0.7, mock_response=REPLY)
    assert c.supports_n and c.provider == "openai"
    replies = c.generate(_req(3))
    assert [r.text for r in replies] == [REPLY] * 3
    assert len(c.calls) == 1 and c.calls[0].n_requested == 3 and c.calls[0].n_returned == 3
    assert all(r.model == "gpt-4o" and not r.cached for r in replies)


def test_kwargs_sent():
    spy = Spy()
    c = LiteLLMClient("gpt-4o", temperature=0.3, timeout_s=9.0, completion_fn=spy)
    c.generate(_req(2, seed=7))
    kw = spy.calls[0]
    assert kw["model"] == "gpt-4o" and kw["messages"] == MSGS
    assert kw["n"] == 2 and kw["temperature"] == 0.3 and kw["timeout"] == 9.0
    assert kw["seed"] == 7 and kw["max_retries"] == 0
    c.generate(_req(1))
    assert "n" not in spy.calls[-1] and "seed" not in spy.calls[-1]


def test_usage_and_cost_recorded():
    c = LiteLLMClient("gpt-4o", mock_response=REPLY)
    replies = c.generate(_req(2))
    call = c.calls[0]
    assert call.prompt_tokens > 0 and call.completion_tokens > 0
    assert sum(r.prompt_tokens for r in replies) == call.prompt_tokens
    assert sum(r.completion_tokens for r in replies) == call.completion_tokens
    expected = sum(
        litellm.cost_per_token(
            model="gpt-4o",
            prompt_tokens=call.prompt_tokens,
            completion_tokens=call.completion_tokens,
        )
    )
    assert call.cost_usd == pytest.approx(expected) and call.cost_usd > 0
    assert sum(r.cost_usd for r in replies) == pytest.approx(call.cost_usd)
    assert c.total_cost_usd == pytest.approx(call.cost_usd)
    assert c.total_tokens == call.prompt_tokens + call.completion_tokens
    assert call.attempts == 1 and call.latency_s >= 0


def test_unpriced_model_costs_zero_with_a_note():
    c = LiteLLMClient("openai/roska-unpriced-test-model", mock_response=REPLY)
    (r,) = c.generate(_req(1))
    assert r.cost_usd == 0.0 and "no price" in r.note
    assert c.calls[0].note and "0.0" in c.calls[0].note


@pytest.mark.parametrize(
    "model", ["anthropic/claude-sonnet-4-5", "ollama/llama3.1", "ollama_chat/llama3.1"]
)
def test_provider_without_n_sends_several_requests(model):
    assert not supports_n(model)
    spy = Spy()
    c = LiteLLMClient(model, completion_fn=spy, api_base="http://localhost:11434")
    replies = c.generate(_req(3, seed=1))
    assert len(replies) == 3 and len(spy.calls) == 3
    assert all("n" not in kw for kw in spy.calls)  # litellm rejects n for these providers
    assert [call.n_requested for call in c.calls] == [1, 1, 1]


def test_n_rule_follows_litellm():
    assert supports_n("gpt-4o") and supports_n("hosted_vllm/my-model")
    assert not supports_n("anthropic/claude-sonnet-4-5")


def test_fewer_choices_than_asked_are_topped_up():
    spy = Spy(choices=1)
    c = LiteLLMClient("gpt-4o", completion_fn=spy)
    replies = c.generate(_req(3, seed=5))
    assert len(replies) == 3
    assert [kw.get("n", 1) for kw in spy.calls] == [3, 2, 1]
    assert [kw["seed"] for kw in spy.calls] == [5, 6, 7]


@pytest.mark.parametrize(
    "make_error",
    [
        _rate_limit,
        lambda: litellm.InternalServerError(message="oops", llm_provider="openai", model="m"),
        lambda: litellm.ServiceUnavailableError(message="down", llm_provider="openai", model="m"),
        lambda: litellm.APIConnectionError(message="reset", llm_provider="openai", model="m"),
        lambda: litellm.Timeout(message="slow", model="m", llm_provider="openai"),
    ],
)
def test_backoff_retries_then_success(make_error):
    spy = Spy(errors=[make_error(), make_error()])
    sleeps = []
    c = LiteLLMClient(
        "gpt-4o", completion_fn=spy, sleep_fn=sleeps.append, backoff_s=1.0, max_retries=3
    )
    replies = c.generate(_req(2))
    assert len(replies) == 2 and len(spy.calls) == 3
    assert c.calls[0].attempts == 3
    assert len(sleeps) == 2
    assert 0.5 <= sleeps[0] <= 1.0 and 1.0 <= sleeps[1] <= 2.0  # exponential, jittered


def test_litellm_mocked_rate_limit_exhausts_retries():
    sleeps = []
    c = LiteLLMClient("gpt-4o", mock_response=_rate_limit(), sleep_fn=sleeps.append, max_retries=2)
    with pytest.raises(LLMRequestError, match="retries exhausted") as info:
        c.generate(_req(1))
    assert info.value.attempts == 3 and info.value.retryable
    assert isinstance(info.value.__cause__, litellm.RateLimitError)
    assert len(sleeps) == 2


def test_timeout_via_litellm_mock_then_success():
    calls = []

    def fn(**kw):
        calls.append(kw)
        if len(calls) == 1:
            return litellm.completion(**kw, mock_timeout=True)
        return litellm.completion(**kw)

    c = LiteLLMClient("gpt-4o", completion_fn=fn, mock_response=REPLY, sleep_fn=lambda s: None)
    c.timeout_s = 0.01
    (r,) = c.generate(_req(1))
    assert r.text == REPLY and len(calls) == 2


@pytest.mark.parametrize(
    "error",
    [
        litellm.AuthenticationError(message="bad key", llm_provider="openai", model="gpt-4o"),
        litellm.BadRequestError(message="bad", model="gpt-4o", llm_provider="openai"),
        litellm.NotFoundError(message="no model", model="gpt-4o", llm_provider="openai"),
    ],
)
def test_no_retry_on_auth_or_bad_request(error):
    spy = Spy(errors=[error])
    sleeps = []
    c = LiteLLMClient("gpt-4o", completion_fn=spy, sleep_fn=sleeps.append)
    with pytest.raises(LLMRequestError, match="not retryable") as info:
        c.generate(_req(2))
    assert len(spy.calls) == 1 and not sleeps
    assert info.value.attempts == 1 and not info.value.retryable
    assert info.value.__cause__ is error
    assert not is_retryable(error)


def test_malformed_replies():
    # a choice without content comes back as an empty reply (the reward checks reject it)
    resp = litellm.completion(model="gpt-4o", messages=MSGS, mock_response="x")
    resp.choices[0].message.content = None
    c = LiteLLMClient("gpt-4o", completion_fn=lambda **kw: resp)
    (r,) = c.generate(_req(1))
    assert r.text == "" and "empty" in r.note
    # a response without any choice is an error
    c = LiteLLMClient("gpt-4o", completion_fn=lambda **kw: {"choices": []})
    with pytest.raises(LLMRequestError, match="malformed"):
        c.generate(_req(1))


def test_missing_key_names_the_variable(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("ANTHROPIC_API_KEY", raising=False)
    with pytest.raises(MissingAPIKeyError, match="OPENAI_API_KEY") as info:
        LiteLLMClient("gpt-4o")
    assert info.value.variables == ["OPENAI_API_KEY"]
    with pytest.raises(MissingAPIKeyError, match="ANTHROPIC_API_KEY"):
        LiteLLMClient("anthropic/claude-sonnet-4-5")
    monkeypatch.delenv("ROSKA_TEST_KEY", raising=False)
    with pytest.raises(MissingAPIKeyError, match="ROSKA_TEST_KEY"):
        LiteLLMClient("gpt-4o", api_key_env="ROSKA_TEST_KEY")


def test_keys_present_or_not_needed(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-not-real")
    assert LiteLLMClient("gpt-4o").calls == []  # constructing never calls the API
    monkeypatch.setenv("ROSKA_TEST_KEY", "k")
    spy = Spy()
    c = LiteLLMClient("gpt-4o", api_key_env="ROSKA_TEST_KEY", completion_fn=spy, check_key=True)
    c.generate(_req(1))
    assert spy.calls[0]["api_key"] == "k"
    # local servers need no key
    assert check_api_key("ollama/llama3.1", api_base="http://localhost:11434") is None
    assert check_api_key("hosted_vllm/my-model", api_base="http://localhost:8000") is None
