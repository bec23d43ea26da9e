"""Compile checked reward code, and dry-run it on a real batch.

Compiling
---------
:func:`compile_reward` runs the static checks (:func:`roska.reward.checks.check_source`) on the
source string, then compiles that same string, never importing it: Python's :func:`compile`
turns it into a code object (which runs nothing), each top-level ``def``'s own code object
becomes a function object directly (:func:`functions_of`), and TorchScript's frontend compiles
the reward function, reading its source (the same string, through :mod:`linecache`) with
Python's :mod:`ast`, the parser the checks used. No module-level statement, decorator,
annotation or default of a reward runs as Python, in this process or any other; function bodies
only ever run as TorchScript. The functions' globals, and so every free name the compiler can
resolve, are the checked imports (``torch``, ``F = torch.nn.functional``, ``Tensor``...; names
of :data:`~roska.reward.checks.IMPLICIT_NAMES` the code uses without importing them are bound
too) and the code's own functions. TorchScript cannot read module-level variables; a function
that reads a module-level constant is refused before compiling, with the line and the fix. The
compiled graph is then checked against the allowlist of operations (:func:`check_graph`). The
source is written to ``workdir/<name>.py`` as the record of what was checked (the
checked-reward record hashes it).

Dry run
-------
:func:`dry_run` calls the compiled reward once on a real batch of reward-input state and checks
the contract: ``(total [N], {term: [N]})``, floating-point dtypes, all finite, inputs left
unmodified, and the same on ``N - 1`` copies (a reward must not assume the batch size). It is bounded in time. By default (on Linux) the call runs in a **forked child
process**, which is killed when the time bound passes, so an endless or very slow reward costs
``timeout_s`` and nothing more; the child also gets an address-space limit (``memory_limit_mb``
above what the process already maps), so a huge allocation fails there instead of exhausting the
machine. The child inherits the compiled function and the state, runs with one torch thread and
sends back only the statistics, so a fork costs milliseconds. Forking a multi-threaded process is
safe here because the child touches nothing but the TorchScript interpreter and the tensors;
it is not safe if another thread of the parent is running TorchScript at that moment, so do not
dry-run from several threads at once.

Where ``fork`` is not available (``isolation="thread"``), the call runs in a daemon thread that is
joined with the timeout. A Python thread cannot be stopped: after a timeout the call keeps running
in the background until it returns (forever, for an endless loop), and there is no memory bound.
The timeout then only guarantees that the caller gets its answer in time.
"""

from __future__ import annotations

import ast
import dataclasses
import faulthandler
import importlib
import linecache
import os
import pickle
import re
import select
import signal
import sys
import threading
import time
import types
import uuid
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch

import roska.reward.errors as errors
from roska.procs import die_with_parent, limit_memory
from roska.reward.allowlist import GRAPH_OPS
from roska.reward.checks import (
    RewardSignature,
    check_source,
    module_aliases,
    parse_source,
)
from roska.reward.errors import (
    CompileError,
    DryRunError,
    NonFiniteError,
    RewardError,
    RewardTimeoutError,
    UnsafeCodeError,
)
from roska.torch_state import RewardStateGuard

if TYPE_CHECKING:
    from roska.envs.base import FieldSpec

_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")
_MAX_FEEDBACK = 3000
_TOO_DEEP = (
    "an expression is nested too deeply (RecursionError): split long expressions, such as a sum "
    "of many terms, into several statements"
)


def check_name(name: str) -> None:
    """Raise ``ValueError`` unless ``name`` is a plain file stem (it names files in a run dir)."""
    if not _NAME.fullmatch(name):
        raise ValueError(f"reward name must be a plain file stem ([A-Za-z0-9_.-]), got {name!r}")


def script_function(fn: Callable[..., Any], resolve: Callable[[str], Any]) -> Callable[..., Any]:
    """Compile ``fn`` with the reward backend (TorchScript), resolving free names with
    ``resolve``; the one place to change the backend."""
    return torch.jit.script(fn, _rcb=resolve)


def save_function(fn: Callable[..., Any], path: str | os.PathLike[str]) -> None:
    """Save a function compiled by :func:`script_function` to ``path`` (the backend's format)."""
    torch.jit.save(fn, str(path))


