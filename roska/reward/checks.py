"""Static checks on a reward's source, before any of it runs.

One text, checked and compiled
------------------------------
A candidate's code is a string: what the LLM's reply holds, or the bytes of a file decoded
strictly as UTF-8 (:func:`read_source`). These checks parse that string, and the compile step
(:mod:`roska.reward.compile`) hands the *same* string, with only its non-function lines blanked,
to TorchScript's compiler. The code is never imported and never runs as Python, in any process:
no module-level Python of a reward runs at all, and what TorchScript compiles is exactly what
was checked. To keep it one text for every reader, :func:`check_text` refuses an encoding
declaration (PEP 263), a byte-order mark and every control or format character but tab and
newline, and the token checks refuse non-ASCII names (Python folds them to NFKC, TorchScript
does not), type comments (TorchScript reads them as annotations) and tabs in indentation.

What the code may be
--------------------
* **module level**: ``import``/``from ... import`` of allowed names, function definitions,
  constant assignments (numbers, strings, ``True``/``False``/``None``, tuples of them) and
  docstrings; each name bound once. TorchScript cannot read module-level variables, so a
  function that reads a constant is refused by the compile step, with the line;
* **functions** only at module level, with no decorator but ``@torch.jit.script`` (the compile
  step applies it itself); parameters annotated with types (:data:`~roska.reward.allowlist.TYPES`,
  string annotations parsed and checked the same way), literal defaults; bodies of assignments,
  ``if``, ``for``, ``return``, ``assert``, ``pass``/``break``/``continue`` and expressions. No
  ``while`` (an unbounded loop would hang training at every env step), ``with``, ``try``,
  ``class``, ``global``, ``lambda``, nested ``def``, or imports inside functions;
* **names resolved by scope**, as Python and TorchScript resolve them: a name read in a function
  is a parameter, a variable of the function, a module-level binding (an import or a
  function), or an allowed builtin (:data:`~roska.reward.allowlist.BUILTINS`); anything else is
  undefined and refused. A variable, parameter, loop or comprehension variable may not shadow a
  module-level name or a builtin, and ``torch``, ``math``, ``Tensor``, ``Tuple``... may not be
  bound to anything but what they are (``import math as torch`` is refused);
* **an allowlist of what may be called** (:mod:`roska.reward.allowlist`): a dotted path through
  a module must be in :data:`~roska.reward.allowlist.PATHS`; an attribute of a value (a tensor,
  a dict, a list) must be in :data:`~roska.reward.allowlist.ATTRIBUTES`; no ``out=`` or
  ``generator=`` argument. In-place operations, uninitialised memory, randomness, files,
  processes, devices, native code and global-state setters are not on the lists. The compile
  step checks the compiled graph against the same lists
  (:data:`~roska.reward.allowlist.GRAPH_OPS`);
* no dunder names and no ``print`` (TorchScript compiles it into a real output op, at every env
  step); no nesting deeper than :data:`MAX_NESTING` levels (the checks below and TorchScript's
  compiler walk the code recursively).

The checks themselves never raise anything but a :class:`~roska.reward.errors.RewardError`:
a ``RecursionError`` or any unexpected exception while checking rejects the candidate, naming it.

The last check is the signature: the reward function's parameters must be names of the task's
reward-input state (:attr:`roska.envs.base.BatchedTask.reward_state_spec`), annotated as
TorchScript will need them (``torch.Tensor`` for tensors, ``float`` for float fields such as
``dt``; an unannotated parameter is a Tensor to TorchScript, so it is accepted for tensor fields
only). The task score is deliberately not an input.

Which function is the reward: the top-level function named ``compute_reward`` (the name the
prompts ask for); if there is none, the single top-level function that returns a tuple (a
``return a, b`` statement or a ``Tuple[...]`` return annotation); none or several is an error.
"""

from __future__ import annotations

import ast
import builtins
import dataclasses
import difflib
import functools
import io
import logging
import os
import re
import tokenize
import unicodedata
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from roska.reward.allowlist import (
    ATTRIBUTES,
    BUILTINS,
    KEYWORDS,
    MODULES,
    PASS_THROUGH,
    PATHS,
    REASONS,
    TYPES,
)
from roska.reward.errors import RewardError, RewardSyntaxError, SignatureError, UnsafeCodeError

if TYPE_CHECKING:
    from roska.envs.base import FieldSpec

#: builtins that reach the interpreter, the file system, the user or the output (named in the
#: feedback; every builtin outside :data:`~roska.reward.allowlist.BUILTINS` is refused)
FORBIDDEN_BUILTINS: frozenset[str] = frozenset(
    {
        "__import__", "breakpoint", "compile", "delattr", "dir", "eval", "exec", "exit",
        "getattr", "globals", "hasattr", "help", "input", "locals", "memoryview", "open",
        "print", "quit", "setattr", "super", "vars",
    }
)

#: rewards may not print: every print is a real output op in the compiled function
_PRINT = (
    "the builtin 'print' is not allowed: a reward must not print (it runs at every env step of "
    "every env copy, and TorchScript compiles print into a real output op); put what you want "
    "to see into the dict of reward terms instead"
)

#: deepest nesting of the syntax tree the checks accept (levels of statements and expressions:
#: ``a + b + c`` is two levels of ``+``); deeper code is refused before any recursive walk of
#: it, so neither the checks nor TorchScript's own recursive compiler can run out of stack
MAX_NESTING = 100

#: names an LLM often uses without importing them; the compile step binds them when the code
#: uses them and does not bind them itself (name -> dotted path of what they stand for)
IMPLICIT_NAMES: dict[str, str] = {
    "torch": "torch",
    "math": "math",
    "Tensor": "torch.Tensor",
    "Tuple": "typing.Tuple",
    "Dict": "typing.Dict",
    "List": "typing.List",
    "Optional": "typing.Optional",
}

_F = TypeVar("_F", bound=Callable[..., Any])
log = logging.getLogger(__name__)
_TENSOR_ANNOTATIONS = frozenset({"torch.Tensor"})
_FLOAT_ANNOTATIONS = frozenset({"float", "builtins.float"})


