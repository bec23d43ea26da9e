"""Prompt templates (``prompts/*.txt``) and the chat messages built from them.

Templates use ``$slot`` (or ``${slot}``) placeholders, ``$$`` for a literal dollar sign
(:class:`string.Template` syntax, chosen because reward code is full of braces). Rendering is
strict: a slot the template names but the caller does not fill is a :class:`PromptError` naming
it, and so is a value passed for a slot the template does not have. Slot values are inserted with
trailing whitespace removed, and are never re-scanned for placeholders.

The conversations follow the paper's Appendix:

* initial round: ``[system: initial_system, user: initial_user]``;
* later rounds: the same two, then ``user: policy_feedback`` (best code + measurement of the
  best-performed policy + the analysis tips);
* a candidate that failed to execute: the same two, then ``user: execution_error``.

``code_output_tips`` is filled into the templates that end with the code-writing tips.
"""

from __future__ import annotations

import functools
import re
import string
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from roska.llm.base import DesignContext, DesignRequest
from roska.llm.feedback import FeedbackStats, summarize
from roska.resources import resource_dir

#: the templates roska ships
TEMPLATES = (
    "initial_system",
    "initial_user",
    "policy_feedback",
    "execution_error",
    "code_output_tips",
)


class PromptError(ValueError):
    """A template is missing, or was rendered with a missing or unknown slot."""


def default_prompts_dir() -> Path:
    """roska's ``prompts/`` directory (of the checkout, or inside the installed package).

    Returns:
        Path: the directory (:func:`roska.resources.resource_dir`).
    """
    return resource_dir("prompts")


def _dir(prompts_dir: str | Path | None) -> Path:
    return default_prompts_dir() if prompts_dir is None else Path(prompts_dir)


@functools.lru_cache(maxsize=64)
def _read(path: Path, mtime_ns: int) -> str:
    del mtime_ns  # part of the cache key only
    return path.read_text(encoding="utf-8")


def load_template(name: str, prompts_dir: str | Path | None = None) -> str:
    """The raw text of template ``name``.

    Args:
        name (str): template name, without ``.txt`` (e.g. ``"initial_system"``).
        prompts_dir (str | Path | None): where the templates live (default:
            :func:`default_prompts_dir`).

    Returns:
        str: the template text.

    Raises:
        PromptError: when the file does not exist.
    """
    path = _dir(prompts_dir) / f"{name}.txt"
    if not path.is_file():
        raise PromptError(
            f"prompt template {name!r} not found: {path} does not exist "
            f"(pass prompts_dir= to point at the templates)"
        )
    return _read(path.resolve(), path.stat().st_mtime_ns)


def template_slots(text: str) -> list[str]:
    """The slot names a template uses, in order of first appearance.

    Args:
        text (str): template text.

    Returns:
        list[str]: slot names.

    Raises:
        PromptError: on a malformed placeholder (a ``$`` not followed by a name or ``$``).
    """
    names: dict[str, None] = {}
    for m in re.finditer(string.Template.pattern, text):
        if m.group("invalid") is not None:
            line = text.count("\n", 0, m.start("invalid")) + 1
            raise PromptError(f"malformed placeholder at line {line}: use $$ for a literal '$'")
        name = m.group("named") or m.group("braced")
        if name:
            names.setdefault(name, None)
    return list(names)


def render(name: str, prompts_dir: str | Path | None = None, **slots: Any) -> str:
    """Render template ``name`` with exactly its slots.

    Args:
        name (str): template name.
        prompts_dir (str | Path | None): template directory (default: the repository's).
        **slots (Any): one value per slot (converted with ``str``).

    Returns:
        str: the rendered text, trailing whitespace removed.

    Raises:
        PromptError: when a slot is missing or an unknown slot is passed (both named).
    """
    text = load_template(name, prompts_dir)
    wanted = template_slots(text)
    missing = [s for s in wanted if s not in slots]
    unknown = sorted(s for s in slots if s not in wanted)
    if missing:
        raise PromptError(f"template {name!r}: missing slot(s) {', '.join(missing)}")
    if unknown:
        raise PromptError(f"template {name!r}: unknown slot(s) {', '.join(unknown)}")
    values = {k: str(v).rstrip() for k, v in slots.items()}
    return string.Template(text).substitute(values).rstrip()


def _tips(prompts_dir: str | Path | None) -> str:
    return render("code_output_tips", prompts_dir)


def initial_messages(
    task_description: str, env_source: str, prompts_dir: str | Path | None = None
) -> list[dict[str, str]]:
    """The zero-shot conversation of the initial round.

    Args:
        task_description (str): the task in plain words.
        env_source (str): the environment source text (``BatchedTask.source_text()``).
        prompts_dir (str | Path | None): template directory.

    Returns:
        list[dict[str, str]]: ``[system, user]`` messages.
    """
    return [
        {
            "role": "system",
            "content": render("initial_system", prompts_dir, code_output_tips=_tips(prompts_dir)),
        },
        {
            "role": "user",
            "content": render(
                "initial_user",
                prompts_dir,
                task_description=task_description,
                env_source=env_source,
            ),
        },
    ]


