"""A reward designer backed by any litellm model (OpenAI, Anthropic, Ollama, vLLM, ...).

Rules this client follows:

* **K samples per request where the provider supports** ``n``: the model string is resolved
  with ``litellm.get_llm_provider`` and the provider's parameters with
  ``litellm.get_supported_openai_params``; when ``"n"`` is among them (OpenAI, vLLM, Groq,
  Gemini...) one request asks for all remaining samples, otherwise (Anthropic, Ollama...) one
  request per sample. A provider that returns fewer choices than asked is asked again for the
  rest. ``n`` is never sent when only one sample is wanted. With a seed and a provider that
  accepts ``seed``, request ``i`` of a request batch sends ``seed + i`` (several identical
  requests with one seed could return identical samples).
* **Retries** with exponential backoff (``backoff_s * 2**(attempt - 1)``, capped at
  ``max_backoff_s``, times a random factor in ``[0.5, 1]``) on rate limits and server-side or
  transport failures (``RateLimitError``, ``InternalServerError``, ``ServiceUnavailableError``,
  ``BadGatewayError``, ``APIConnectionError``, ``Timeout``, any other error with HTTP status 429
  or 5xx); never on authentication, permission, not-found or bad-request errors. litellm's own
  retries are switched off (``max_retries=0``) so that this is the only retry loop.
* **Start-up key check**: the constructor fails with :class:`MissingAPIKeyError`, naming the
  variable, when the provider's key is not in the environment (``litellm.validate_environment``;
  local servers: Ollama, vLLM, LM Studio, llamafile need none; a missing ``*_API_BASE`` is fine
  when ``api_base`` is given). ``api_key_env`` names a variable to read the key from instead;
  ``api_key_env=""`` says the server needs no key, and so does an ``api_base`` on this machine
  (``localhost``, ``127.*``, ``::1``) unless ``api_key_env`` names one: a placeholder key
  (:data:`NO_KEY`) is then sent, since OpenAI's client refuses to start without one, and a key
  of the environment never goes to that server. The environment is only read, never written.
* **Usage**: every call is recorded in :attr:`LiteLLMClient.calls` (tokens, cost from
  ``litellm.completion_cost``, latency, attempts); a model without a price in litellm's cost map
  costs 0.0, with a note; ``price_per_1m`` (``llm.price``) replaces litellm's price. A call's
  usage is split evenly over the replies it returned.

For tests and replays, ``mock_response`` is passed to ``litellm.completion`` (litellm's own
offline mocking: a string, or an exception to raise), and ``completion_fn`` replaces
``litellm.completion`` altogether.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import random
import time
from collections.abc import Callable, Mapping
from typing import Any
from urllib.parse import urlsplit

import litellm

from roska.llm.base import (
    DesignRequest,
    LLMConfigError,
    LLMRequestError,
    MissingAPIKeyError,
    Reply,
)

log = logging.getLogger(__name__)

#: providers served locally that need no API key
KEYLESS_PROVIDERS = frozenset({"ollama", "ollama_chat", "hosted_vllm", "lm_studio", "llamafile"})
#: the key sent to a server that needs none (OpenAI's client will not start without a key)
NO_KEY = "no-key-needed"
#: host names of this machine: a server there needs no key unless ``api_key_env`` names one
LOCAL_HOSTS = frozenset({"localhost", "::1", "0.0.0.0"})


def is_local_base(api_base: str | None) -> bool:
    """Whether ``api_base`` is a server on this machine (``localhost``, ``127.*``, ``::1``).

    Args:
        api_base (str | None): an API base URL (``http://localhost:8000/v1``).

    Returns:
        bool: ``True`` for a local host, ``False`` for any other or none.
    """
    if not api_base:
        return False
    text = api_base if "://" in api_base else f"http://{api_base}"
    try:
        host = (urlsplit(text).hostname or "").lower()
    except ValueError:
        return False
    return host in LOCAL_HOSTS or host.startswith("127.") or host.endswith(".localhost")

#: error classes that are worth another try
RETRYABLE_ERRORS: tuple[type[BaseException], ...] = (
    litellm.RateLimitError,
    litellm.InternalServerError,
    litellm.ServiceUnavailableError,
    litellm.BadGatewayError,
    litellm.APIConnectionError,
    litellm.Timeout,
)

#: error classes that are never retried (checked first: some subclass a retryable class)
FATAL_ERRORS: tuple[type[BaseException], ...] = (
    litellm.AuthenticationError,
    litellm.PermissionDeniedError,
    litellm.NotFoundError,
    litellm.BadRequestError,
)


def is_retryable(err: BaseException) -> bool:
    """Whether a failed call is worth retrying.

    Args:
        err (BaseException): the error the call raised.

    Returns:
        bool: ``True`` for rate limits, server errors, connection errors and timeouts.
    """
    if isinstance(err, FATAL_ERRORS):
        return False
    if isinstance(err, RETRYABLE_ERRORS):
        return True
    status = getattr(err, "status_code", None)
    return isinstance(status, int) and (status == 429 or 500 <= status < 600)


def resolve_provider(model: str, api_base: str | None = None) -> tuple[str, str]:
    """The provider litellm routes ``model`` to.

    Args:
        model (str): a litellm model string (``"gpt-4o"``, ``"anthropic/claude-..."``...).
        api_base (str | None): the API base, if any.

    Returns:
        tuple[str, str]: ``(model name without the provider prefix, provider)``.

    Raises:
        LLMConfigError: when litellm cannot tell the provider.
    """
    try:
        name, provider, _, _ = litellm.get_llm_provider(model, api_base=api_base)
    except Exception as e:  # litellm raises its BadRequestError here
        raise LLMConfigError(
            f"litellm cannot tell the provider of model {model!r}: prefix it, e.g. "
            f"'openai/...', 'anthropic/...', 'ollama/...', 'hosted_vllm/...' ({e})"
        ) from None
    return name, provider


def supported_params(model: str, api_base: str | None = None) -> list[str]:
    """The OpenAI-style parameters litellm passes to ``model``'s provider.

    Args:
        model (str): a litellm model string.
        api_base (str | None): the API base, if any.

    Returns:
        list[str]: e.g. ``["temperature", "n", "seed", ...]`` (empty when unknown).
    """
    name, provider = resolve_provider(model, api_base)
    try:
        params = litellm.get_supported_openai_params(model=name, custom_llm_provider=provider)
    except Exception:
        params = None
    return list(params or [])


def supports_n(model: str, api_base: str | None = None) -> bool:
    """Whether one request can return several samples (the ``n`` parameter).

    Args:
        model (str): a litellm model string.
        api_base (str | None): the API base, if any.

    Returns:
        bool: ``True`` for OpenAI-compatible providers, ``False`` for e.g. Anthropic, Ollama.
    """
    return "n" in supported_params(model, api_base)


def check_api_key(
    model: str, api_key_env: str | None = None, api_base: str | None = None
) -> str | None:
    """Fail early when the key of ``model``'s provider is missing from the environment.

    Args:
        model (str): a litellm model string.
        api_key_env (str | None): a variable that must hold the key (instead of litellm's
            per-provider default variables such as ``OPENAI_API_KEY``).
        api_base (str | None): the API base, if any.

    Returns:
        str | None: the key read from ``api_key_env`` (to pass on explicitly); :data:`NO_KEY`
        for a server that needs none (``api_key_env == ""``, or a local ``api_base`` with no
        ``api_key_env``) behind a provider that wants a key; else ``None`` (litellm reads the
        provider's default variable itself, or the provider needs none).

    Raises:
        MissingAPIKeyError: naming the variable(s) to set.
        LLMConfigError: when the provider cannot be resolved.
    """
    if api_key_env:
        key = os.environ.get(api_key_env)
        if not key:
            raise MissingAPIKeyError([api_key_env], model)
        return key
    _, provider = resolve_provider(model, api_base)
    if provider in KEYLESS_PROVIDERS:
        return None
    if api_key_env == "" or is_local_base(api_base):
        return NO_KEY
    result = litellm.validate_environment(model, api_base=api_base)
    missing = [str(k) for k in result.get("missing_keys") or []]
    if api_base:
        missing = [k for k in missing if not k.endswith("_API_BASE")]
    if missing:
        raise MissingAPIKeyError(missing, model)
    return None


@dataclasses.dataclass(frozen=True)
class CallRecord:
    """Usage of one completion call.

    Attributes:
        model: the model string.
        n_requested: samples asked for.
        n_returned: samples received.
        prompt_tokens: prompt tokens billed for the call.
        completion_tokens: completion tokens billed for the call (all its choices).
        cost_usd: cost of the call in US dollars (0.0 when litellm has no price, see ``note``).
        latency_s: seconds of the successful attempt.
        attempts: how many times the call was sent.
        note: optional remark.
    """

    model: str
    n_requested: int
    n_returned: int
    prompt_tokens: int
    completion_tokens: int
    cost_usd: float
    latency_s: float
    attempts: int
    note: str | None = None


def _field(obj: Any, name: str, default: Any = None) -> Any:
    if isinstance(obj, Mapping):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _split(total: int, n: int) -> list[int]:
    base, extra = divmod(max(int(total), 0), n)
    return [base + (1 if i < extra else 0) for i in range(n)]


class LiteLLMClient:
    """Reward designer calling ``litellm.completion``.

    Args:
        model (str): litellm model string (``"gpt-4o"``, ``"anthropic/claude-3-5-sonnet-..."``,
            ``"ollama/llama3.1"``, ``"hosted_vllm/<name>"``...).
        temperature (float): sampling temperature.
        timeout_s (float): per-request timeout in seconds.
        max_retries (int): retries after the first attempt, on retryable errors only.
        api_base (str | None): API base URL (e.g. ``http://localhost:11434`` for Ollama).
        api_key_env (str | None): environment variable holding the key (default: the
            provider's usual one, which litellm reads itself).
        max_tokens (int | None): completion token limit (``None``: the provider's default).
        backoff_s (float): first retry delay in seconds.
        max_backoff_s (float): largest retry delay in seconds.
        mock_response (Any): for tests and replay: passed to ``litellm.completion`` as
            ``mock_response`` (a reply text, or an exception instance to raise); no network.
        completion_fn (Callable[..., Any] | None): replaces ``litellm.completion`` (tests).
        sleep_fn (Callable[[float], None]): how to wait between retries (tests pass a recorder).
        check_key (bool | None): run the start-up key check (default: unless ``mock_response``
            or ``completion_fn`` is given).
        price_per_1m (tuple[float | None, float | None] | None): US dollars per million prompt
            and completion tokens, in place of litellm's cost map (``llm.price``; ``None`` in
            either place: 0 for that kind; ``None`` or ``(None, None)``: litellm's price).

    Raises:
        MissingAPIKeyError: at construction, when the provider's key is missing.
        LLMConfigError: when the model's provider cannot be resolved.
    """

    def __init__(
        self,
        model: str,
        temperature: float = 1.0,
        timeout_s: float = 120.0,
        max_retries: int = 4,
        api_base: str | None = None,
        api_key_env: str | None = None,
        max_tokens: int | None = None,
        backoff_s: float = 2.0,
        max_backoff_s: float = 60.0,
        mock_response: Any = None,
        completion_fn: Callable[..., Any] | None = None,
        sleep_fn: Callable[[float], None] = time.sleep,
        check_key: bool | None = None,
        price_per_1m: tuple[float | None, float | None] | None = None,
    ) -> None:
        if max_retries < 0:
            raise LLMConfigError(f"max_retries must be >= 0, got {max_retries}")
        if timeout_s <= 0:
            raise LLMConfigError(f"timeout_s must be > 0, got {timeout_s}")
        self.model = model
        self.temperature = float(temperature)
        self.timeout_s = float(timeout_s)
        self.max_retries = int(max_retries)
        self.api_base = api_base
        self.max_tokens = max_tokens
        self.backoff_s = float(backoff_s)
        self.max_backoff_s = float(max_backoff_s)
        self.mock_response = mock_response
        self._completion = completion_fn if completion_fn is not None else litellm.completion
        self._sleep = sleep_fn
        self._rng = random.Random(0)
        _, self.provider = resolve_provider(model, api_base)
        params = supported_params(model, api_base)
        self.supports_n = "n" in params
        self.supports_seed = "seed" in params
        if check_key is None:
            check_key = mock_response is None and completion_fn is None
        self._api_key = check_api_key(model, api_key_env, api_base) if check_key else None
        if price_per_1m is not None and all(p is None for p in price_per_1m):
            price_per_1m = None
        self.price_per_1m = (
            None if price_per_1m is None else tuple(float(p or 0.0) for p in price_per_1m)
        )
        #: one record per completion call, in order
        self.calls: list[CallRecord] = []

    # -- public --------------------------------------------------------------------------------
    def generate(self, request: DesignRequest) -> list[Reply]:
        """Sample ``request.n`` replies to ``request.messages``.

        Args:
            request (DesignRequest): messages, sample count and seed (the context is unused).

        Returns:
            list[Reply]: ``request.n`` replies.

        Raises:
            LLMRequestError: a call failed for good, or the provider keeps returning nothing.
        """
        replies: list[Reply] = []
        calls = 0
        while len(replies) < request.n:
            remaining = request.n - len(replies)
            ask = remaining if self.supports_n else 1
            seed = None
            if request.seed is not None and self.supports_seed:
                seed = int(request.seed) + calls
            got = self._one_call(request.messages, ask, seed)
            calls += 1
            replies.extend(got[:remaining])
            if calls > 2 * request.n + 2:
                raise LLMRequestError(
                    f"{self.model}: {calls} calls returned {len(replies)} of {request.n} samples",
                    attempts=calls,
                    retryable=False,
                )
        return replies

    @property
    def total_cost_usd(self) -> float:
        """Cost of every call so far, in US dollars."""
        return sum(c.cost_usd for c in self.calls)

    @property
    def total_tokens(self) -> int:
        """Prompt + completion tokens of every call so far."""
        return sum(c.prompt_tokens + c.completion_tokens for c in self.calls)

    # -- internals -----------------------------------------------------------------------------
    def _kwargs(self, messages: list[dict[str, str]], n: int, seed: int | None) -> dict[str, Any]:
        kw: dict[str, Any] = {
            "model": self.model,
            "messages": messages,
            "temperature": self.temperature,
            "timeout": self.timeout_s,
            "max_retries": 0,
        }
        if n > 1:
            kw["n"] = n
        if seed is not None:
            kw["seed"] = seed
        if self.api_base:
            kw["api_base"] = self.api_base
        if self._api_key:
            kw["api_key"] = self._api_key
        if self.max_tokens:
            kw["max_tokens"] = int(self.max_tokens)
        if self.mock_response is not None:
            kw["mock_response"] = self.mock_response
        return kw

    def _delay(self, attempt: int) -> float:
        base = min(self.max_backoff_s, self.backoff_s * 2 ** (attempt - 1))
        return base * (0.5 + 0.5 * self._rng.random())

    def _send(self, kwargs: dict[str, Any]) -> tuple[Any, int, float]:
        attempt = 0
        while True:
            attempt += 1
            t0 = time.perf_counter()
            try:
                response = self._completion(**kwargs)
            except Exception as err:
                retry = is_retryable(err)
                if not retry or attempt > self.max_retries:
                    why = "retries exhausted" if retry else "not retryable"
                    raise LLMRequestError(
                        f"{self.model}: request failed after {attempt} attempt(s) ({why}): "
                        f"{type(err).__name__}: {err}",
                        attempts=attempt,
                        retryable=retry,
                    ) from err
                delay = self._delay(attempt)
                log.warning(
                    "%s: %s (attempt %d of %d), retrying in %.1f s",
                    self.model,
                    type(err).__name__,
                    attempt,
                    self.max_retries + 1,
                    delay,
                )
                self._sleep(delay)
                continue
            return response, attempt, time.perf_counter() - t0

    def _cost(self, response: Any, prompt_tokens: int = 0,
              completion_tokens: int = 0) -> tuple[float, str | None]:
        if self.price_per_1m is not None:
            per_prompt, per_completion = self.price_per_1m
            cost = (prompt_tokens * per_prompt + completion_tokens * per_completion) / 1e6
            return cost, None
        try:
            cost = float(litellm.completion_cost(completion_response=response))
        except Exception as e:
            note = f"no price for {self.model} in litellm's cost map: cost recorded as 0.0 ({e})"
            log.info(note)
            return 0.0, note
        return cost, None

    def _one_call(self, messages: list[dict[str, str]], n: int, seed: int | None) -> list[Reply]:
        response, attempts, latency = self._send(self._kwargs(messages, n, seed))
        choices = _field(response, "choices")
        if not choices:
            raise LLMRequestError(
                f"{self.model}: malformed response without choices: {response!r:.200}",
                attempts=attempts,
                retryable=False,
            )
        texts = []
        for ch in choices:
            msg = _field(ch, "message")
            content = _field(msg, "content") if msg is not None else None
            texts.append(content if isinstance(content, str) else "")
        usage = _field(response, "usage")
        pt = int(_field(usage, "prompt_tokens", 0) or 0) if usage is not None else 0
        ct = int(_field(usage, "completion_tokens", 0) or 0) if usage is not None else 0
        cost, note = self._cost(response, pt, ct)
        model = str(_field(response, "model", None) or self.model)
        self.calls.append(
            CallRecord(self.model, n, len(texts), pt, ct, cost, latency, attempts, note)
        )
        k = len(texts)
        pts, cts = _split(pt, k), _split(ct, k)
        empty = [i for i, t in enumerate(texts) if not t]
        if empty:
            log.warning("%s: %d empty or malformed choice(s)", self.model, len(empty))
        return [
            Reply(
                text=texts[i],
                model=model,
                prompt_tokens=pts[i],
                completion_tokens=cts[i],
                cost_usd=cost / k,
                cached=False,
                latency_s=latency,
                note=note if texts[i] else "; ".join(filter(None, [note, "empty choice"])),
            )
            for i in range(k)
        ]