def decode_source(data: bytes) -> str:
    """Reward code from bytes: decoded strictly as UTF-8, CRLF line ends as LF.

    No encoding declaration in the bytes is ever obeyed (one is refused by :func:`check_text`).

    Raises:
        UnsafeCodeError: the bytes are not valid UTF-8 (naming the offset and line).
    """
    try:
        text = data.decode("utf-8", errors="strict")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise UnsafeCodeError(
            f"The code was rejected by the text check: it is not valid UTF-8 (byte "
            f"{data[err.start]:#04x} at offset {err.start}, line {line}): a reward is plain "
            "UTF-8 text.",
            line=line,
        ) from None
    return text.replace("\r\n", "\n")


def read_source(path: str | os.PathLike[str]) -> str:
    """The reward code of a file: :func:`decode_source` of its bytes.

    Raises:
        UnsafeCodeError: the bytes are not valid UTF-8.
        OSError: the file cannot be read.
    """
    return decode_source(Path(path).read_bytes())


@dataclasses.dataclass(frozen=True)
class RewardSignature:
    """The reward function a source defines.

    Attributes:
        function_name: its name (``compute_reward`` by convention).
        arg_names: its parameters, in order: names of the task's reward-input state.
        line: 1-based line of its ``def``.
    """

    function_name: str
    arg_names: tuple[str, ...]
    line: int = 0


# -- failures of the checks themselves ----------------------------------------------------------
def _rejects_on_failure(cls: type[RewardError], step: str) -> Callable[[_F], _F]:
    """Decorate a check so that any exception it raises becomes a ``cls`` rejection.

    A check must answer with a :class:`RewardError` whatever the code is: a ``RecursionError``
    (code nested more deeply than Python's stack allows) or any unexpected exception rejects the
    candidate, naming the exception, instead of escaping into the caller (a training loop).
    Unexpected exceptions are also logged with their traceback: they may be a bug of the checks.
    """

    def decorate(fn: _F) -> _F:
        @functools.wraps(fn)
        def checked(*args: Any, **kwargs: Any) -> Any:
            try:
                return fn(*args, **kwargs)
            except RewardError:
                raise
            except RecursionError:
                raise cls(
                    f"The code was rejected by {step}: an expression is nested too deeply "
                    "(RecursionError) for the checks to walk it: split long expressions, such as "
                    "a sum of many terms, into several statements."
                ) from None
            except Exception as err:
                log.warning("%s raised on a candidate reward", step, exc_info=True)
                raise cls(
                    f"The code was rejected by {step}, which failed on it with an unexpected "
                    f"{type(err).__name__}: {err}. Write the code more simply."
                ) from None

        return checked  # type: ignore[return-value]

    return decorate


def _too_deep(tree: ast.AST) -> int | None:
    """The line of the first node nested more than :data:`MAX_NESTING` levels deep, or ``None``.

    An explicit walk (no recursion), so it works on code of any depth.
    """
    stack: list[tuple[ast.AST, int, int]] = [(tree, 0, 0)]
    while stack:
        node, depth, line = stack.pop()
        line = getattr(node, "lineno", line) or line
        if depth > MAX_NESTING:
            return line
        stack.extend((child, depth + 1, line) for child in ast.iter_child_nodes(node))
    return None


# -- parsing ---------------------------------------------------------------------------------
@_rejects_on_failure(RewardSyntaxError, "the parser")
def parse_source(source: str, hint: str = "") -> ast.Module:
    """Parse ``source`` into a module.

    Args:
        source: Python source text.
        hint: appended to the feedback on failure (e.g. "the code block is not closed").

    Raises:
        RewardSyntaxError: naming the line, the column and the parser's message.
    """
    try:
        return ast.parse(source, filename="<reward>", type_comments=False)
    except SyntaxError as err:
        line = err.lineno or 0
        text = (err.text or "").rstrip("\n")
        where = f"line {line}" + (f", column {err.offset}" if err.offset else "")
        feedback = f"Syntax error at {where}: {err.msg}."
        if text.strip():
            caret = " " * max((err.offset or 1) - 1, 0) + "^"
            feedback += f"\n    {text}\n    {caret}"
        if hint:
            feedback += f"\n{hint}"
        raise RewardSyntaxError(feedback, line=line or None) from None
    except ValueError as err:  # e.g. null bytes in the source
        raise RewardSyntaxError(f"The code cannot be parsed: {err}.") from None
    except RecursionError:  # the parser's own stack: code nested hundreds of levels deep
        raise RewardSyntaxError(
            "The code cannot be parsed: an expression is nested too deeply (RecursionError): "
            "split long expressions, such as a sum of many terms, into several statements."
        ) from None


# -- which function is the reward --------------------------------------------------------------
def _own_nodes(fn: ast.FunctionDef) -> Iterator[ast.AST]:
    """Nodes of ``fn``'s body, not descending into nested functions or classes."""
    stack: list[ast.AST] = list(fn.body)
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if not isinstance(
                child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef | ast.Lambda
            ):
                stack.append(child)


def returns_tuple(fn: ast.FunctionDef) -> bool:
    """Whether ``fn`` returns a tuple: a ``return a, b`` in its own body or a tuple annotation."""
    ann = fn.returns
    if isinstance(ann, ast.Subscript):
        base = ann.value
        name = base.attr if isinstance(base, ast.Attribute) else getattr(base, "id", "")
        if name in ("Tuple", "tuple"):
            return True
    return any(isinstance(n, ast.Return) and isinstance(n.value, ast.Tuple) for n in _own_nodes(fn))


def has_return(fn: ast.FunctionDef) -> bool:
    """Whether ``fn``'s own body returns a value (a stub such as ``def f(): ...`` does not)."""
    return any(isinstance(n, ast.Return) and n.value is not None for n in _own_nodes(fn))


