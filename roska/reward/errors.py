"""Typed failures of the reply -> compiled reward pipeline.

Every error carries :attr:`RewardError.feedback`, the text that becomes the execution-error
feedback for that candidate in the next prompt. It names the cause as precisely as the step
that found it can: the line, the forbidden name, the offending parameter, the shape found and
the shape expected. ``str(err)`` is the feedback.
"""

from __future__ import annotations


class RewardError(Exception):
    """Base class: a candidate reward was rejected.

    Args:
        feedback: what went wrong, written for the LLM that wrote the code.
        line: 1-based line in the extracted code, when the cause has one.

    Attributes:
        feedback: as given.
        line: as given.
        stage: the pipeline step that rejected the candidate (class attribute).
    """

    stage: str = "reward"

    def __init__(self, feedback: str, *, line: int | None = None) -> None:
        super().__init__(feedback)
        self.feedback = feedback
        self.line = line

    def __str__(self) -> str:
        return self.feedback


class NoCodeError(RewardError):
    """The reply holds no usable code block (or no block defines a reward function)."""

    stage = "extract"


class RewardSyntaxError(RewardError):
    """The extracted code is not valid Python."""

    stage = "parse"


class UnsafeCodeError(RewardError):
    """A static check refused a construct: a forbidden import, name, attribute or statement."""

    stage = "static check"


class SignatureError(RewardError):
    """The reward function is missing, ambiguous, or takes inputs the task does not provide."""

    stage = "signature"


class CompileError(RewardError):
    """The compile backend (TorchScript) refused the code, or importing its module failed."""

    stage = "compile"


class DryRunError(RewardError):
    """The reward raised on a real batch, or returned the wrong type, shape or dtype."""

    stage = "dry run"


class NonFiniteError(RewardError):
    """The reward returned NaN or inf on a real batch."""

    stage = "dry run"


class RewardTimeoutError(RewardError):
    """The reward did not return within the time bound on a real batch."""

    stage = "dry run"


__all__ = [
    "CompileError",
    "DryRunError",
    "NoCodeError",
    "NonFiniteError",
    "RewardError",
    "RewardSyntaxError",
    "RewardTimeoutError",
    "SignatureError",
    "UnsafeCodeError",
]
