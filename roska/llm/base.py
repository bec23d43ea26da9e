"""The one small protocol every reward designer speaks, and the data it exchanges.

A *reward designer* turns a :class:`DesignRequest` (the rendered prompt messages, the number of
samples ``K``, a seed and a structured :class:`DesignContext`) into ``K`` :class:`Reply` objects,
each the raw text of one answer. Remote LLMs (:class:`~roska.llm.litellm_client.LiteLLMClient`)
read the messages; the embedded :class:`~roska.llm.offline.OfflineDesigner` reads the context.
Either way the reply text goes through the same extraction, checks and compilation.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:  # pragma: no cover - typing only
    from roska.envs.base import FieldSpec
    from roska.llm.feedback import FeedbackStats


class LLMError(RuntimeError):
    """Base class of the errors raised by roska's reward designers."""


class LLMConfigError(LLMError, ValueError):
    """The designer's configuration is invalid (unknown provider, unknown model...)."""


class MissingAPIKeyError(LLMConfigError):
    """The API key of the chosen provider is not set.

    Attributes:
        variables: the environment variable(s) that must be set.
        model: the model string that needs them.
    """

    def __init__(self, variables: list[str] | tuple[str, ...], model: str) -> None:
        self.variables = list(variables)
        self.model = model
        names = " or ".join(self.variables)
        super().__init__(
            f"llm model {model!r} needs the environment variable {names}, which is not set: "
            f"export {self.variables[0]}=... before the run, or choose llm=offline "
            f"(the embedded designer, no key needed)"
        )


class LLMRequestError(LLMError):
    """A request failed for good (a non-retryable error, or retries exhausted).

    Attributes:
        attempts: how many times the request was sent.
        retryable: whether the last error was of a retryable kind.
    """

    def __init__(self, message: str, attempts: int, retryable: bool) -> None:
        super().__init__(message)
        self.attempts = attempts
        self.retryable = retryable


class CacheMissError(LLMError):
    """Replay-only mode found no recorded response for a request."""


@dataclasses.dataclass(frozen=True)
class Reply:
    """One sampled answer of a designer.

    Attributes:
        text: the raw reply (markdown with a fenced python block, as an LLM writes it).
        model: the model that wrote it (``"roska-offline"`` for the embedded designer).
        prompt_tokens: prompt tokens attributed to this reply (a call's prompt tokens are split
            evenly over the replies it returned, so the replies of a call add up to its usage).
        completion_tokens: completion tokens attributed to this reply (split the same way).
        cost_usd: cost attributed to this reply, in US dollars (0.0 when unknown, see ``note``).
        cached: ``True`` when the reply was read from the response cache instead of the API.
        latency_s: wall-clock seconds of the call that produced it.
        note: optional remark (e.g. why the cost is 0.0).
    """

    text: str
    model: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float = 0.0
    cached: bool = False
    latency_s: float = 0.0
    note: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly dict of every field.

        Returns:
            dict[str, Any]: ``{field: value}``.
        """
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Reply:
        """Rebuild a reply from :meth:`to_dict` output (unknown keys are ignored).

        Args:
            data (Mapping[str, Any]): the dict.

        Returns:
            Reply: the reply.
        """
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


@dataclasses.dataclass
class DesignContext:
    """What a designer that does not read text needs to know about a request.

    Attributes:
        task_name: the task's registered name (``"ant"``, ``"humanoid"``...).
        description: the task in plain words.
        reward_state_spec: the reward-input fields ``{name: FieldSpec}`` a reward may take.
        round_index: the reward-design round (0: the zero-shot initial round).
        best_code: the best reward code so far (``None`` in the initial round).
        feedback: measurements of the best policy (``None`` in the initial round).
        error_feedback: the execution-error feedback of a failed candidate, if this request
            asks for a fix instead of an improvement.
        failed_code: the code that failed (with ``error_feedback``).
    """

    task_name: str
    description: str
    reward_state_spec: Mapping[str, FieldSpec]
    round_index: int = 0
    best_code: str | None = None
    feedback: FeedbackStats | None = None
    error_feedback: str | None = None
    failed_code: str | None = None


@dataclasses.dataclass
class DesignRequest:
    """One request for ``n`` reward functions.

    Attributes:
        messages: the rendered chat messages ``[{"role": ..., "content": ...}]``.
        n: how many samples (the paper's ``K``).
        seed: the run's seed (passed to providers that accept one).
        context: the same request in structured form.
    """

    messages: list[dict[str, str]]
    n: int
    seed: int | None = None
    context: DesignContext | None = None

    def __post_init__(self) -> None:
        if self.n < 1:
            raise ValueError(f"DesignRequest.n must be >= 1, got {self.n}")


@runtime_checkable
class RewardDesigner(Protocol):
    """Anything that answers a :class:`DesignRequest` with ``request.n`` replies.

    Attributes:
        model: the model name recorded in the replies.
    """

    @property
    def model(self) -> str: ...

    def generate(self, request: DesignRequest) -> list[Reply]:
        """Sample ``request.n`` replies.

        Args:
            request (DesignRequest): messages, sample count, seed and context.

        Returns:
            list[Reply]: exactly ``request.n`` replies.
        """
        ...


#: The same protocol under the name used for remote models.
LLMClient = RewardDesigner


def estimate_tokens(text: str) -> int:
    """A rough token count: the larger of the word count and ``len(text) / 4``.

    Used where no tokenizer is involved (the offline designer); not a real tokenizer count.

    Args:
        text (str): any text.

    Returns:
        int: the estimate (0 for an empty text).
    """
    if not text:
        return 0
    return max(len(text.split()), -(-len(text) // 4))