def reward_function_candidates(
    tree: ast.Module, function_name: str = "compute_reward"
) -> list[ast.FunctionDef]:
    """Top-level functions that may be the reward, by the rule in the module docstring.

    Returns the definitions of ``function_name`` if there are any (the last one is what Python
    keeps), else every top-level function returning a tuple.
    """
    defs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    named = [n for n in defs if n.name == function_name]
    if named:
        return named
    return [n for n in defs if returns_tuple(n)]


def find_reward_function(
    tree: ast.Module, function_name: str = "compute_reward"
) -> ast.FunctionDef:
    """The reward function of ``tree``.

    Raises:
        SignatureError: no candidate, or several tuple-returning functions and none named
            ``function_name``.
    """
    cands = reward_function_candidates(tree, function_name)
    if not cands:
        defs = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
        found = (
            f" (functions found: {', '.join(defs)})" if defs else " (the code defines no function)"
        )
        raise SignatureError(
            f"No reward function found{found}: define a top-level function named "
            f"`{function_name}` that returns (total_reward, {{term_name: term}})."
        )
    if cands[0].name != function_name and len({c.name for c in cands}) > 1:
        names = ", ".join(sorted({c.name for c in cands}))
        raise SignatureError(
            f"No function named `{function_name}`, and several functions return a tuple "
            f"({names}): name the reward function `{function_name}`."
        )
    return cands[-1]


# -- the text ----------------------------------------------------------------------------------
#: PEP 263: a comment on line 1 or 2 matching this declares the file's encoding
_CODING = re.compile(r"^[ \t\f]*#.*?coding[:=]")
#: a type comment, which TorchScript reads as an annotation (``# type: (Tensor) -> Tensor``)
_TYPE_COMMENT = re.compile(r"^#\s*type\s*:")
#: Unicode categories refused anywhere: control and format characters (bidi overrides,
#: zero-width characters), line and paragraph separators
_REFUSED_CATEGORIES = frozenset({"Cc", "Cf", "Zl", "Zp", "Cs", "Co", "Cn"})


def _char_name(ch: str) -> str:
    return f"U+{ord(ch):04X}" + (f" ({unicodedata.name(ch)})" if unicodedata.name(ch, "") else "")


@_rejects_on_failure(UnsafeCodeError, "the text check")
def check_text(source: str) -> None:
    """Refuse text that another reader could read differently from :func:`ast.parse`.

    The static checks parse ``source`` and the compile step compiles the same string, so the
    code they see is one text; this check keeps the text plain, so no reader of it (a person,
    an editor, TorchScript's lexer) can see other code than the checks did:

    * no encoding declaration (PEP 263: ``# coding: utf-7`` on line 1 or 2), no byte-order mark:
      a reward is UTF-8 and says nothing about it;
    * no control or format characters but ``\\t`` and ``\\n`` (``\\r``, form feeds, NUL,
      bidirectional overrides, zero-width characters, Unicode line separators).

    Raises:
        UnsafeCodeError: naming the character (or the declaration) and its line.
    """
    for i, line in enumerate(source.split("\n")[:2], start=1):
        if _CODING.match(line):
            raise UnsafeCodeError(
                f"The code was rejected by the text check: line {i} declares a source encoding "
                f"(PEP 263: {line.strip()[:60]!r}): a reward is plain UTF-8 text and must not "
                "declare an encoding; remove the comment.",
                line=i,
            )
    for i, line in enumerate(source.split("\n"), start=1):
        for ch in line:
            if ch == "\t" or unicodedata.category(ch) not in _REFUSED_CATEGORIES:
                continue
            what = "a carriage return (use \\n line ends)" if ch == "\r" else (
                "a byte-order mark" if ch == "\ufeff" else "a control or format character"
            )
            raise UnsafeCodeError(
                f"The code was rejected by the text check: line {i} holds {what}, "
                f"{_char_name(ch)}: a reward may hold printable text, spaces, tabs and "
                "newlines only.",
                line=i,
            )


def _token_problems(source: str) -> list[tuple[int, int, str]]:
    """Names that are not ASCII, type comments, tabs in indentation: ``(line, col, message)``.

    Python folds non-ASCII identifiers to NFKC (``ｔｏｒｃｈ`` is ``torch``), TorchScript's lexer
    does not; TorchScript reads ``# type:`` comments as annotations, Python does not; tab
    widths are a matter of the reader.
    """
    problems: list[tuple[int, int, str]] = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        line, col = tok.start
        if tok.type == tokenize.NAME and not tok.string.isascii():
            problems.append(
                (line, col, f"the name {tok.string!r} is not ASCII: names must be ASCII")
            )
        elif tok.type == tokenize.COMMENT and _TYPE_COMMENT.match(tok.string):
            problems.append(
                (line, col, "type comments (`# type: ...`) are not allowed: use annotations")
            )
        elif tok.type == tokenize.INDENT and "\t" in tok.string:
            problems.append((line, col, "indentation must be spaces, not tabs"))
    return problems


# -- safety ------------------------------------------------------------------------------------
def _is_dunder(name: str) -> bool:
    return len(name) > 4 and name.startswith("__") and name.endswith("__")


def _is_literal(node: ast.AST | None) -> bool:
    """Numbers, strings, bytes, booleans, None, ``-x``/``+x`` of a number, tuples of literals."""
    if isinstance(node, ast.Constant):
        return True
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        return isinstance(node.operand, ast.Constant) and isinstance(
            node.operand.value, int | float | complex
        )
    if isinstance(node, ast.Tuple):
        return all(_is_literal(e) for e in node.elts)
    return False