def load_function(path: str | os.PathLike[str]) -> Callable[..., Any]:
    """The compiled function :func:`save_function` saved at ``path``."""
    return torch.jit.load(str(path))


# -- compiled reward ------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class TermStats:
    """Mean, minimum and maximum of one reward term over a batch."""

    mean: float
    min: float
    max: float


@dataclasses.dataclass(frozen=True)
class DryRunReport:
    """What a successful dry run measured.

    Attributes:
        num_envs: batch size ``N`` of the state it ran on.
        total: statistics of the total reward ``[N]``.
        terms: statistics of each term ``[N]``, in the order the reward returned them.
        elapsed_s: seconds the call took (the first call, so it includes TorchScript's
            profiling run).
    """

    num_envs: int
    total: TermStats
    terms: dict[str, TermStats]
    elapsed_s: float

    @property
    def term_names(self) -> list[str]:
        return list(self.terms)


@dataclasses.dataclass
class CompiledReward:
    """A compiled reward function; implements :class:`roska.rl.transforms.RewardFunction`.

    Attributes:
        name: the candidate's name (also the file stem).
        function_name: the reward function's name in the code.
        arg_names: its parameters, names of the task's reward-input state, in order.
        source: the code as given to :func:`compile_reward` (the text the checks parsed).
        path: the file that holds ``source`` (a record of what was checked; never imported).
        fn: the compiled function, ``fn(*args) -> (total [N], {term: [N]})``.
        float_args: parameters that are float fields (a 0-d tensor given for one is converted).
        batched_args: parameters that are batched tensors ``[N, ...]``.
        report: the dry run's measurements, once it has passed.
    """

    name: str
    function_name: str
    arg_names: tuple[str, ...]
    source: str
    path: Path
    fn: Callable[..., Any] = dataclasses.field(repr=False)
    float_args: frozenset[str] = frozenset()
    batched_args: frozenset[str] = frozenset()
    report: DryRunReport | None = None

    def args_from(self, state: Mapping[str, Any]) -> list[Any]:
        """The reward's arguments picked from a state mapping, in order."""
        args = []
        for a in self.arg_names:
            if a not in state:
                raise KeyError(f"reward {self.name!r} takes {a!r}, which the state lacks")
            v = state[a]
            if a in self.float_args and isinstance(v, torch.Tensor):
                v = float(v)
            args.append(v)
        return args

    def __call__(self, state: Mapping[str, Any]) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """Evaluate on ``{name: tensor [N, ...] or float}`` (extra keys are ignored).

        Returns:
            ``(total [N], {term: [N]})`` as the compiled function returns them (the dry run
            checks that it does).
        """
        return self.fn(*self.args_from(state))


