"""Static checks on a reward's source, before any of it runs.

What runs, and when
-------------------
A candidate's code runs twice: once as Python when its module is imported (only the module's top
level: imports, ``def`` statements with their annotations and defaults, constant assignments), and
then as TorchScript, which compiles the function bodies into its own restricted language. Function
bodies never run as Python. The checks below therefore restrict

* the **module level** to ``import``/``from ... import`` of the allowed modules, function
  definitions, constant assignments (numbers, strings, ``True``/``False``/``None``, tuples of them)
  and docstrings, so importing the module cannot do anything but bind names; ``def`` annotations
  must be type expressions and defaults literals, because both are evaluated at import (constants
  are safe to allow, but TorchScript cannot read module-level variables, so a function that reads
  one is refused by the compile step, with the line);
* **everything**, bodies included, to what a reward needs, since TorchScript can reach native code
  through ``torch.ops``/``torch.classes`` and Python through ``@torch.jit.ignore``:

  - only ``torch``, ``math`` and ``typing`` (and their submodules) may be imported;
  - no dunder names or attributes (``__class__``, ``__import__``, ``__builtins__``...), and no
    attribute with a leading underscore at all (``torch._C``, ``x._version``, ``torch._dynamo``):
    private APIs are where the escape hatches live, and no reward needs one;
  - no builtins that reach the interpreter or the outside (:data:`FORBIDDEN_BUILTINS`), and no
    ``print``: a reward runs at every env step, and TorchScript compiles ``print`` into a real
    output op;
  - a denylist of torch modules and functions that reach files, processes, the network, native
    code or global state (:data:`DENIED_TORCH_APIS`, plus any ``torch.set_*``). A denylist (rather
    than an allowlist of tensor functions) keeps the whole math surface of torch available to the
    LLM; combined with the no-underscore rule and TorchScript's own refusal of arbitrary Python,
    what it leaves open is pure tensor computation. Dotted names are followed through the real
    modules (without running anything), because modules re-export others: ``torch.os`` is
    :mod:`os` and ``F.torch.load`` is ``torch.load``; every module on the way must be allowed;
  - no API that reaches memory unchecked, as an attribute of anything (a tensor method or a
    torch function: :data:`FORBIDDEN_ATTRIBUTES`, :func:`attribute_problem`): raw storage and
    pointers (``storage``, ``data_ptr``, ``from_file``, ``frombuffer``, dlpack), arbitrary
    strides (``as_strided*``, ``empty_strided``, ``set_``), in-place resizing (``resize_``...),
    ``segment_reduce`` (its ``unsafe=True``), and sparse tensors (any name containing
    ``sparse``: torch builds them without checking their indices, so they can write out of
    bounds);
  - no ``class``, ``global``, ``nonlocal``; no decorator but ``@torch.jit.script`` (which the
    compile step applies itself: it is commented out in the module file);
  - no ``while`` loops. A vectorised reward never needs one, and an unbounded ``while`` is the
    easiest way to hang training at every env step. ``for`` loops (over ``range``, lists, dicts)
    stay allowed; a slow one is caught by the dry run's time bound;
  - no nesting deeper than :data:`MAX_NESTING` levels (a sum of a hundred terms in one
    expression): the checks below and TorchScript's compiler walk the code recursively.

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
import importlib
import inspect
import logging
import sys
from collections.abc import Callable, Iterator, Mapping
from types import ModuleType
from typing import TYPE_CHECKING, Any, TypeVar

from roska.reward.errors import RewardError, RewardSyntaxError, SignatureError, UnsafeCodeError

if TYPE_CHECKING:
    from roska.envs.base import FieldSpec

#: top-level modules a reward may import (submodules included, minus the denylist)
ALLOWED_MODULES: tuple[str, ...] = ("torch", "math", "typing")

#: dotted torch paths a reward may not reach (the path itself and everything below it)
DENIED_TORCH_APIS: tuple[str, ...] = (
    # files and serialisation
    "torch.save",
    "torch.load",
    "torch.from_file",
    "torch.get_file_path",
    "torch.import_ir_module",  # loads TorchScript from a file or a buffer
    "torch.import_ir_module_from_buffer",
    "torch.serialization",
    "torch.storage",
    "torch.Storage",
    "torch.UntypedStorage",
    "torch.TypedStorage",
    "torch.package",
    "torch.hub",
    "torch.onnx",
    "torch.export",
    # native code, custom ops, compilers
    "torch.ops",
    "torch.classes",
    "torch.library",
    "torch.utils",
    "torch.jit",
    "torch.fx",
    "torch.compile",
    "torch.compiler",
    "torch.overrides",
    "torch.ao",
    "torch.quantization",
    # processes, threads, devices, the network
    "torch.distributed",
    "torch.multiprocessing",
    "torch.prepare_multiprocessing_environment",
    "torch.futures",
    "torch.fork",  # TorchScript's asynchronous tasks (torch.jit.fork, under another name)
    "torch.wait",
    "torch.cuda",
    "torch.backends",
    "torch.mps",
    "torch.xpu",
    "torch.mtia",
    "torch.cpu",
    "torch.accelerator",
    "torch.amp",
    "torch.profiler",
    "torch.monitor",
    "torch.testing",
    # global state
    "torch.manual_seed",
    "torch.seed",
    "torch.random",
    "torch.use_deterministic_algorithms",
    "torch.autograd",
    # modules (parameters, hooks): a reward is a function; torch.nn.functional stays allowed
    "torch.nn",
)

#: exceptions to :data:`DENIED_TORCH_APIS` (a path below a denied one that stays allowed)
ALLOWED_TORCH_APIS: tuple[str, ...] = (
    "torch.nn.functional",
    "torch.jit.annotate",  # a TorchScript type hint: torch.jit.annotate(List[Tensor], [])
    "torch.jit.is_scripting",
)

#: builtins that reach the interpreter, the file system, the user or the output
FORBIDDEN_BUILTINS: frozenset[str] = frozenset(
    {
        "__import__",
        "breakpoint",
        "compile",
        "delattr",
        "dir",
        "eval",
        "exec",
        "exit",
        "getattr",
        "globals",
        "hasattr",
        "help",
        "input",
        "locals",
        "memoryview",
        "open",
        "print",
        "quit",
        "setattr",
        "super",
        "vars",
    }
)

_RAW_MEMORY = (
    "it reaches a tensor's raw memory (its storage, a pointer, shared or mapped memory, an "
    "outside buffer), which torch does not check"
)
_STRIDES = (
    "it views memory with any sizes, strides and offset, unchecked against the tensor's "
    "memory, so it can read or write out of bounds"
)
_RESIZE = (
    "it resizes a tensor's memory in place: new elements are uninitialised memory, and views "
    "of the tensor are left pointing at memory it may no longer own"
)
_SPARSE = (
    "sparse tensors are built without checking their indices (torch skips the check by "
    "default), so operations on them can read or write out of bounds; use dense tensors"
)

#: attribute names refused on any object, as tensor methods and as torch functions alike
#: (``x.as_strided(...)``, ``torch.as_strided(...)``, ``from torch import as_strided``): APIs
#: that reach memory unchecked (name -> why); see also :func:`attribute_problem`
FORBIDDEN_ATTRIBUTES: dict[str, str] = {
    # raw memory, files, outside buffers
    "from_file": _RAW_MEMORY,
    "frombuffer": _RAW_MEMORY,
    "from_dlpack": _RAW_MEMORY,
    "to_dlpack": _RAW_MEMORY,
    "storage": _RAW_MEMORY,
    "untyped_storage": _RAW_MEMORY,
    "share_memory_": _RAW_MEMORY,
    "data_ptr": _RAW_MEMORY,
    "const_data_ptr": _RAW_MEMORY,
    # arbitrary strides and offsets
    "as_strided": _STRIDES,
    "as_strided_": _STRIDES,
    "as_strided_copy": _STRIDES,
    "as_strided_scatter": _STRIDES,
    "empty_strided": (
        "it allocates uninitialised memory with any strides (elements may overlap)"
    ),
    "new_empty_strided": (
        "it allocates uninitialised memory with any strides (elements may overlap)"
    ),
    "set_": (
        "it points a tensor at other memory with any offset, sizes and strides, unchecked, "
        "so it can read or write out of bounds"
    ),
    "resize": _RESIZE,
    "resize_": _RESIZE,
    "resize_as": _RESIZE,
    "resize_as_": _RESIZE,
    # unchecked indices
    "segment_reduce": (
        "with unsafe=True it skips the checks of its lengths and offsets, which can then read "
        "out of bounds"
    ),
    # operations only on sparse tensors (names with "sparse" are refused by the rule below)
    "hspmm": _SPARSE,
    "smm": _SPARSE,
    "sspaddmm": _SPARSE,
}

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

_MISSING = object()
_F = TypeVar("_F", bound=Callable[..., Any])
log = logging.getLogger(__name__)
_TENSOR_ANNOTATIONS = frozenset({"torch.Tensor"})
_FLOAT_ANNOTATIONS = frozenset({"float", "builtins.float"})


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


def _is_type_expr(node: ast.AST | None) -> bool:
    """An annotation that is a type expression (evaluating it has no side effect)."""
    if node is None:
        return True
    if isinstance(node, ast.Name | ast.Constant):
        return True
    if isinstance(node, ast.Attribute):  # a dotted name only, not an attribute of a call
        return _dotted(node) is not None
    if isinstance(node, ast.Subscript):
        return _is_type_expr(node.value) and _is_type_expr(node.slice)
    if isinstance(node, ast.Tuple | ast.List):
        return all(_is_type_expr(e) for e in node.elts)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitOr):
        return _is_type_expr(node.left) and _is_type_expr(node.right)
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
        ast.AsyncFunctionDef: "an async function",
        ast.Assert: "an assert statement",
        ast.Raise: "a raise statement",
        ast.Delete: "a del statement",
    }
    for cls, words in names.items():
        if isinstance(node, cls):
            return words
    return f"a {type(node).__name__} node"


def _plain_target(node: ast.AST) -> bool:
    if isinstance(node, ast.Name):
        return True
    return isinstance(node, ast.Tuple | ast.List) and all(_plain_target(e) for e in node.elts)


def _import_problem(path: str, check_denied: bool = True) -> str | None:
    """Why importing dotted ``path`` is refused, or ``None`` if it is allowed."""
    parts = path.split(".")
    if parts[0] not in ALLOWED_MODULES:
        return (
            f"import of module '{parts[0]}' is not allowed: a reward may import only "
            f"{', '.join(ALLOWED_MODULES)}"
        )
    if any(p.startswith("_") for p in parts):
        return f"'{path}' is a private name (leading underscore)"
    for p in parts[1:]:
        why = attribute_problem(p)
        if why:
            return why
    return _resolve_problem(path) if check_denied else None


def _leads_to_allowed(module_name: str) -> bool:
    return any(a.startswith(module_name + ".") for a in ALLOWED_TORCH_APIS)


def _resolve_problem(path: str) -> str | None:
    """Why dotted ``path`` (rooted at an allowed module) is refused, or ``None``.

    The path is followed through the real modules, without running anything
    (``inspect.getattr_static``), because modules re-export others: ``torch.os`` is :mod:`os`,
    ``torch.nn.functional.torch.load`` is ``torch.load``. Every module passed through must be an
    allowed one, and the object reached is judged by its canonical name.
    """
    parts = path.split(".")
    obj: Any = sys.modules.get(parts[0]) or importlib.import_module(parts[0])
    canon = parts[0]
    for i, seg in enumerate(parts[1:], start=2):
        value = _MISSING if obj is None else inspect.getattr_static(obj, seg, _MISSING)
        if isinstance(value, ModuleType):
            name = value.__name__
            names = name.split(".")
            if names[0] not in ALLOWED_MODULES or any(n.startswith("_") for n in names):
                shown = ".".join(parts[:i])
                return f"`{shown}` is the module '{name}', which a reward may not use"
            if _denied(name) and not _leads_to_allowed(name):
                return _denied(name)
            canon = name
        else:
            canon = f"{canon}.{seg}"
        obj = None if value is _MISSING else value
    # a function re-exported under another name is judged by its own name too
    own = getattr(obj, "__name__", None) if callable(obj) else None
    return _denied(canon) or (attribute_problem(own) if isinstance(own, str) else None)


def attribute_problem(name: str) -> str | None:
    """Why the attribute (tensor method, torch function or module) ``name`` is refused, or ``None``.

    :data:`FORBIDDEN_ATTRIBUTES`, and any name containing ``sparse`` (``torch.sparse``,
    ``torch.sparse_coo_tensor``, the sparse layouts, ``Tensor.to_sparse*``, ``sparse_mask``...).
    """
    why = FORBIDDEN_ATTRIBUTES.get(name)
    if why is None and "sparse" in name.lower():
        why = _SPARSE
    return None if why is None else f"'.{name}' is not allowed: {why}"


def _denied(path: str) -> str | None:
    """Why the torch API at dotted ``path`` is refused, or ``None``."""
    if not path.startswith("torch."):
        return None
    if any(path == a or path.startswith(a + ".") for a in ALLOWED_TORCH_APIS):
        return None
    for d in DENIED_TORCH_APIS:
        if path == d or path.startswith(d + "."):
            return (
                f"`{d}` is not allowed: a reward may not use torch APIs that reach files, "
                "processes, the network, native code or global state"
            )
    second = path.split(".")[1]
    if second.startswith("set_") or second.endswith("Storage"):
        return (
            f"`torch.{second}` is not allowed: a reward may not change torch's global state "
            "or storage"
        )
    return None


def module_aliases(tree: ast.Module) -> dict[str, str]:
    """Names bound to modules or module members: ``{local name: dotted path}``.

    Includes :data:`IMPLICIT_NAMES` that the code uses without binding them.
    """
    aliases: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.asname:
                    aliases[a.asname] = a.name
                else:
                    root = a.name.split(".")[0]
                    aliases[root] = root
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            for a in node.names:
                aliases[a.asname or a.name] = f"{node.module}.{a.name}"
    for name in implicit_names(tree):
        aliases.setdefault(name, IMPLICIT_NAMES[name])
    return aliases


def module_bindings(tree: ast.Module) -> set[str]:
    """Names the module's top level binds (imports, defs, assignments)."""
    bound: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            for a in node.names:
                bound.add(a.asname or a.name.split(".")[0])
        elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            bound.add(node.name)
        elif isinstance(node, ast.Assign | ast.AnnAssign | ast.AugAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                bound.update(n.id for n in ast.walk(t) if isinstance(n, ast.Name))
    return bound


def implicit_names(tree: ast.Module) -> list[str]:
    """:data:`IMPLICIT_NAMES` the code reads but does not bind at module level."""
    bound = module_bindings(tree)
    used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    return sorted(n for n in IMPLICIT_NAMES if n in used and n not in bound)


def _dotted(node: ast.AST) -> tuple[str, list[str]] | None:
    """``a.b.c`` -> ``("a", ["b", "c"])``; ``None`` when not rooted at a plain name."""
    attrs: list[str] = []
    while isinstance(node, ast.Attribute):
        attrs.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return node.id, attrs[::-1]
    return None


def is_script_decorator(node: ast.AST, aliases: Mapping[str, str]) -> bool:
    """Whether a decorator is ``@torch.jit.script`` (under any alias of ``torch``)."""
    d = _dotted(node)
    if d is None:
        return False
    root, attrs = d
    return ".".join([aliases.get(root, root), *attrs]) == "torch.jit.script"


class _SafetyVisitor(ast.NodeVisitor):
    def __init__(self, aliases: Mapping[str, str]) -> None:
        self.aliases = aliases
        self.problems: list[tuple[int, int, str]] = []

    def flag(self, node: ast.AST, message: str) -> None:
        self.problems.append((getattr(node, "lineno", 0), getattr(node, "col_offset", 0), message))

    # module structure
    def check_module(self, tree: ast.Module) -> None:
        for stmt in tree.body:
            if isinstance(stmt, ast.Import | ast.ImportFrom | ast.FunctionDef | ast.ClassDef):
                pass  # checked when visited (a class is refused there)
            elif isinstance(stmt, ast.Assign | ast.AnnAssign):
                targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
                if not all(_plain_target(t) for t in targets):
                    self.flag(stmt, "a module-level assignment may bind plain names only")
                elif stmt.value is not None and not _is_literal(stmt.value):
                    self.flag(
                        stmt,
                        "a module-level assignment must be a constant (a number, string or tuple "
                        f"of them); found {_kind(stmt.value)}",
                    )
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
        self.visit(tree)

    # statements
    def visit_Import(self, node: ast.Import) -> None:
        for a in node.names:
            why = _import_problem(a.name)
            if why:
                self.flag(node, why)
            if a.asname and (_is_dunder(a.asname) or a.asname in FORBIDDEN_BUILTINS):
                self.flag(node, f"the alias '{a.asname}' is not allowed")

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level or not node.module:
            self.flag(node, "relative imports are not allowed")
            return
        # Only the root and privacy of the module itself: `from torch.nn import functional`
        # is fine although `torch.nn` as a whole is denied; the imported names decide.
        why = _import_problem(node.module, check_denied=False)
        if why:
            self.flag(node, why)
            return
        for a in node.names:
            if a.name == "*":
                self.flag(
                    node, f"`from {node.module} import *` is not allowed: import names explicitly"
                )
                continue
            why = _import_problem(f"{node.module}.{a.name}")
            if why:
                self.flag(node, why)
            if a.asname and (_is_dunder(a.asname) or a.asname in FORBIDDEN_BUILTINS):
                self.flag(node, f"the alias '{a.asname}' is not allowed")

    def visit_FunctionDef(self, node: ast.FunctionDef) -> None:
        if _is_dunder(node.name) or node.name in FORBIDDEN_BUILTINS:
            self.flag(node, f"the function name '{node.name}' is not allowed")
        for dec in node.decorator_list:
            if not is_script_decorator(dec, self.aliases):
                self.flag(
                    dec,
                    f"the decorator `@{ast.unparse(dec)}` is not allowed (only @torch.jit.script, "
                    "which the compile step applies anyway)",
                )
        args = node.args
        for a in [*args.posonlyargs, *args.args, *args.kwonlyargs, args.vararg, args.kwarg]:
            if a is None:
                continue
            if _is_dunder(a.arg):
                self.flag(a, f"the parameter name '{a.arg}' is not allowed")
            if not _is_type_expr(a.annotation):
                self.flag(
                    a,
                    f"the annotation of parameter '{a.arg}' must be a type (e.g. torch.Tensor "
                    f"or float), found {_kind(a.annotation)}",
                )
            elif a.annotation is not None:
                self.visit(a.annotation)
        if not _is_type_expr(node.returns):
            self.flag(
                node,
                f"the return annotation of '{node.name}' must be a type, "
                f"found {_kind(node.returns)}",
            )
        elif node.returns is not None:
            self.visit(node.returns)
        for d in [*args.defaults, *args.kw_defaults]:
            if d is not None and not _is_literal(d):
                self.flag(d, f"a parameter default must be a constant, found {_kind(d)}")
            elif d is not None:
                self.visit(d)
        for stmt in node.body:
            self.visit(stmt)

    def visit_AsyncFunctionDef(self, node: ast.AsyncFunctionDef) -> None:
        self.flag(node, "async functions are not allowed")

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        self.flag(node, f"class definitions are not allowed (class '{node.name}'): write functions")

    def visit_Global(self, node: ast.Global) -> None:
        self.flag(
            node, f"`global {', '.join(node.names)}` is not allowed: a reward may not keep state"
        )

    def visit_Nonlocal(self, node: ast.Nonlocal) -> None:
        self.flag(node, f"`nonlocal {', '.join(node.names)}` is not allowed")

    def visit_While(self, node: ast.While) -> None:
        self.flag(
            node,
            "while loops are not allowed (a reward runs at every env step and must not loop "
            "unboundedly): use vectorised tensor operations, or a for loop over a fixed range",
        )
        self.generic_visit(node)

    # expressions
    def visit_Name(self, node: ast.Name) -> None:
        if _is_dunder(node.id):
            self.flag(node, f"the dunder name '{node.id}' is not allowed")
        elif node.id == "print":
            self.flag(node, _PRINT)
        elif node.id in FORBIDDEN_BUILTINS:
            self.flag(node, f"the builtin '{node.id}' is not allowed")

    def visit_arg(self, node: ast.arg) -> None:  # lambda parameters
        if _is_dunder(node.arg):
            self.flag(node, f"the parameter name '{node.arg}' is not allowed")

    def _check_attr(self, node: ast.AST, attr: str) -> None:
        if _is_dunder(attr):
            self.flag(node, f"the dunder attribute '.{attr}' is not allowed")
        elif attr.startswith("_"):
            self.flag(node, f"the private attribute '.{attr}' is not allowed (leading underscore)")
        else:
            why = attribute_problem(attr)
            if why:
                self.flag(node, why)

    def visit_Attribute(self, node: ast.Attribute) -> None:
        d = _dotted(node)
        if d is None:  # e.g. x.sum(-1).abs: check this attribute, then the object it is read on
            self._check_attr(node, node.attr)
            self.visit(node.value)
            return
        # A whole chain a.b.c: check every link, then the resolved path once (checking the inner
        # nodes again would refuse torch.nn of an allowed torch.nn.functional.relu).
        root, attrs = d
        for a in attrs:
            self._check_attr(node, a)
        if root in self.aliases:
            why = _resolve_problem(".".join([self.aliases[root], *attrs]))
            if why:
                self.flag(node, why)
        inner: ast.AST = node
        while isinstance(inner, ast.Attribute):
            inner = inner.value
        self.visit(inner)


@_rejects_on_failure(UnsafeCodeError, "the static safety checks")
def check_safety(tree: ast.Module) -> None:
    """Run the safety checks of the module docstring on a parsed source.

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
    visitor = _SafetyVisitor(module_aliases(tree))
    visitor.check_module(tree)
    if not visitor.problems:
        return
    problems = sorted(set(visitor.problems))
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
        try:
            node = ast.parse(node.value, mode="eval").body
        except SyntaxError:
            return node.value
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
    """All static checks: parse, safety, signature.

    Args:
        source: the reward's Python source (as extracted from a reply).
        spec: the task's :attr:`~roska.envs.base.BatchedTask.reward_state_spec`.
        function_name: the conventional name of the reward function.

    Returns:
        The reward function's name and parameter names.

    Raises:
        RewardSyntaxError, UnsafeCodeError, SignatureError: in that order of checking; any
            other exception raised while checking (e.g. ``RecursionError``) becomes one of
            these, naming it.
    """
    tree = parse_source(source)
    check_safety(tree)
    return check_signature(tree, spec, function_name)


__all__ = [
    "ALLOWED_MODULES",
    "DENIED_TORCH_APIS",
    "FORBIDDEN_ATTRIBUTES",
    "FORBIDDEN_BUILTINS",
    "IMPLICIT_NAMES",
    "MAX_NESTING",
    "RewardSignature",
    "attribute_problem",
    "check_safety",
    "check_signature",
    "check_source",
    "find_reward_function",
    "implicit_names",
    "parse_source",
]