def _stats(records: Sequence[Any] | FeedbackStats, num_points: int) -> FeedbackStats:
    return records if isinstance(records, FeedbackStats) else summarize(records, num_points)


def feedback_messages(
    task_description: str,
    env_source: str,
    best_code: str,
    records: Sequence[Any] | FeedbackStats,
    num_points: int = 10,
    prompts_dir: str | Path | None = None,
) -> list[dict[str, str]]:
    """The conversation of a feedback round: initial prompt + best code + its measurement.

    Args:
        task_description (str): the task in plain words.
        env_source (str): the environment source text.
        best_code (str): the best-performed reward function's code.
        records (Sequence[EpochRecord | Mapping] | FeedbackStats): the best policy's training
            records (or their summary).
        num_points (int): evenly spaced epochs reported per series.
        prompts_dir (str | Path | None): template directory.

    Returns:
        list[dict[str, str]]: ``[system, user, user]`` messages.
    """
    stats = _stats(records, num_points)
    feedback = render(
        "policy_feedback",
        prompts_dir,
        best_code=best_code.strip("\n"),
        num_epochs=stats.num_epochs,
        num_points=len(stats.epochs),
        epochs="epochs " + ", ".join(str(e) for e in stats.epochs),
        measurements=stats.to_text(),
        code_output_tips=_tips(prompts_dir),
    )
    msgs = initial_messages(task_description, env_source, prompts_dir)
    msgs.append({"role": "user", "content": feedback})
    return msgs


def error_feedback_messages(
    task_description: str,
    env_source: str,
    failed_code: str,
    error_feedback: str,
    prompts_dir: str | Path | None = None,
) -> list[dict[str, str]]:
    """The conversation asking to fix a reward that failed its checks or its execution.

    Args:
        task_description (str): the task in plain words.
        env_source (str): the environment source text.
        failed_code (str): the code (or reply) that failed.
        error_feedback (str): the error's feedback text (``RewardError.feedback``).
        prompts_dir (str | Path | None): template directory.

    Returns:
        list[dict[str, str]]: ``[system, user, user]`` messages.
    """
    text = render(
        "execution_error",
        prompts_dir,
        failed_code=failed_code.strip("\n"),
        error_feedback=error_feedback,
        code_output_tips=_tips(prompts_dir),
    )
    msgs = initial_messages(task_description, env_source, prompts_dir)
    msgs.append({"role": "user", "content": text})
    return msgs


def design_request(
    task: Any,
    n: int,
    seed: int | None = None,
    round_index: int = 0,
    best_code: str | None = None,
    records: Sequence[Any] | FeedbackStats | None = None,
    error_feedback: str | None = None,
    failed_code: str | None = None,
    num_points: int = 10,
    prompts_dir: str | Path | None = None,
) -> DesignRequest:
    """A complete :class:`DesignRequest` (messages + context) for a task.

    Which conversation is built: ``error_feedback`` given -> the execution-error prompt;
    ``best_code`` and ``records`` given -> the policy-feedback prompt; else the initial prompt.

    Args:
        task (BatchedTask): the task (``name``, ``description``, ``reward_state_spec``,
            ``source_text()``).
        n (int): number of samples ``K``.
        seed (int | None): the run's seed.
        round_index (int): the reward-design round.
        best_code (str | None): the best reward code so far.
        records (Sequence[EpochRecord | Mapping] | FeedbackStats | None): training records of
            the best policy.
        error_feedback (str | None): the failed candidate's error feedback.
        failed_code (str | None): the failed candidate's code.
        num_points (int): evenly spaced epochs reported per series.
        prompts_dir (str | Path | None): template directory.

    Returns:
        DesignRequest: the request.

    Raises:
        ValueError: when ``best_code`` and ``records`` are not given together.
    """
    description = str(task.description)
    source = task.source_text()
    stats = None if records is None else _stats(records, num_points)
    if error_feedback is not None:
        messages = error_feedback_messages(
            description, source, failed_code or "", error_feedback, prompts_dir
        )
    elif best_code is not None or stats is not None:
        if best_code is None or stats is None:
            raise ValueError("a feedback request needs both best_code and records")
        messages = feedback_messages(description, source, best_code, stats, num_points, prompts_dir)
    else:
        messages = initial_messages(description, source, prompts_dir)
    context = DesignContext(
        task_name=str(task.name),
        description=description,
        reward_state_spec=dict(task.reward_state_spec),
        round_index=int(round_index),
        best_code=best_code,
        feedback=stats,
        error_feedback=error_feedback,
        failed_code=failed_code,
    )
    return DesignRequest(messages=messages, n=int(n), seed=seed, context=context)