# -- compiling ------------------------------------------------------------------------------------
def _clean(message: str, path: Path | None, name: str) -> str:
    """A backend message for the feedback: file paths shortened, bounded length."""
    text = message.strip()
    if path is not None:
        text = text.replace(str(path), f"{name}.py")
    if len(text) > _MAX_FEEDBACK:
        text = text[: _MAX_FEEDBACK // 2] + "\n[...]\n" + text[-_MAX_FEEDBACK // 2 :]
    return text


def _first_line_number(text: str) -> int | None:
    m = re.search(r"line (\d+)", text)
    return int(m.group(1)) if m else None


def _bindings_table(tree: ast.Module) -> dict[str, Any]:
    """What each checked import (and implicit name) stands for: ``{name: object}``.

    Each object is reached along its allowlisted dotted path (``F`` -> ``torch.nn.functional``,
    ``Tensor`` -> ``torch.Tensor``). ``__builtins__`` is empty: the functions' globals hold
    nothing the checks did not resolve.
    """
    table: dict[str, Any] = {"__builtins__": {}}
    for name, path in module_aliases(tree).items():
        root, *rest = path.split(".")
        obj: Any = importlib.import_module(root)
        for part in rest:
            obj = getattr(obj, part)
        table[name] = obj
    return table


def functions_of(source: str, tree: ast.Module, name: str) -> dict[str, Callable[..., Any]]:
    """The top-level functions of checked ``source`` as Python function objects, none run.

    ``source`` is compiled to a code object (which runs nothing) and each ``def``'s own code
    object is made a function directly, with its literal defaults: no module-level statement,
    no decorator, no annotation or default expression is ever executed. The functions' globals
    are :func:`_bindings_table` plus the functions themselves. Their source, for TorchScript's
    frontend (which parses it with Python's :mod:`ast`, as the checks did), is ``source``
    itself, registered in :mod:`linecache` under a unique file name (removed again by
    :func:`compile_reward`).
    """
    filename = f"<roska-reward:{name}:{uuid.uuid4().hex[:8]}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(keepends=True), filename)
    code = compile(source, filename, "exec", dont_inherit=True)
    module = f"roska_reward_{re.sub(r'[^0-9A-Za-z_]', '_', name)}_{uuid.uuid4().hex[:8]}"
    table = _bindings_table(tree)
    codes = {c.co_name: c for c in code.co_consts if isinstance(c, types.CodeType)}
    fns: dict[str, Callable[..., Any]] = {}
    for node in tree.body:
        if not isinstance(node, ast.FunctionDef):
            continue
        defaults = tuple(ast.literal_eval(d) for d in node.args.defaults) or None
        fn = types.FunctionType(codes[node.name], table, node.name, defaults)
        kw = {
            a.arg: ast.literal_eval(d)
            for a, d in zip(node.args.kwonlyargs, node.args.kw_defaults, strict=True)
            if d is not None
        }
        fn.__kwdefaults__ = kw or None
        fn.__module__ = module
        fns[node.name] = fn
    table.update(fns)
    return fns


def _linecache_file(fn: Any) -> str:
    return getattr(getattr(fn, "__code__", None), "co_filename", "")


def check_graph(fn: Any, name: str = "reward") -> None:
    """Refuse a compiled function whose graph holds an operation outside the allowlist.

    The second check of what a reward may call, on what the compiler made of it rather than
    on its text: every node of the function's inlined graph (helpers and library functions
    such as ``F.normalize`` included, nested blocks of ``if`` and ``for`` included) must be
    in :data:`~roska.reward.allowlist.GRAPH_OPS`.

    Raises:
        UnsafeCodeError: naming the operation and, where the graph knows it, the line.
    """
    graph = fn.inlined_graph  # held: its nodes are invalid once it is freed
    blocks = [graph.block()]
    while blocks:
        block = blocks.pop()
        for node in block.nodes():
            kind = node.kind()
            if kind not in GRAPH_OPS:
                where = _first_line_number(_source_range(node))
                at = f" (line {where})" if where else ""
                raise UnsafeCodeError(
                    f"The compiled code of reward {name!r} calls the operation `{kind}`{at}, "
                    "which is not on the allowlist of what a reward may call "
                    "(roska.reward.allowlist).",
                    line=where,
                )
            blocks.extend(node.blocks())


def _source_range(node: Any) -> str:
    try:
        return str(node.sourceRange())
    except Exception:  # noqa: BLE001 - the line is a courtesy
        return ""


def _check_global_reads(tree: ast.Module) -> None:
    """TorchScript cannot read module-level variables: say so before it does, more clearly."""
    constants: dict[str, ast.Assign | ast.AnnAssign] = {}
    for stmt in tree.body:
        if isinstance(stmt, ast.Assign | ast.AnnAssign):
            targets = stmt.targets if isinstance(stmt, ast.Assign) else [stmt.target]
            for t in targets:
                for n in ast.walk(t):
                    if isinstance(n, ast.Name):
                        constants[n.id] = stmt
    if not constants:
        return
    for fn in tree.body:
        if not isinstance(fn, ast.FunctionDef):
            continue
        params = {a.arg for a in [*fn.args.posonlyargs, *fn.args.args, *fn.args.kwonlyargs]}
        stored = {
            n.id for n in ast.walk(fn) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)
        }
        for n in ast.walk(fn):
            if (
                isinstance(n, ast.Name)
                and isinstance(n.ctx, ast.Load)
                and n.id in constants
                and n.id not in params | stored
            ):
                value = constants[n.id].value
                shown = f" ({n.id} = {ast.unparse(value)})" if value is not None else ""
                raise CompileError(
                    f"line {n.lineno}: `{fn.name}` reads the module-level variable '{n.id}'; "
                    "TorchScript cannot read global variables: define it inside the function "
                    f"instead{shown}.",
                    line=n.lineno,
                )