def _kind(node: ast.AST) -> str:
    """A few words for a node type, for the feedback."""
    if (
        isinstance(node, ast.expr)
        and not isinstance(node, ast.Call | ast.Lambda)
        and any(isinstance(n, ast.Call) for n in ast.walk(node))
    ):
        return "an expression with a function call"
    names = {
        ast.Call: "a function call",
        ast.Lambda: "a lambda",
        ast.ListComp: "a list comprehension",
        ast.DictComp: "a dict comprehension",
        ast.SetComp: "a set comprehension",
        ast.GeneratorExp: "a generator expression",
        ast.List: "a list",
        ast.Dict: "a dict",
        ast.Set: "a set",
        ast.Name: "a variable",
        ast.Attribute: "an attribute",
        ast.BinOp: "an arithmetic expression",
        ast.Subscript: "a subscript",
        ast.If: "an if statement",
        ast.For: "a for loop",
        ast.While: "a while loop",
        ast.With: "a with statement",
        ast.Try: "a try statement",
        ast.Expr: "an expression statement",
        ast.AugAssign: "an augmented assignment",
        ast.ClassDef: "a class definition",
        ast.FunctionDef: "a function definition",
        ast.AsyncFunctionDef: "an async function",
        ast.Assert: "an assert statement",
        ast.Raise: "a raise statement",
        ast.Delete: "a del statement",
        ast.Import: "an import",
        ast.ImportFrom: "an import",
        ast.NamedExpr: "an assignment expression (:=)",
        ast.Global: "a global statement",
        ast.Nonlocal: "a nonlocal statement",
        ast.Yield: "a yield",
        ast.YieldFrom: "a yield",
        ast.Await: "an await",
        ast.Match: "a match statement",
    }
    for cls, words in names.items():
        if isinstance(node, cls):
            return words
    return f"a {type(node).__name__} node"


def _plain_target(node: ast.AST) -> bool:
    if isinstance(node, ast.Name):
        return True
    return isinstance(node, ast.Tuple | ast.List) and all(_plain_target(e) for e in node.elts)


def _dotted(node: ast.AST) -> tuple[str, list[str]] | None:
    """``a.b.c`` -> ``("a", ["b", "c"])``; ``None`` when not rooted at a plain name."""
    attrs: list[str] = []
    while isinstance(node, ast.Attribute):
        attrs.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return node.id, attrs[::-1]
    return None


_NOT_LISTED = (
    "it is not on the list of what a reward may call (roska.reward.allowlist: the tensor math "
    "of torch, torch.nn.functional, torch.linalg, torch.special, math and typing)"
)
_IN_PLACE = (
    "in-place operations (names ending in '_') are not allowed: a reward computes new tensors; "
    "use the out-of-place form (x.clamp(...) for x.clamp_(...), x = x + y for x.add_(y))"
)
_SPARSE = (
    "sparse tensors are built without checking their indices, so operations on them can read "
    "or write out of bounds; use dense tensors"
)


def _why_not(name: str) -> str:
    """Why the attribute or path segment ``name`` is not allowed (for the feedback)."""
    if name.startswith("_"):
        return "it is private (leading underscore)"
    if name in REASONS:
        return REASONS[name]
    if "sparse" in name.lower():
        return _SPARSE
    if name.endswith("_"):
        return _IN_PLACE
    return _NOT_LISTED


def attribute_problem(name: str) -> str | None:
    """Why the attribute ``name`` may not be read or called on a value, or ``None``.

    A value is a tensor, a dict of terms, a list, a named tuple: its attributes must be in
    :data:`roska.reward.allowlist.ATTRIBUTES` (out-of-place tensor methods and properties,
    container methods).
    """
    if name in ATTRIBUTES:
        return None
    if _is_dunder(name):
        return f"the dunder attribute '.{name}' is not allowed"
    if name.startswith("_"):
        return f"the private attribute '.{name}' is not allowed (leading underscore)"
    return f"'.{name}' is not allowed: {_why_not(name)}"


def path_problem(path: str) -> str | None:
    """Why the dotted ``path`` (rooted at a module) may not be named, or ``None``.

    Read left to right: the longest prefix that is an allowed module
    (:data:`~roska.reward.allowlist.MODULES`), then one name that makes an allowed path
    (:data:`~roska.reward.allowlist.PATHS`), then attributes of that value
    (:func:`attribute_problem`). ``torch.nn.functional.relu`` is allowed, ``torch.nn.Linear``,
    ``torch.ops.aten.save`` and ``torch.os.system`` are not, nor is a module that is only a
    way through (``torch.nn`` alone).
    """
    parts = path.split(".")
    if parts[0] not in MODULES:
        return f"`{parts[0]}` is not a module a reward may use (torch, math, typing)"
    i = 1
    while i < len(parts) and ".".join(parts[: i + 1]) in MODULES:
        i += 1
    module = ".".join(parts[:i])
    if i == len(parts):
        if module in PASS_THROUGH:
            return f"`{module}` is not allowed on its own: {_NOT_LISTED}"
        return None
    name = ".".join(parts[: i + 1])
    if parts[i].startswith("_"):
        return f"the private attribute '.{parts[i]}' is not allowed (leading underscore): `{name}`"
    if name not in PATHS:
        return f"`{name}` is not allowed: {_why_not(parts[i])}"
    for a in parts[i + 1 :]:
        why = attribute_problem(a)
        if why:
            return why
    return None


@dataclasses.dataclass(frozen=True)
class Binding:
    """A name bound at module level.

    Attributes:
        name: the name.
        kind: ``module`` or ``member`` (an import: a module, or a name of an allowed module),
            ``function`` (a ``def``), ``constant`` (an assignment), ``implicit`` (a name of
            :data:`IMPLICIT_NAMES` used without an import).
        path: the dotted path an import (or implicit name) stands for; ``""`` otherwise.
        line: where it is bound (0 for implicit names).
    """

    name: str
    kind: str
    path: str = ""
    line: int = 0

    @property
    def is_import(self) -> bool:
        return self.kind in ("module", "member", "implicit")


def module_bindings(tree: ast.Module) -> dict[str, Binding]:
    """Every name the module's top level binds, with what it stands for.

    Names from :data:`IMPLICIT_NAMES` that the code reads without binding them are included
    (kind ``implicit``). A name bound twice keeps its first binding (the check refuses it).
    """
    bound: dict[str, Binding] = {}
    for b in _bindings_in_order(tree):
        bound.setdefault(b.name, b)
    used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    for name in sorted(IMPLICIT_NAMES):
        if name in used and name not in bound:
            bound[name] = Binding(name, "implicit", IMPLICIT_NAMES[name])
    return bound


