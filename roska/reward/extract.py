"""Find the reward code in an LLM reply.

Rules (the same for an LLM's reply and for the offline designer's):

* Code is what sits in **fenced blocks**: ```` ```python ````, ```` ```py ````, ```` ```python3 ````
  or a bare ```` ``` ```` (``~~~`` fences too; fences may be indented, e.g. inside a list). Blocks
  tagged with another language (```` ```bash ````, ```` ```text ````) are not code. Text outside
  fences is never taken as code: a reply without a fenced block is a :class:`NoCodeError`, even
  when it contains a ``def``.
* An **unclosed** fence (a reply cut off by the token limit, or a forgotten closing fence) runs to
  the end of the reply; if what it holds does not parse, the syntax error says the block was not
  closed.
* The **reward block** is the last block that defines the reward function (``compute_reward``, or
  failing that the single top-level function returning a tuple, see
  :func:`roska.reward.checks.reward_function_candidates`) with a body that returns a value; the
  last, because replies that show a draft and then a corrected version put the final one last;
  stubs such as ``def compute_reward(...): ...`` (the signature example of a prompt) are skipped.
* **Helpers**: functions the reward block calls but does not define are taken from the other
  blocks that define them, the nearest earlier block first, then later ones, transitively; only
  from blocks whose top level is imports, functions and constants (never from a block that runs
  something, such as a usage example). The extracted code is then: the import statements of the
  blocks involved, the helper definitions, and the reward block verbatim.
"""

from __future__ import annotations

import ast
import builtins
import dataclasses
import re
import textwrap

from roska.reward.checks import (
    IMPLICIT_NAMES,
    has_return,
    parse_source,
    reward_function_candidates,
)
from roska.reward.errors import NoCodeError, RewardSyntaxError, SignatureError

#: info-string languages that mean Python (compared lower-case); "" is a bare fence
PYTHON_TAGS = frozenset({"", "python", "py", "python3", "py3", "pytorch", "torch", "torchscript"})

_OPEN = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})[ \t]*(?P<info>[^\n]*)$")


@dataclasses.dataclass(frozen=True)
class CodeBlock:
    """One fenced block of a reply.

    Attributes:
        text: its content, dedented, with a trailing newline.
        lang: the info string's first word, lower-case (``""`` for a bare fence).
        line: 1-based line of the opening fence in the reply.
        closed: whether a closing fence was found.
    """

    text: str
    lang: str
    line: int
    closed: bool = True

    @property
    def is_python(self) -> bool:
        return self.lang in PYTHON_TAGS


def code_blocks(reply: str) -> list[CodeBlock]:
    """All fenced blocks of ``reply``, in order (of any language)."""
    lines = reply.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    blocks: list[CodeBlock] = []
    i = 0
    while i < len(lines):
        m = _OPEN.match(lines[i])
        info = m.group("info").strip() if m else ""
        # A backtick fence's info string may not contain backticks (CommonMark): "```x```" is
        # inline code, not a fence.
        if not m or (m.group("fence")[0] == "`" and "`" in info):
            i += 1
            continue
        fence, indent = m.group("fence"), len(m.group("indent").expandtabs())
        lang = info.split()[0].strip("{}.").lower() if info else ""
        close = re.compile(rf"^[ \t]*{re.escape(fence[0])}{{{len(fence)},}}[ \t]*$")
        body: list[str] = []
        j = i + 1
        while j < len(lines) and not close.match(lines[j]):
            body.append(_strip_indent(lines[j], indent))
            j += 1
        closed = j < len(lines)
        text = textwrap.dedent("\n".join(body)).strip("\n")
        blocks.append(CodeBlock(text + "\n" if text else "", lang, i + 1, closed))
        i = j + 1
    return blocks


def _strip_indent(line: str, indent: int) -> str:
    """Remove up to ``indent`` columns of leading whitespace (the fence's own indentation)."""
    n = 0
    while n < len(line) and n < indent and line[n] in " \t":
        n += 1
    return line[n:]


@dataclasses.dataclass
class _Parsed:
    block: CodeBlock
    tree: ast.Module | None
    error: RewardSyntaxError | None


def _parse(block: CodeBlock) -> _Parsed:
    hint = (
        ""
        if block.closed
        else "The code block is not closed (no closing ``` fence): the reply may have been cut off."
    )
    try:
        return _Parsed(block, parse_source(block.text, hint=hint), None)
    except RewardSyntaxError as err:
        return _Parsed(block, None, err)


def _defines(block_text: str, function_name: str) -> bool:
    return re.search(rf"^\s*def\s+{re.escape(function_name)}\s*\(", block_text, re.M) is not None


def _is_library_block(tree: ast.Module) -> bool:
    """Top level is only imports, functions, constant assignments and docstrings."""
    for stmt in tree.body:
        if isinstance(stmt, ast.Import | ast.ImportFrom | ast.FunctionDef):
            continue
        if isinstance(stmt, ast.Assign | ast.AnnAssign) and not any(
            isinstance(n, ast.Call) for n in ast.walk(stmt)
        ):
            continue
        if isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant):
            continue
        return False
    return True


def _called_names(nodes: list[ast.stmt]) -> set[str]:
    return {
        n.func.id
        for stmt in nodes
        for n in ast.walk(stmt)
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)
    }