def compile_reward(
    source: str,
    spec: Mapping[str, FieldSpec],
    workdir: str | os.PathLike[str],
    name: str,
    *,
    function_name: str = "compute_reward",
) -> CompiledReward:
    """Check and compile reward code (and write it to ``workdir/<name>.py`` as a record).

    Args:
        source: the reward's Python source (as :func:`~roska.reward.extract.extract_code`
            returns it).
        spec: the task's :attr:`~roska.envs.base.BatchedTask.reward_state_spec`.
        workdir: the run directory the module file goes to (created if needed).
        name: the candidate's name: the file is ``workdir/<name>.py``.
        function_name: the conventional name of the reward function.

    Returns:
        The compiled reward (not yet dry-run).

    Raises:
        RewardSyntaxError, UnsafeCodeError, SignatureError: from the static checks.
        CompileError: compiling the function failed (also on a ``RecursionError`` anywhere
            in compiling).
        UnsafeCodeError: the compiled graph calls an operation outside the allowlist.
        ValueError: ``name`` is not a plain file stem.
    """
    check_name(name)
    sig = check_source(source, spec, function_name)
    try:
        return _compile_checked(source, spec, workdir, name, sig)
    except RecursionError:
        raise CompileError(f"Compiling the code failed: {_TOO_DEEP}.") from None


def _compile_checked(
    source: str,
    spec: Mapping[str, FieldSpec],
    workdir: str | os.PathLike[str],
    name: str,
    sig: RewardSignature,
) -> CompiledReward:
    """:func:`compile_reward` once the static checks passed."""
    tree = parse_source(source)
    _check_global_reads(tree)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    path = (workdir / f"{name}.py").resolve()
    path.write_text(source, encoding="utf-8")  # the record of what was checked: never imported
    pyfns = functions_of(source, tree, name)
    reward_fn = pyfns[sig.function_name]
    try:  # the compiler resolves names through the functions' own (checked) globals
        fn = script_function(reward_fn, reward_fn.__globals__.get)
    except RecursionError:  # TorchScript's frontend walks the code recursively
        raise CompileError(
            f"TorchScript could not compile `{sig.function_name}`: {_TOO_DEEP}."
        ) from None
    except Exception as err:
        filename = _linecache_file(reward_fn)
        msg = _clean(str(err).replace(filename, f"{name}.py"), None, name)
        raise CompileError(
            f"TorchScript could not compile `{sig.function_name}` ({type(err).__name__}): {msg}",
            line=_first_line_number(msg),
        ) from None
    finally:
        linecache.cache.pop(_linecache_file(reward_fn), None)
    check_graph(fn, name)
    float_args = frozenset(a for a in sig.arg_names if spec[a].kind == "float")
    batched = frozenset(a for a in sig.arg_names if spec[a].kind == "tensor" and spec[a].batched)
    return CompiledReward(
        name, sig.function_name, sig.arg_names, source, path, fn, float_args, batched
    )


# -- dry run --------------------------------------------------------------------------------------
def _shape(x: torch.Tensor) -> str:
    return "[" + ", ".join(str(d) for d in x.shape) + "]"


def _describe(x: Any) -> str:
    if isinstance(x, torch.Tensor):
        return f"a Tensor of shape {_shape(x)} and dtype {x.dtype}"
    if isinstance(x, tuple | list):
        return f"a {type(x).__name__} of {len(x)} values"
    return f"a {type(x).__name__}"