def _bindings_in_order(tree: ast.Module) -> Iterator[Binding]:
    for node in tree.body:
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.asname:
                    yield Binding(a.asname, "module", a.name, node.lineno)
                else:
                    root = a.name.split(".")[0]
                    yield Binding(root, "module", root, node.lineno)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for a in node.names:
                yield Binding(a.asname or a.name, "member", f"{node.module}.{a.name}", node.lineno)
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            yield Binding(node.name, "function", "", node.lineno)
        elif isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                for n in ast.walk(t):
                    if isinstance(n, ast.Name):
                        yield Binding(n.id, "constant", "", node.lineno)


def implicit_names(tree: ast.Module) -> list[str]:
    """:data:`IMPLICIT_NAMES` the code reads but does not bind at module level."""
    return sorted(n for n, b in module_bindings(tree).items() if b.kind == "implicit")


def module_aliases(tree: ast.Module) -> dict[str, str]:
    """Names bound to modules or module members: ``{name: dotted path}`` (implicit included)."""
    return {n: b.path for n, b in module_bindings(tree).items() if b.is_import}


def is_script_decorator(node: ast.AST, aliases: Mapping[str, str]) -> bool:
    """Whether a decorator is ``@torch.jit.script`` (under any alias of ``torch``)."""
    d = _dotted(node)
    if d is None:
        return False
    root, attrs = d
    return ".".join([aliases.get(root, root), *attrs]) == "torch.jit.script"


def _stored_names(node: ast.AST) -> Iterator[ast.Name]:
    """Names an assignment target binds (``a``, ``a, b``; not ``a[i]`` or ``a.b``)."""
    if isinstance(node, ast.Name):
        yield node
    elif isinstance(node, ast.Tuple | ast.List):
        for e in node.elts:
            yield from _stored_names(e)
    elif isinstance(node, ast.Starred):
        yield from _stored_names(node.value)


#: statements a function body may hold (anything else is refused, naming it)
_BODY_STATEMENTS = (
    ast.Assign, ast.AugAssign, ast.AnnAssign, ast.Return, ast.If, ast.For, ast.Expr, ast.Pass,
    ast.Break, ast.Continue, ast.Assert,
)
_COMPREHENSIONS = (ast.ListComp, ast.DictComp, ast.SetComp, ast.GeneratorExp)


