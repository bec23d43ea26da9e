"""A reward designer whose replies are files: ``llm=files llm.path=DIR``.

The replies are the files of ``DIR`` (not its subdirectories) named ``*.md`` or ``*.py``, in
name order, hidden files (``.name``) left out: a ``.md`` file is a whole reply, used verbatim (an
LLM reply saved earlier, prose and fenced code); a ``.py`` file is reward code, sent as a reply
holding it in a fenced ``python`` block, so either goes through the same extraction, checks and
compilation as an LLM's reply. Each request for ``K`` samples gets the next ``K`` files, cycling
round the list; the position carries on across requests. For running hand-written or published
rewards through the whole loop, and for fault-injection tests (a file that does not compile, one
that prints, one that is too slow...).

The position is resumable: the designer starts where the run left off, after as many files as
the run has stored replies (``rounds/b*/ask*/replies.json`` in its run directory, the replies the
orchestrator wrote and reads back on resume instead of asking again). A resumed run therefore
asks for the same files as an uninterrupted one. A request carries its round, but not which
re-ask of a round it is, so the position cannot come from the request alone; without a run
directory it starts at the first file. The files are read when the designer is built, so a
directory changed during a run does not change what the run gets.

Replies carry no token usage and no cost.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

from roska.llm.base import DesignRequest, LLMConfigError, Reply

MODEL_NAME = "roska-files"

#: the file kinds a directory's replies are made of
SUFFIXES = (".md", ".py")


def reply_text(name: str, text: str) -> str:
    """The reply a file stands for: a ``.md`` file verbatim, a ``.py`` file's code fenced.

    The fence is longer than any run of backticks in the code, so code holding ````` ``` `````
    (in a docstring, say) stays one block.

    Args:
        name (str): the file's name (its suffix decides).
        text (str): the file's text.

    Returns:
        str: the reply.
    """
    if not name.endswith(".py"):
        return text
    longest = max((len(m) for m in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    code = text if text.endswith("\n") else text + "\n"
    return f"The reward function of `{name}`:\n\n{fence}python\n{code}{fence}\n"


class FileDesigner:
    """Replies read from the ``*.md`` and ``*.py`` files of a directory (module docstring).

    Args:
        path (str | Path): the directory (``llm.path``).
        run_dir (str | Path | None): the run directory; its stored replies set where the
            designer starts (none: the first file).

    Attributes:
        model: ``"roska-files"``.
        temperature: ``None`` (not a sampling model).
        path: the directory.
        run_dir: as given.

    Raises:
        LLMConfigError: ``path`` is empty, is not a directory, holds no ``*.md`` or ``*.py``
            file, or a file cannot be read as UTF-8 text; the message names the path.
    """

    model = MODEL_NAME
    temperature = None

    def __init__(self, path: str | os.PathLike[str] | None, run_dir: str | Path | None = None):
        if path is None or not str(path).strip():
            raise LLMConfigError(
                "llm=files needs llm.path: the directory whose *.md replies and *.py reward "
                "files are the designer's replies (llm=files llm.path=DIR)"
            )
        self.path = Path(path).expanduser()
        if not self.path.is_dir():
            what = "does not exist" if not self.path.exists() else "is not a directory"
            raise LLMConfigError(f"llm.path {str(self.path)!r} {what}")
        names = sorted(
            p.name
            for p in self.path.iterdir()
            if p.suffix in SUFFIXES and not p.name.startswith(".") and p.is_file()
        )
        if not names:
            raise LLMConfigError(
                f"llm.path {str(self.path)!r} holds no *.md or *.py files (the designer's "
                "replies: *.md replies verbatim, *.py reward code)"
            )
        self._texts: list[tuple[str, str]] = []
        for name in names:
            try:
                text = (self.path / name).read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as err:
                raise LLMConfigError(
                    f"llm.path {str(self.path)!r}: cannot read {name!r} as UTF-8 text "
                    f"({type(err).__name__}: {err})"
                ) from None
            self._texts.append((name, reply_text(name, text)))
        self.run_dir = None if run_dir is None else Path(run_dir)
        self._position: int | None = None if self.run_dir is not None else 0

    @property
    def files(self) -> tuple[str, ...]:
        """The names of the files, in the order they are handed out."""
        return tuple(name for name, _ in self._texts)

    @property
    def position(self) -> int:
        """How many files have been handed out in the run (the next is ``position % len``)."""
        if self._position is None:
            self._position = _stored_replies(self.run_dir)
        return self._position

    def reply(self, index: int) -> Reply:
        """The reply of the ``index``-th file handed out in a run (counting from 0, cycling).

        Args:
            index (int): the position.

        Returns:
            Reply: the file's reply, no tokens, no cost; ``note`` names the file.
        """
        name, text = self._texts[index % len(self._texts)]
        return Reply(
            text=text,
            model=MODEL_NAME,
            prompt_tokens=0,
            completion_tokens=0,
            cost_usd=0.0,
            cached=False,
            latency_s=0.0,
            note=f"read from {self.path / name} (llm=files: no model, no tokens, no cost)",
        )

    def generate(self, request: DesignRequest) -> list[Reply]:
        """The next ``request.n`` files' replies (the request's messages are not read).

        Args:
            request (DesignRequest): the request; only ``n`` matters.

        Returns:
            list[Reply]: ``request.n`` replies.
        """
        start = self.position
        self._position = start + request.n
        return [self.reply(start + k) for k in range(request.n)]


def _stored_replies(run_dir: Path | None) -> int:
    """How many replies the run has stored (``rounds/b*/ask*/replies.json``)."""
    if run_dir is None:
        return 0
    count = 0
    for path in sorted(run_dir.glob("rounds/b*/ask*/replies.json")):
        try:
            items = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        count += len(items) if isinstance(items, list) else 0
    return count


__all__ = ["MODEL_NAME", "SUFFIXES", "FileDesigner", "reply_text"]