def _check_tensor(what: str, x: Any, n: int) -> None:
    if not isinstance(x, torch.Tensor):
        raise DryRunError(f"{what} is {_describe(x)}; it must be a torch.Tensor of shape [{n}].")
    if tuple(x.shape) != (n,):
        if x.dim() == 0:
            hint = (
                "a scalar: reduce over the feature dimensions only (e.g. .sum(dim=-1)), "
                "never over the batch, which is dimension 0"
            )
        elif x.dim() == 2 and x.shape[0] == n and x.shape[1] == 1:
            hint = "one value per copy in an extra dimension: squeeze it (e.g. .squeeze(-1))"
        elif x.dim() >= 1 and x.shape[0] == n:
            hint = "still per feature: reduce over the feature dimensions (e.g. .sum(dim=-1))"
        else:
            hint = f"the batch dimension must come first and hold the {n} env copies"
        raise DryRunError(
            f"{what} has shape {_shape(x)}, expected [{n}] (one value per env copy); it is {hint}."
        )
    if not x.is_floating_point():
        raise DryRunError(
            f"{what} has dtype {x.dtype}; it must be a floating-point tensor "
            "(convert with .float())."
        )


def _stats(x: torch.Tensor) -> TermStats:
    x = x.detach().double()
    return TermStats(float(x.mean()), float(x.min()), float(x.max()))


def _non_finite(what: str, x: torch.Tensor) -> str | None:
    nan, inf = int(torch.isnan(x).sum()), int(torch.isinf(x).sum())
    if not nan and not inf:
        return None
    parts = [f"NaN in {nan}" if nan else "", f"inf in {inf}" if inf else ""]
    return f"{what}: {' and '.join(p for p in parts if p)} of {x.numel()} copies"


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, torch.Tensor) and isinstance(b, torch.Tensor):
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if a.is_floating_point():
            return bool(((a == b) | (torch.isnan(a) & torch.isnan(b))).all())
        return torch.equal(a, b)
    return a == b


def _call(reward: Callable[[Mapping[str, Any]], Any], state: Mapping[str, Any], what: str) -> Any:
    try:
        return reward(state)
    except RecursionError:
        raise DryRunError(
            f"The reward raised RecursionError when called on {what}: it recursed or nested "
            "too deeply; compute it with plain, vectorised tensor operations."
        ) from None
    except Exception as err:
        text = _clean(str(err), getattr(reward, "path", None), getattr(reward, "name", "reward"))
        raise DryRunError(
            f"The reward raised {type(err).__name__} when called on {what}: {text}",
            line=_first_line_number(text),
        ) from None


def _checked_output(out: Any, n: int) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """``out`` if it is ``(total [n], {str: [n]})`` of floating dtypes; else a DryRunError."""
    if not (isinstance(out, tuple) and len(out) == 2):
        raise DryRunError(
            f"The reward returned {_describe(out)}; it must return a tuple of two values: "
            "(total_reward [N], {term_name: term [N]})."
        )
    total, terms = out
    _check_tensor("The total reward (first returned value)", total, n)
    if not isinstance(terms, dict):
        raise DryRunError(
            f"The second returned value is {_describe(terms)}; it must be a dict "
            "{term_name: tensor [N]} of the reward's components."
        )
    for k, v in terms.items():
        if not isinstance(k, str):
            raise DryRunError(f"The term names must be strings; found the key {k!r}.")
        _check_tensor(f"The term '{k}'", v, n)
    return total, terms