class _Checker:
    """The safety checks of the module docstring, by scope.

    Module scope: :func:`module_bindings`. Function scope: the parameters and every name the
    body assigns (Python's rule: assigned anywhere means local everywhere in the function).
    Comprehension scope: its targets. A name read resolves local -> module -> builtin; anything
    else is undefined, and so refused: what the compiler will resolve is exactly what was
    checked.
    """

    def __init__(self, tree: ast.Module) -> None:
        self.tree = tree
        self.bindings = module_bindings(tree)
        self.aliases = {n: b.path for n, b in self.bindings.items() if b.is_import}
        self.problems: list[tuple[int, int, str]] = []

    def flag(self, node: ast.AST, message: str) -> None:
        self.problems.append((getattr(node, "lineno", 0), getattr(node, "col_offset", 0), message))

    # -- module level ---------------------------------------------------------------------------
    def run(self) -> None:
        self._check_bound_once()
        for stmt in self.tree.body:
            if isinstance(stmt, ast.Import):
                self._import(stmt)
            elif isinstance(stmt, ast.ImportFrom):
                self._import_from(stmt)
            elif isinstance(stmt, ast.FunctionDef):
                self._function(stmt)
            elif isinstance(stmt, ast.ClassDef):
                self.flag(stmt, f"class definitions are not allowed (class '{stmt.name}'): "
                          "write functions")
            elif isinstance(stmt, ast.AsyncFunctionDef):
                self.flag(stmt, "async functions are not allowed")
            elif isinstance(stmt, ast.Assign | ast.AnnAssign):
                self._constant(stmt)
            elif (
                isinstance(stmt, ast.Expr)
                and isinstance(stmt.value, ast.Constant)
                and (isinstance(stmt.value.value, str) or stmt.value.value is Ellipsis)
            ):
                pass  # a docstring
            else:
                what = _kind(stmt.value) if isinstance(stmt, ast.Expr) else _kind(stmt)
                self.flag(
                    stmt,
                    "only imports, function definitions and constant assignments may appear at "
                    f"module level; found {what}",
                )

    def _check_bound_once(self) -> None:
        first: dict[str, Binding] = {}
        for b in _bindings_in_order(self.tree):
            same = b.name in first and b.is_import and first[b.name].path == b.path
            if b.name in first and not same:
                self.flag(
                    ast.Name(b.name, lineno=b.line, col_offset=0),
                    f"the name '{b.name}' is bound twice at module level (lines "
                    f"{first[b.name].line} and {b.line}): each name may be bound once",
                )
            else:
                first[b.name] = b
            self._check_new_name(ast.Name(b.name, lineno=b.line, col_offset=0), b.name, "name")
            implied = IMPLICIT_NAMES.get(b.name)
            if implied and b.is_import and b.path != implied:
                self.flag(
                    ast.Name(b.name, lineno=b.line, col_offset=0),
                    f"the name '{b.name}' stands for `{implied}`; binding it to `{b.path}` is not "
                    "allowed",
                )
            elif implied and not b.is_import:
                self.flag(
                    ast.Name(b.name, lineno=b.line, col_offset=0),
                    f"the name '{b.name}' stands for `{implied}` and may not be redefined",
                )

    def _check_new_name(self, node: ast.AST, name: str, what: str) -> None:
        """A name the code binds: no dunder, not the name of a refused builtin. (Shadowing an
        allowed builtin, ``sum = ...``, is harmless: checks and compiler both look locally
        first.)"""
        if _is_dunder(name):
            self.flag(node, f"the {what} '{name}' is not allowed (dunder)")
        elif name == "print" or name in FORBIDDEN_BUILTINS:
            self.flag(node, f"the {what} '{name}' is not allowed (a builtin's name)")

    def _check_local_name(self, node: ast.AST, name: str, what: str) -> None:
        """A name a function binds: as :meth:`_check_new_name`, and no module-level name."""
        self._check_new_name(node, name, what)
        b = self.bindings.get(name)
        if b is not None or name in IMPLICIT_NAMES:
            meaning = f"`{b.path}`" if b is not None and b.path else (
                f"`{IMPLICIT_NAMES[name]}`" if b is None else f"the module-level {b.kind}"
            )
            self.flag(
                node,
                f"the {what} '{name}' shadows {meaning} of the same name: choose another name",
            )

    def _import(self, node: ast.Import) -> None:
        for a in node.names:
            if a.name not in MODULES:
                self.flag(node, self._import_refusal(a.name))

    def _import_from(self, node: ast.ImportFrom) -> None:
        if node.level or not node.module:
            self.flag(node, "relative imports are not allowed")
            return
        if node.module not in MODULES:
            self.flag(node, self._import_refusal(node.module))
            return
        for a in node.names:
            if a.name == "*":
                self.flag(
                    node, f"`from {node.module} import *` is not allowed: import names explicitly"
                )
                continue
            path = f"{node.module}.{a.name}"
            if path not in PATHS and path not in MODULES:
                self.flag(node, path_problem(path) or f"`{path}` is not allowed: {_NOT_LISTED}")

    @staticmethod
    def _import_refusal(module: str) -> str:
        root = module.split(".")[0]
        if root not in MODULES:
            return (
                f"import of module '{root}' is not allowed: a reward may import only torch, math "
                "and typing"
            )
        if any(p.startswith("_") for p in module.split(".")):
            return f"'{module}' is a private name (leading underscore)"
        return path_problem(module) or f"`{module}` is not allowed: {_NOT_LISTED}"

    def _constant(self, stmt: ast.Assign | ast.AnnAssign) -> None:
        targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
        if not all(_plain_target(t) for t in targets):
            self.flag(stmt, "a module-level assignment may bind plain names only")
        elif stmt.value is not None and not _is_literal(stmt.value):
            self.flag(
                stmt,
                "a module-level assignment must be a constant (a number, string or tuple "
                f"of them); found {_kind(stmt.value)}",
            )
        if isinstance(stmt, ast.AnnAssign):
            self._annotation(stmt.annotation, "the annotation")

    # -- annotations ----------------------------------------------------------------------------
    def _annotation(self, node: ast.AST | None, what: str) -> None:
        """A type expression whose names are allowed types; a string is parsed and checked."""
        if node is None:
            return
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            try:
                inner = ast.parse(node.value.strip(), mode="eval").body
            except SyntaxError:
                self.flag(node, f"{what} {node.value!r} is not a type expression")
                return
            ast.copy_location(inner, node)
            for n in ast.walk(inner):
                ast.copy_location(n, node)
            self._annotation(inner, what)
            return
        if isinstance(node, ast.Constant) and node.value is None:
            return
        if isinstance(node, ast.Name | ast.Attribute):
            d = _dotted(node)
            if d is None:
                self.flag(node, f"{what} must be a type, found {_kind(node)}")
                return
            root, attrs = d
            b = self.bindings.get(root)
            path = ".".join([b.path if b is not None and b.is_import else root, *attrs])
            if path not in TYPES:
                self.flag(
                    node,
                    f"{what} names `{ast.unparse(node)}`, which is not a type a reward may use "
                    "(torch.Tensor, float, int, bool, str, Tuple, Dict, List, Optional)",
                )
            return
        if isinstance(node, ast.Subscript):
            self._annotation(node.value, what)
            self._annotation(node.slice, what)
            return
        if isinstance(node, ast.Tuple | ast.List):
            for e in node.elts:
                self._annotation(e, what)
            return
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitOr):
            self._annotation(node.left, what)
            self._annotation(node.right, what)
            return
        self.flag(node, f"{what} must be a type (e.g. torch.Tensor or float), found {_kind(node)}")

    # -- functions ------------------------------------------------------------------------------
    def _function(self, fn: ast.FunctionDef) -> None:
        for dec in fn.decorator_list:
            if not is_script_decorator(dec, self.aliases):
                self.flag(
                    dec,
                    f"the decorator `@{ast.unparse(dec)}` is not allowed (only @torch.jit.script, "
                    "which the compile step applies anyway)",
                )
        args = fn.args
        params = [*args.posonlyargs, *args.args, *args.kwonlyargs]
        params += [a for a in (args.vararg, args.kwarg) if a is not None]
        for a in params:
            if a.arg == "self":
                self.flag(
                    a,
                    "the parameter 'self': the reward is a plain function, not a method; take the "
                    "attributes themselves as parameters (self.root_states -> root_states)",
                )
            self._check_local_name(a, a.arg, "parameter name")
            self._annotation(a.annotation, f"the annotation of parameter '{a.arg}'")
        self._annotation(fn.returns, f"the return annotation of '{fn.name}'")
        for d in [*args.defaults, *args.kw_defaults]:
            if d is not None and not _is_literal(d):
                self.flag(d, f"a parameter default must be a constant, found {_kind(d)}")
        local = {a.arg for a in params}
        for node in _function_nodes(fn):
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store | ast.Del):
                if node.id not in local:
                    self._check_local_name(node, node.id, "variable")
                local.add(node.id)
        for stmt in fn.body:
            self._statement(stmt, local)

    def _statement(self, stmt: ast.stmt, scope: set[str]) -> None:
        if isinstance(stmt, ast.Import | ast.ImportFrom):
            self.flag(stmt, "imports are allowed only at the top of the module, not in a function")
            self._import(stmt) if isinstance(stmt, ast.Import) else self._import_from(stmt)
            return
        if isinstance(stmt, ast.While):
            self.flag(
                stmt,
                "while loops are not allowed (a reward runs at every env step and must not loop "
                "unboundedly): use vectorised tensor operations, or a for loop over a fixed range",
            )
            return
        if isinstance(stmt, ast.Global | ast.Nonlocal):
            word = "global" if isinstance(stmt, ast.Global) else "nonlocal"
            self.flag(stmt, f"`{word} {', '.join(stmt.names)}` is not allowed: a reward may not "
                      "keep state")
            return
        if isinstance(stmt, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            self.flag(stmt, f"{_kind(stmt)} inside a function is not allowed: define helpers at "
                      "the top level")
            return
        if not isinstance(stmt, _BODY_STATEMENTS):
            self.flag(stmt, f"{_kind(stmt)} is not allowed in a reward")
            return
        if isinstance(stmt, ast.AnnAssign):
            self._annotation(stmt.annotation, "the annotation")
            for part in (stmt.target, stmt.value):
                if part is not None:
                    self._expression(part, scope)
            return
        for child in ast.iter_child_nodes(stmt):
            if isinstance(child, ast.stmt):
                self._statement(child, scope)
            elif isinstance(child, ast.expr):
                self._expression(child, scope)

    def _expression(self, node: ast.expr, scope: set[str]) -> None:
        stack: list[tuple[ast.AST, set[str]]] = [(node, scope)]
        while stack:
            n, sc = stack.pop()
            if isinstance(n, ast.Lambda | ast.NamedExpr | ast.Yield | ast.YieldFrom | ast.Await):
                self.flag(n, f"{_kind(n)} is not allowed in a reward")
                continue
            if isinstance(n, _COMPREHENSIONS):
                inner = set(sc)
                for gen in n.generators:
                    for t in _stored_names(gen.target):
                        self._check_local_name(t, t.id, "comprehension variable")
                        if t.id in sc:
                            self.flag(t, f"the comprehension variable '{t.id}' shadows the "
                                      "variable of the same name: choose another name")
                        inner.add(t.id)
                stack.extend((c, inner) for c in ast.iter_child_nodes(n))
                continue
            if isinstance(n, ast.Name):
                if isinstance(n.ctx, ast.Load):
                    self._name(n, sc)
                continue
            if isinstance(n, ast.Attribute):
                self._attribute(n, sc, stack)
                continue
            if isinstance(n, ast.Call):
                for kw in n.keywords:
                    if kw.arg is None:
                        self.flag(kw.value, "`**` arguments are not allowed: name each argument")
                    elif kw.arg in KEYWORDS:
                        why = "writes into an existing tensor" if kw.arg == "out" else (
                            "is randomness"
                        )
                        self.flag(kw.value, f"the keyword argument `{kw.arg}=` is not allowed: "
                                  f"it {why}")
            stack.extend((c, sc) for c in ast.iter_child_nodes(n))

    def _name(self, node: ast.Name, scope: set[str]) -> None:
        name = node.id
        b = None if name in scope else self.bindings.get(name)
        if b is not None and b.is_import:
            why = path_problem(b.path)
            if why:
                self.flag(node, why)
            return
        if name in scope or name in self.bindings or name in BUILTINS:
            return
        if _is_dunder(name):
            self.flag(node, f"the dunder name '{name}' is not allowed")
        elif name == "print":
            self.flag(node, _PRINT)
        elif name in FORBIDDEN_BUILTINS or hasattr(builtins, name):
            self.flag(node, f"the builtin '{name}' is not allowed")
        else:
            close = difflib.get_close_matches(name, [*scope, *self.bindings], n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            self.flag(
                node,
                f"the name '{name}' is not defined{hint}: a reward may read its parameters, its "
                "own variables and functions, what it imports from torch, math and typing, and "
                "the builtins " + ", ".join(sorted(BUILTINS)),
            )

    def _attribute(
        self, node: ast.Attribute, scope: set[str], stack: list[tuple[ast.AST, set[str]]]
    ) -> None:
        d = _dotted(node)
        if d is None:  # e.g. x.sum(-1).abs: this attribute, then the object it is read on
            why = attribute_problem(node.attr)
            if why:
                self.flag(node, why)
            stack.append((node.value, scope))
            return
        root, attrs = d
        b = None if root in scope else self.bindings.get(root)
        if root == "self" and root in scope:
            why = None  # the parameter is refused, once
        elif b is not None and b.is_import:
            why = path_problem(".".join([b.path, *attrs]))
        elif b is not None:
            why = f"attributes of the module-level {b.kind} '{root}' are not allowed"
        elif root in BUILTINS and root not in scope:
            why = f"attributes of the builtin '{root}' are not allowed"
        else:
            why = next((w for w in map(attribute_problem, attrs) if w), None)
        if why:
            self.flag(node, why)
        inner: ast.AST = node
        while isinstance(inner, ast.Attribute):
            inner = inner.value
        stack.append((inner, scope))


def _function_nodes(fn: ast.FunctionDef) -> Iterator[ast.AST]:
    """The nodes of ``fn``'s body, not descending into comprehensions (their own scope)."""
    stack: list[ast.AST] = list(fn.body)
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, _COMPREHENSIONS):
            continue
        stack.extend(ast.iter_child_nodes(node))


@_rejects_on_failure(UnsafeCodeError, "the static safety checks")
def check_safety(tree: ast.Module, source: str | None = None) -> None:
    """Run the safety checks of the module docstring on a parsed source.

    Args:
        tree: the parsed source.
        source: its text, for the token-level checks (non-ASCII names, type comments, tabs
            in indentation); :func:`check_source` always passes it.

    Raises:
        UnsafeCodeError: listing every problem found, by line (also when the code is nested
            more than :data:`MAX_NESTING` levels deep, or a check fails on it).
    """
    deep = _too_deep(tree)
    if deep is not None:
        raise UnsafeCodeError(
            f"The code was rejected by the static safety checks: line {deep}: an expression "
            f"is nested too deeply (more than {MAX_NESTING} levels of nested expressions and "
            f"blocks, e.g. a sum of about {MAX_NESTING} terms in one expression): split it "
            "into several statements.",
            line=deep or None,
        )
    checker = _Checker(tree)
    checker.run()
    problems = checker.problems + (_token_problems(source) if source is not None else [])
    if not problems:
        return
    problems = sorted(set(problems))
    lines = [f"line {ln}: {msg}" for ln, _, msg in problems[:8]]
    if len(problems) > 8:
        lines.append(f"... and {len(problems) - 8} more")
    head = "The code was rejected by the static safety checks"
    feedback = f"{head}: {lines[0]}." if len(lines) == 1 else head + ":\n- " + "\n- ".join(lines)
    raise UnsafeCodeError(feedback, line=problems[0][0] or None)


# -- signature ---------------------------------------------------------------------------------
def _annotation_path(node: ast.AST | None, aliases: Mapping[str, str]) -> str | None:
    """Dotted name an annotation refers to (``Tensor`` -> ``torch.Tensor``); ``None`` if absent."""
    if node is None:
        return None
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        text = node.value
        try:
            node = ast.parse(text, mode="eval").body
        except SyntaxError:
            return text
    d = _dotted(node)
    if d is None:
        return ast.unparse(node)
    root, attrs = d
    if root in aliases:
        root = aliases[root]
    elif hasattr(builtins, root) and not attrs:
        return root
    return ".".join([root, *attrs])


def _describe_field(spec: FieldSpec) -> str:
    if spec.kind == "float":
        return "a float"
    shape = (
        ", ".join(["N", *map(str, spec.shape)]) if spec.batched else ", ".join(map(str, spec.shape))
    )
    return f"a tensor [{shape}]"


@_rejects_on_failure(SignatureError, "the signature check")
def check_signature(
    tree: ast.Module,
    spec: Mapping[str, FieldSpec],
    function_name: str = "compute_reward",
) -> RewardSignature:
    """Find the reward function and check its parameters against the task's state ``spec``.

    Raises:
        SignatureError: naming each bad parameter, what it is in the environment and what it
            should be; unknown names come with the list of valid ones.
    """
    fn = find_reward_function(tree, function_name)
    aliases = module_aliases(tree)
    args = fn.args
    problems: list[str] = []
    if args.vararg or args.kwarg:
        problems.append(f"`{fn.name}` must not take *args or **kwargs: name each input")
    if args.kwonlyargs or args.posonlyargs:
        problems.append(
            f"`{fn.name}` must take plain parameters (no keyword-only or positional-only ones)"
        )
    unknown: list[str] = []
    for a in args.args:
        name = a.arg
        field = spec.get(name)
        if name == "self":
            problems.append(
                "parameter 'self': the reward is a plain function, not a method; take the "
                "attributes themselves as parameters (self.root_states -> root_states)"
            )
            continue
        if name == "task_score":
            problems.append(
                "parameter 'task_score': the task score is the fitness the reward is judged by "
                "and is not an input a reward may use"
            )
            continue
        if field is None:
            close = difflib.get_close_matches(name, list(spec), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            problems.append(
                f"parameter '{name}' (line {a.lineno}) is not an attribute of the environment{hint}"
            )
            unknown.append(name)
            continue
        ann = _annotation_path(a.annotation, aliases)
        want = field.annotation()
        if field.kind == "float":
            if ann not in _FLOAT_ANNOTATIONS:
                found = (
                    "no annotation (TorchScript would take it as a Tensor)"
                    if ann is None
                    else f"'{ann}'"
                )
                problems.append(
                    f"parameter '{name}' (line {a.lineno}) is a float in the environment, not a "
                    f"tensor: annotate it `{name}: float` (found {found})"
                )
        elif ann is not None and ann not in _TENSOR_ANNOTATIONS:
            problems.append(
                f"parameter '{name}' (line {a.lineno}) is {_describe_field(field)} in the "
                f"environment: annotate it `{name}: {want}` (found '{ann}')"
            )
    if not problems and not any(
        spec[a.arg].kind == "tensor" and spec[a.arg].batched for a in args.args
    ):
        per_copy = sorted(k for k, f in spec.items() if f.kind == "tensor" and f.batched)
        problems.append(
            f"`{fn.name}` takes no per-copy input, so its reward cannot depend on the env copy "
            "(nor know how many there are): take at least one batched attribute, e.g. "
            + ", ".join(per_copy[:6])
        )
    if problems:
        feedback = (
            f"The signature of `{fn.name}` (line {fn.lineno}) does not match the environment:\n- "
        )
        feedback += "\n- ".join(problems)
        if unknown:
            feedback += "\nValid input names: " + ", ".join(sorted(spec)) + "."
        raise SignatureError(feedback, line=fn.lineno)
    return RewardSignature(fn.name, tuple(a.arg for a in args.args), fn.lineno)


@_rejects_on_failure(UnsafeCodeError, "the static checks")
def check_source(
    source: str,
    spec: Mapping[str, FieldSpec],
    function_name: str = "compute_reward",
) -> RewardSignature:
    """All static checks: text, parse, safety, signature.

    Args:
        source: the reward's Python source (as extracted from a reply, or
            :func:`read_source` of a file).
        spec: the task's :attr:`~roska.envs.base.BatchedTask.reward_state_spec`.
        function_name: the conventional name of the reward function.

    Returns:
        The reward function's name and parameter names.

    Raises:
        RewardSyntaxError, UnsafeCodeError, SignatureError: in that order of checking (the
            text check's refusals are UnsafeCodeErrors); any other exception raised while
            checking (e.g. ``RecursionError``) becomes one of these, naming it.
    """
    check_text(source)
    tree = parse_source(source)
    check_safety(tree, source)
    return check_signature(tree, spec, function_name)


__all__ = [
    "FORBIDDEN_BUILTINS",
    "IMPLICIT_NAMES",
    "MAX_NESTING",
    "Binding",
    "RewardSignature",
    "attribute_problem",
    "check_safety",
    "check_signature",
    "check_source",
    "check_text",
    "decode_source",
    "find_reward_function",
    "implicit_names",
    "module_aliases",
    "module_bindings",
    "parse_source",
    "path_problem",
    "read_source",
]