def _top_level_names(tree: ast.Module) -> set[str]:
    names: set[str] = set()
    for stmt in tree.body:
        if isinstance(stmt, ast.FunctionDef | ast.ClassDef | ast.AsyncFunctionDef):
            names.add(stmt.name)
        elif isinstance(stmt, ast.Import | ast.ImportFrom):
            names.update(a.asname or a.name.split(".")[0] for a in stmt.names)
        elif isinstance(stmt, ast.Assign | ast.AnnAssign):
            targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
            names.update(n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name))
    return names


def _segment(text: str, node: ast.stmt) -> str:
    """Source lines of a top-level statement, decorators included."""
    start = min([node.lineno, *(d.lineno for d in getattr(node, "decorator_list", []))])
    lines = text.split("\n")
    return "\n".join(lines[start - 1 : node.end_lineno])


def _with_helpers(chosen: _Parsed, others: list[_Parsed]) -> str:
    """The chosen block, preceded by the helper functions it needs from ``others``."""
    assert chosen.tree is not None
    defined = _top_level_names(chosen.tree) | set(dir(builtins)) | set(IMPLICIT_NAMES)
    missing = _called_names(chosen.tree.body) - defined
    helpers: list[tuple[_Parsed, ast.FunctionDef]] = []
    while missing:
        name = missing.pop()
        for p in others:
            assert p.tree is not None
            fn = next(
                (s for s in p.tree.body if isinstance(s, ast.FunctionDef) and s.name == name), None
            )
            if fn is not None:
                helpers.append((p, fn))
                defined.add(name)
                missing |= _called_names([fn]) - defined
                break
    if not helpers:
        return chosen.block.text
    sources = {id(p): p for p, _ in helpers}
    imports: list[str] = []
    for p in [*sources.values(), chosen]:
        assert p.tree is not None
        for stmt in p.tree.body:
            if isinstance(stmt, ast.Import | ast.ImportFrom):
                seg = _segment(p.block.text, stmt)
                if seg not in imports:
                    imports.append(seg)
    # Helpers in reply order, so the result reads as the LLM wrote it.
    helpers.sort(key=lambda h: (h[0].block.line, h[1].lineno))
    parts = ["\n".join(imports)] if imports else []
    parts += [_segment(p.block.text, fn) for p, fn in helpers]
    parts.append(chosen.block.text.rstrip("\n"))
    return "\n\n\n".join(parts) + "\n"


def extract_code(reply: str, function_name: str = "compute_reward") -> str:
    """The reward code of an LLM reply, by the rules of the module docstring.

    Args:
        reply: the reply's text (markdown).
        function_name: the conventional name of the reward function.

    Returns:
        Python source: the reward block, plus the helpers it calls from other blocks.

    Raises:
        NoCodeError: no fenced Python block.
        RewardSyntaxError: the block that should hold the reward does not parse.
        SignatureError: blocks parse, but none defines a reward function, or several functions
            could be it.
    """
    blocks = code_blocks(reply)
    python = [b for b in blocks if b.is_python and b.text.strip()]
    if not python:
        tags = sorted({b.lang for b in blocks if not b.is_python})
        hint = (
            f" (found blocks tagged {', '.join(repr(t) for t in tags)}, which are not Python)"
            if tags
            else ""
        )
        if re.search(r"^\s*def\s+\w+\s*\(", reply, re.M) and not blocks:
            hint = " (a `def` appears in the text, but outside any code fence)"
        raise NoCodeError(
            f"The reply contains no Python code block{hint}: put the complete reward function "
            "in a fenced block, ```python ... ```."
        )
    parsed = [_parse(b) for b in python]
    good = [p for p in parsed if p.tree is not None]

    def reward_defs(p: _Parsed) -> list[ast.FunctionDef]:
        assert p.tree is not None
        return reward_function_candidates(p.tree, function_name)

    # 1. blocks that define `function_name`; 2. a block that tries to but does not parse;
    # 3. the blocks that define a tuple-returning function, if all agree on one name.
    broken = [p for p in parsed if p.error is not None]
    named = [p for p in good if any(f.name == function_name for f in reward_defs(p))]
    if not named:
        likely = [p for p in broken if _defines(p.block.text, function_name)]
        if likely:
            assert likely[-1].error is not None
            raise likely[-1].error
        names = {f.name for p in good for f in reward_defs(p)}
        if len(names) > 1:
            raise SignatureError(
                f"No function named `{function_name}`, and several functions return a tuple "
                f"({', '.join(sorted(names))}): name the reward function `{function_name}`."
            )
        named = [p for p in good if reward_defs(p)]
    if not named:
        if broken:
            assert broken[-1].error is not None
            raise broken[-1].error
        raise SignatureError(
            f"No code block defines a reward function: define `{function_name}` returning "
            "(total_reward, {term_name: term})."
        )
    complete = [p for p in named if any(has_return(f) for f in reward_defs(p))]
    chosen = (complete or named)[-1]
    idx = parsed.index(chosen)
    # Helper sources: library-like blocks, nearest earlier first, then later ones.
    order = list(reversed(parsed[:idx])) + parsed[idx + 1 :]
    others = [p for p in order if p.tree is not None and _is_library_block(p.tree)]
    return _with_helpers(chosen, others)


__all__ = ["CodeBlock", "PYTHON_TAGS", "code_blocks", "extract_code"]