def evaluate_reward(
    reward: Callable[[Mapping[str, Any]], Any], state: Mapping[str, Any], num_envs: int
) -> DryRunReport:
    """Call ``reward`` on ``state`` and check its output (no time bound: see :func:`dry_run`).

    A reward that declares its batched inputs (``batched_args``, as :class:`CompiledReward`
    does) is called a second time on the first ``N - 1`` copies, so a reward that assumes the
    batch size (``torch.zeros(16)``) fails here rather than in training, where ``N`` differs.

    Raises:
        DryRunError: the call raised, or the output has the wrong type, shape or dtype, or the
            reward modified its inputs, or it does not follow a change of batch size.
        NonFiniteError: the output holds NaN or inf.
    """
    work = {k: v.clone() if isinstance(v, torch.Tensor) else v for k, v in state.items()}
    guard = RewardStateGuard()
    t0 = time.perf_counter()
    try:
        out = _call(reward, work, f"a batch of {num_envs} env states")
    finally:
        globals_changed = guard.changed()
    elapsed = time.perf_counter() - t0
    if globals_changed:
        raise DryRunError(
            f"The reward changed torch's global state ({globals_changed}): a reward must not "
            "change global state."
        )
    total, terms = _checked_output(out, num_envs)
    found = [_non_finite("the total reward", total)]
    found += [_non_finite(f"the term '{k}'", v) for k, v in terms.items()]
    bad = [b for b in found if b]
    if bad:
        raise NonFiniteError(
            "The reward is not finite on a batch of real env states: "
            + "; ".join(bad)
            + ". Guard divisions, logarithms and square roots (e.g. clamp the argument, add a "
            "small epsilon)."
        )
    modified = [
        k for k in getattr(reward, "arg_names", state.keys()) if not _same(work[k], state[k])
    ]
    if modified:
        raise DryRunError(
            f"The reward modified its input(s) {', '.join(repr(c) for c in modified)} in place; "
            "a reward must not write to the environment's state: use out-of-place operations "
            "(x = x * 2, not x *= 2 or x[:, 0] = ...; clone() before writing)."
        )
    batched = getattr(reward, "batched_args", None)
    if batched and num_envs >= 2:
        m = num_envs - 1
        sub = {  # every tensor cloned, the shared (non-batched) ones too
            k: (v[:m] if k in batched else v).clone() if isinstance(v, torch.Tensor) else v
            for k, v in state.items()
        }
        try:
            _checked_output(_call(reward, sub, f"a batch of {m} env states"), m)
        except DryRunError as err:
            raise DryRunError(
                f"The reward works on a batch of {num_envs} env states but not on one of {m} "
                "(training uses another number of copies: never assume the batch size; derive "
                f"shapes from the inputs, e.g. torch.zeros_like(x) or x.shape[0]): {err.feedback}",
                line=err.line,
            ) from None
    return DryRunReport(num_envs, _stats(total), {k: _stats(v) for k, v in terms.items()}, elapsed)


def _timeout_error(timeout_s: float, num_envs: int, extra: str = "") -> RewardTimeoutError:
    return RewardTimeoutError(
        f"The reward did not return within {timeout_s:g} s on a batch of {num_envs} env states "
        "(it runs at every env step and should take well under a millisecond): remove long "
        f"loops and use vectorised tensor operations.{extra}"
    )


def _limit_memory(memory_limit_mb: float) -> None:
    """Cap the address space at what is mapped now plus ``memory_limit_mb`` (Linux)."""
    try:
        with open("/proc/self/statm") as f:
            mapped = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
        limit_memory(mapped + int(memory_limit_mb * 2**20))
    except (OSError, ValueError):
        pass  # no limit rather than no dry run


def _recursion_result() -> tuple[Any, ...]:
    """The dry run's answer when checking a reward's output ran out of stack."""
    return (
        "error",
        "DryRunError",
        "The dry run of the reward failed: its output is nested too deeply (RecursionError); "
        "return (total_reward [N], {term_name: term [N]}) of plain tensors.",
        None,
    )


