"""``python -m roska.reward check --task TASK FILE``: run a reward through the whole pipeline.

TASK is any registered task; ``--module MOD`` imports your own task's module first (the task
config's ``task.module``: a dotted name or a ``.py`` path that calls ``register_task``).

FILE is a ``.py`` file or a raw LLM reply (markdown with a fenced code block); ``-`` reads stdin.
Which one is decided by the extension (``.py``: code; ``.md``/``.txt``: reply), else by the
content (a fence line makes it a reply). On acceptance the terms' mean/min/max on a sampled batch
are printed and the exit status is 0; on rejection the feedback goes to stderr and the status is 1;
usage errors (unknown task, missing file) exit with 2.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from roska.envs import task_card, task_class, task_names
from roska.reward.checks import decode_source
from roska.reward.compile import DryRunReport, TermStats
from roska.reward.errors import RewardError
from roska.reward.pipeline import (
    RewardTask,
    reward_from_reply,
    reward_from_source,
    sample_reward_state,
)

_FENCE = re.compile(r"^[ \t]*(```|~~~)", re.M)


def is_reply(text: str, filename: str = "") -> bool:
    """Whether ``text`` is a markdown reply (else Python code), by extension then content."""
    suffix = Path(filename).suffix.lower()
    if suffix == ".py":
        return False
    if suffix in (".md", ".markdown", ".txt"):
        return True
    return _FENCE.search(text) is not None


def _table(report: DryRunReport) -> str:
    rows: list[tuple[str, TermStats]] = [*report.terms.items(), ("(total)", report.total)]
    width = max(len("term"), *(len(k) for k, _ in rows))
    out = [f"{'term':<{width}}  {'mean':>11}  {'min':>11}  {'max':>11}"]
    out += [f"{k:<{width}}  {s.mean:>11.4g}  {s.min:>11.4g}  {s.max:>11.4g}" for k, s in rows]
    return "\n".join(out)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m roska.reward", description=__doc__.split("\n")[0]
    )
    sub = parser.add_subparsers(dest="command", required=True)
    check = sub.add_parser(
        "check",
        help="extract, check, compile and dry-run a reward",
        description="Run a reward file or raw LLM reply through extraction, the static checks, "
        "TorchScript compilation and a dry run on a sampled batch of the task's state.",
    )
    check.add_argument("file", help="a .py file, a raw reply (.md/.txt), or - for stdin")
    check.add_argument(
        "--task",
        required=True,
        help="the task the reward is for: any registered task (roska's, an installed "
        "roska.tasks entry point's, or one --module registers)",
    )
    check.add_argument(
        "--module",
        default="",
        help="a module (dotted name or .py path) to import first: it registers your own task "
        "(the task config's task.module)",
    )
    check.add_argument(
        "--kwargs",
        default="",
        help="the task's constructor kwargs as a JSON object (a run's task.kwargs)",
    )
    check.add_argument(
        "--out",
        type=Path,
        default=None,
        help="directory for the checked code and reply (default: a temporary one)",
    )
    check.add_argument("--name", default=None, help="candidate name (default: the file's stem)")
    check.add_argument("--function", default="compute_reward", help="the reward function's name")
    check.add_argument("--num-envs", type=int, default=16, help="batch size of the sampled state")
    check.add_argument(
        "--steps", type=int, default=20, help="random steps before the state is taken"
    )
    check.add_argument("--seed", type=int, default=0)
    check.add_argument("--timeout", type=float, default=10.0, help="dry-run time bound, seconds")
    return parser


def _rejected(err: RewardError) -> int:
    """Print a rejection (its class, step and feedback) to stderr; the exit status 1."""
    print(f"rejected ({type(err).__name__}, at the {err.stage} step):", file=sys.stderr)
    print(err.feedback, file=sys.stderr)
    return 1


def check(args: argparse.Namespace) -> int:
    """``check``: the whole pipeline on ``args.file``; the exit status (0, 1 or 2)."""
    if args.file == "-":
        data, filename = sys.stdin.buffer.read(), ""
    else:
        path = Path(args.file)
        if not path.is_file():
            print(f"error: no such file: {path}", file=sys.stderr)
            return 2
        data, filename = path.read_bytes(), path.name
    try:
        text = decode_source(data)  # bytes in, strictly UTF-8: no encoding declaration obeyed
    except RewardError as err:
        return _rejected(err)
    if args.num_envs < 1 or args.steps < 0 or args.timeout <= 0:
        print("error: --num-envs must be >= 1, --steps >= 0 and --timeout > 0", file=sys.stderr)
        return 2
    try:
        task_class(args.task, args.module)
    except KeyError:
        print(
            f"error: unknown task {args.task!r}; known tasks: {', '.join(task_names())}"
            + ("" if args.module else " (your own task: --module registers it)"),
            file=sys.stderr,
        )
        return 2
    except ImportError as err:
        print(f"error: --module {args.module}: {err}", file=sys.stderr)
        return 2
    try:
        kwargs = json.loads(args.kwargs) if args.kwargs else {}
    except ValueError as err:
        print(f"error: --kwargs is no JSON object: {err}", file=sys.stderr)
        return 2
    if not isinstance(kwargs, dict):
        print("error: --kwargs must be a JSON object", file=sys.stderr)
        return 2
    name = args.name or (
        re.sub(r"[^A-Za-z0-9_.-]", "_", Path(filename).stem) if filename else "stdin"
    )
    state = sample_reward_state(
        args.task, num_envs=args.num_envs, steps=args.steps, seed=args.seed, kwargs=kwargs
    )
    kind = "reply" if is_reply(text, filename) else "code"
    with tempfile.TemporaryDirectory(prefix="roska-reward-") as tmp:
        workdir = args.out if args.out is not None else Path(tmp)
        if (
            args.out is not None
            and filename
            and (workdir / f"{name}.py").resolve() == Path(args.file).resolve()
        ):
            name += "_checked"  # never overwrite the file being checked
        try:
            build = reward_from_reply if kind == "reply" else reward_from_source
            task: RewardTask = task_card(args.task, kwargs) if kwargs else args.task
            reward = build(
                text,
                task,
                workdir,
                name,
                state=state,
                timeout_s=args.timeout,
                function_name=args.function,
            )
        except RewardError as err:
            return _rejected(err)
        assert reward.report is not None
        print(
            f"accepted: {reward.function_name}({', '.join(reward.arg_names)})\n"
            f"dry run on {args.task}, {reward.report.num_envs} copies after {args.steps} random "
            f"steps, {reward.report.elapsed_s * 1e3:.1f} ms:"
        )
        print(_table(reward.report))
        if args.out is not None:
            print(f"checked code: {reward.path}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    if args.command == "check":
        return check(args)
    return 2  # pragma: no cover - argparse requires a command


if __name__ == "__main__":
    sys.exit(main())