def _in_child(job: Callable[[], DryRunReport], timeout_s: float, memory_limit_mb: float) -> Any:
    """Run ``job`` in a forked child; ``("ok", report)`` or ``("error", class, feedback, line)``,
    or ``None`` on timeout."""
    r, w = os.pipe()
    parent = os.getpid()
    with warnings.catch_warnings():
        # Python >= 3.12 warns about fork() in a multi-threaded process: see the module docstring.
        warnings.simplefilter("ignore", DeprecationWarning)
        pid = os.fork()
    if pid == 0:  # the child: never returns, never runs the parent's exit handlers
        code = 0
        try:
            die_with_parent(parent)  # a run killed with -9 mid-dry-run leaves no child spinning
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
            os.close(r)
            # TorchScript optimises at the first calls and warns about what it sees; the parent
            # gets the verdict, so the child stays quiet.
            warnings.simplefilter("ignore")
            faulthandler.disable()  # a crash is reported by the parent, without a dump here
            torch.set_num_threads(1)
            _limit_memory(memory_limit_mb)
            try:
                result: tuple[Any, ...] = ("ok", job())
            except RewardError as err:
                result = ("error", type(err).__name__, err.feedback, err.line)
            except RecursionError:
                result = _recursion_result()
            except BaseException as err:  # noqa: BLE001 - reported to the parent
                result = ("internal", f"{type(err).__name__}: {err}")
            data = pickle.dumps(result)
            view = memoryview(data)
            while view:
                view = view[os.write(w, view) :]
        except BaseException:  # noqa: BLE001
            code = 1
        finally:
            os._exit(code)
    os.close(w)
    chunks: list[bytes] = []
    deadline = time.monotonic() + timeout_s
    timed_out = False
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                timed_out = True
                break
            ready, _, _ = select.select([r], [], [], remaining)
            if not ready:
                continue
            chunk = os.read(r, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(r)
        if timed_out:
            os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
    if timed_out:
        return None
    if not chunks:
        if os.WIFSIGNALED(status):
            sig = signal.Signals(os.WTERMSIG(status)).name
            return (
                "error",
                "DryRunError",
                f"The reward crashed the process running it ({sig}).",
                None,
            )
        return (
            "internal",
            f"the dry-run process exited with status {os.waitstatus_to_exitcode(status)}",
        )
    return pickle.loads(b"".join(chunks))


def _in_thread(job: Callable[[], DryRunReport], timeout_s: float) -> Any:
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["result"] = ("ok", job())
        except RewardError as err:
            box["result"] = ("error", type(err).__name__, err.feedback, err.line)
        except RecursionError:
            box["result"] = _recursion_result()
        except BaseException as err:  # noqa: BLE001
            box["result"] = ("internal", f"{type(err).__name__}: {err}")

    t = threading.Thread(target=target, name="roska-reward-dry-run", daemon=True)
    t.start()
    t.join(timeout_s)
    return None if t.is_alive() else box["result"]


def dry_run(
    reward: Callable[[Mapping[str, Any]], Any],
    state: Mapping[str, Any],
    num_envs: int,
    timeout_s: float = 10.0,
    *,
    isolation: str = "auto",
    memory_limit_mb: float = 2048.0,
) -> DryRunReport:
    """Call ``reward`` once on a real batch, within a time bound, and check its output.

    Args:
        reward: a compiled reward (or any reward function of a state mapping).
        state: ``{name: tensor [N, ...] or float}``, e.g. from
            :func:`roska.reward.pipeline.sample_reward_state` (it is not modified).
        num_envs: ``N``.
        timeout_s: the time bound, in seconds.
        isolation: ``"process"`` (a forked child, killed at the timeout), ``"thread"`` (a
            daemon thread; a timed-out call keeps running, see the module docstring) or
            ``"auto"`` (process on Linux, else thread).
        memory_limit_mb: extra address space the child may map (process isolation only).

    Returns:
        The term names and the per-term mean/min/max on the batch.

    Raises:
        DryRunError: the reward raised, returned the wrong type/shape/dtype, modified its
            inputs, or crashed the child process; also a ``RecursionError`` while checking its
            output.
        NonFiniteError: NaN or inf in the total or a term.
        RewardTimeoutError: no answer within ``timeout_s``.
    """
    if isolation == "auto":
        isolation = (
            "process" if sys.platform.startswith("linux") and hasattr(os, "fork") else "thread"
        )
    if isolation not in ("process", "thread"):
        raise ValueError(f"isolation must be 'auto', 'process' or 'thread', got {isolation!r}")

    def job() -> DryRunReport:
        return evaluate_reward(reward, state, num_envs)

    if isolation == "process":
        result = _in_child(job, timeout_s, memory_limit_mb)
        extra = ""
    else:
        result = _in_thread(job, timeout_s)
        extra = " (the call could not be stopped and may still be running)"
    name = getattr(reward, "name", "reward")
    if result is None:
        raise _timeout_error(timeout_s, num_envs, extra)
    if result[0] == "ok":
        return result[1]
    if result[0] == "error":
        cls = getattr(errors, result[1])
        raise cls(result[2], line=result[3])
    raise RuntimeError(f"dry run of reward {name!r} failed inside roska: {result[1]}")


__all__ = [
    "CompiledReward",
    "DryRunReport",
    "TermStats",
    "check_name",
    "compile_reward",
    "dry_run",
    "evaluate_reward",
    "check_graph",
    "functions_of",
    "script_function",
]
