"""Who owns a run directory, and which config it holds.

* :class:`RunLock`: a run (new or resumed) holds an exclusive ``flock`` on ``<run dir>/.lock``
  for its whole life, with its PID and host written in the file. A second run on the same
  directory fails at once naming the holder; the kernel drops the lock with the process, so a
  killed run never leaves a stale one.
* :func:`check_new_run_dir`: a new run starts only in an empty directory; a directory that
  holds a run (its ``config.yaml``) is refused, naming the keys that differ, or, for the same
  config, saying to resume it.
* :func:`resume_config`: ``resume=DIR`` takes the run's own ``config.yaml`` and applies only the
  overrides that do not change the experiment (:data:`SAFE_KEYS`); any other is refused, naming
  the keys.
"""

from __future__ import annotations

import dataclasses
import datetime
import errno
import fcntl
import json
import os
import socket
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from roska.config import Config, ConfigError, to_dataclass

#: keys that do not change the experiment (where the jobs run, how the LLM is reached, what is
#: logged or shown): a resumed run accepts overrides of these, and a directory's config is
#: compared without them. ``executor`` and its keys: results are identical on every executor.
SAFE_KEYS = (
    "llm.api_base",
    "llm.api_key_env",
    "llm.replay",
    "llm.timeout_s",
    "llm.max_retries",
    "llm.price",
    "executor",
    "progress",
    "logger",
    "mujoco_threads",
    "results_dir",
    "design",
)
#: compared neither: where the run resumes from
IGNORED_KEYS = (*SAFE_KEYS, "resume")
#: entries a fresh directory may hold (Hydra's own output, and the lock)
_FRESH = (".lock", ".hydra")


class RunDirError(ConfigError):
    """The run directory cannot be used as asked (another run's, or needs ``resume=``)."""


class RunLocked(RunDirError):
    """Another live process holds the run directory's lock."""


def _is_under(key: str, prefixes: Iterable[str]) -> bool:
    return any(key == p or key.startswith(p + ".") for p in prefixes)


# -- the lock ------------------------------------------------------------------------------------
class RunLock:
    """An exclusive, process-lifetime lock on a run directory (``<run_dir>/.lock``).

    Re-entrant on the same object (``main`` takes it and hands it to the orchestrator, which
    takes it again); released when the outermost ``with`` exits, or when the process dies.
    Another ``RunLock`` on the same directory is refused, in this process too.

    Raises:
        RunLocked: (on entry) another process holds it; names its PID and host.
    """

    def __init__(self, run_dir: str | os.PathLike[str]) -> None:
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / ".lock"
        self._fd: int | None = None
        self._depth = 0

    def acquire(self) -> RunLock:
        if self._depth:
            self._depth += 1
            return self
        self.run_dir.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as err:
            raise RunDirError(f"{self.path}: cannot open the run directory's lock ({err})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            holder = _holder(fd)
            os.close(fd)
            if err.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RunDirError(f"{self.path}: cannot lock the run directory ({err})") from None
            raise RunLocked(
                f"{self.run_dir} is in use by another roska run ({holder}); wait for it to end "
                "or stop it (the lock goes with its process), or choose another directory"
            ) from None
        os.ftruncate(fd, 0)
        info = {"pid": os.getpid(), "host": socket.gethostname(),
                "since": datetime.datetime.now().astimezone().isoformat(timespec="seconds")}
        os.write(fd, (json.dumps(info) + "\n").encode())
        self._fd, self._depth = fd, 1
        return self

    def release(self) -> None:
        if not self._depth:
            return
        self._depth -= 1
        if self._depth == 0 and self._fd is not None:
            fd, self._fd = self._fd, None
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)

    @property
    def held(self) -> bool:
        """Whether this object holds the lock now."""
        return self._depth > 0

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def _holder(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        info = json.loads(os.read(fd, 4096).decode() or "{}")
        return f"PID {info['pid']} on {info.get('host', '?')}, since {info.get('since', '?')}"
    except (OSError, ValueError, KeyError, TypeError):
        return "PID unknown: it has not written the lock file yet"


# -- configs -------------------------------------------------------------------------------------
def _flat(data: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(data, Mapping):
        out: dict[str, Any] = {}
        for k, v in data.items():
            out.update(_flat(v, f"{prefix}{k}."))
        if not data and prefix:
            out[prefix[:-1]] = {}
        return out
    return {prefix[:-1]: data}


def _container(cfg: Any) -> Any:
    if isinstance(cfg, Config):
        cfg = OmegaConf.structured(cfg)
    if OmegaConf.is_config(cfg):
        return OmegaConf.to_container(cfg, resolve=True)
    return cfg


def load_saved_config(run_dir: Path) -> DictConfig:
    """The run's ``config.yaml`` over the schema's defaults (keys added since are defaults)."""
    saved = RunLayout(run_dir).config_file
    if not saved.exists():
        raise ConfigError(f"resume: {saved} not found (not a roska run directory?)")
    try:
        merged = OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.load(saved))
    except Exception as err:  # YAML errors, keys the schema no longer has
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise ConfigError(
            f"{saved}: unreadable as a roska config ({type(err).__name__}: {first}); restore it "
            "from .hydra/config.yaml in the same directory, or start a new run"
        ) from None
    assert isinstance(merged, DictConfig)  # a YAML mapping over the schema
    return merged


def config_diff(old: Any, new: Any, ignore: Sequence[str] = IGNORED_KEYS) -> list[str]:
    """The keys (dotted, sorted) whose values differ between two configs, with both values.

    ``ignore``d keys (and keys under them) are left out.
    """
    a, b = _flat(_container(old)), _flat(_container(new))
    out = []
    for k in sorted(set(a) | set(b)):
        if _is_under(k, ignore):
            continue
        if a.get(k, "<absent>") != b.get(k, "<absent>"):
            out.append(f"{k} ({_short(a.get(k, '<absent>'))} -> {_short(b.get(k, '<absent>'))})")
    return out


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _fresh(run_dir: Path) -> bool:
    return all(e.name in _FRESH or (e.is_file() and e.suffix == ".log")
               for e in run_dir.iterdir())


def holds_run_of(run_dir: Path, cfg: Config) -> bool:
    """Whether ``run_dir`` holds a run of ``cfg`` (``False``: missing or fresh).

    Raises:
        RunDirError: the directory holds a run of another config (names the differing keys)
            or files that are no roska run's.
    """
    if not run_dir.exists() or _fresh(run_dir):
        return False
    if not RunLayout(run_dir).config_file.exists():
        raise RunDirError(
            f"{run_dir} is not empty and holds no roska run (no config.yaml); a new run starts "
            "in an empty directory: choose another hydra.run.dir"
        )
    diff = config_diff(load_saved_config(run_dir), cfg)
    if diff:
        raise RunDirError(
            f"{run_dir} holds a run of another config, which differs in: {'; '.join(diff)}. "
            "Choose another hydra.run.dir (a run directory holds one run)"
        )
    return True


def check_new_run_dir(run_dir: Path, cfg: Config) -> None:
    """Refuse to start a new run in a directory that holds anything but Hydra's own files.

    Raises:
        RunDirError: the directory holds a run of another config (names the differing keys),
            a run of the same config (use ``resume=``), or other files.
    """
    if holds_run_of(run_dir, cfg):
        raise RunDirError(
            f"{run_dir} already holds a run of this config; continue it with resume={run_dir} "
            "(or resume=auto; a run directory with records is never reused by a new run)"
        )


def resume_config(run_dir: Path, dcfg: DictConfig, overrides: Sequence[str]) -> Config:
    """The resumed run's config: its ``config.yaml`` with the safe command-line overrides.

    Args:
        run_dir: the run directory (``resume=``).
        dcfg: the config Hydra composed for this command line.
        overrides: the command line's overrides (``HydraConfig.get().overrides.task``).

    Raises:
        ConfigError: ``config.yaml`` is missing or unreadable, or an override would change the
            experiment (names the keys and the ones that are accepted).
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser

    merged = load_saved_config(run_dir)
    refused = []
    for o in OverridesParser.create().parse_overrides(list(overrides)):
        key = o.key_or_group
        if key == "resume":
            continue
        if o.package is None and not o.is_delete() and _is_under(key, SAFE_KEYS):
            OmegaConf.update(merged, key, OmegaConf.select(dcfg, key), merge=False)
            continue
        sentinel = object()
        old = OmegaConf.select(merged, key, default=sentinel)
        new = OmegaConf.select(dcfg, key, default=sentinel)
        same = (o.package is None and not o.is_delete() and old is not sentinel
                and new is not sentinel and _container(old) == _container(new))
        if not same:
            refused.append(o.input_line or key)
    if refused:
        raise ConfigError(
            f"resume: {', '.join(refused)} would change the experiment of {run_dir} (its "
            f"config.yaml holds the run's config); a resumed run accepts only overrides of "
            f"{', '.join(k + ('.*' if k == 'executor' else '') for k in SAFE_KEYS)}. Start a "
            "new run (another hydra.run.dir) for another config"
        )
    cfg = to_dataclass(merged)
    cfg.resume = None
    return cfg


__all__ = [
    "IGNORED_KEYS",
    "SAFE_KEYS",
    "RunDirError",
    "RunLock",
    "RunLayout",
    "RunLocked",
    "RewardFiles",
    "check_new_run_dir",
    "holds_run_of",
    "config_diff",
    "load_saved_config",
    "resume_config",
]



# -- the layout ----------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class RewardFiles:
    """The files of one reply's reward in its ask directory (``rounds/bNN/askA/``).

    Attributes:
        name: the reward's name, ``reward_b<NN>_a<A>_k<K>``.
        directory: the ask directory.
        code: ``<name>.py``, the checked text (written by the checks when the reply has code).
        check: ``<name>.check.json``, the :class:`~roska.records.RewardCheck` of a reward
            that passed.
        error: ``<name>.error.txt``, the feedback of one that failed.
    """

    name: str
    directory: Path
    code: Path
    check: Path
    error: Path


class RunLayout:
    """Where everything of a run directory lies: the one place its paths are built.

    ::

        config.yaml  summary.json  rounds.json  candidates.json  clock.json  .lock
        rounds/bNN/askA/{request.json, replies.json, <reward>.py, .check.json, .error.txt}
        rounds/bNN/gave_up.json
        jobs/<key>/{result.json, state.pt, checkpoint.pt, logs/}
        retried/<key>.<n>/          an earlier attempt of a job, set aside
        best/{best.json, policy.pt, actor.pt, reward.py, eval.json}

    Reading a layout touches no file; :class:`~roska.evolution.store.RunStore` adds the
    writes and the integrity checks.

    Args:
        root: the run directory.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root).resolve()
        self.config_file = self.root / "config.yaml"
        self.hydra_config_file = self.root / ".hydra" / "config.yaml"
        self.hydra_overrides_file = self.root / ".hydra" / "overrides.yaml"
        self.summary_file = self.root / "summary.json"
        self.rounds_file = self.root / "rounds.json"
        self.candidates_file = self.root / "candidates.json"
        self.jobs_dir = self.root / "jobs"
        self.retried_dir = self.root / "retried"
        self.best_dir = self.root / "best"
        self.best_record = self.best_dir / "best.json"
        self.best_policy = self.best_dir / "policy.pt"
        self.best_actor = self.best_dir / "actor.pt"
        self.best_reward = self.best_dir / "reward.py"
        self.eval_file = self.best_dir / "eval.json"

    def batch_dir(self, batch: int) -> Path:
        """``rounds/bNN``: the asks of batch ``batch``."""
        return self.root / "rounds" / f"b{batch:02d}"

    def ask_dir(self, batch: int, attempt: int) -> Path:
        """``rounds/bNN/askA``: one request to the designer, its replies and their checks."""
        return self.batch_dir(batch) / f"ask{attempt}"

    def replies_file(self, batch: int, attempt: int) -> Path:
        return self.ask_dir(batch, attempt) / "replies.json"

    def request_file(self, batch: int, attempt: int) -> Path:
        return self.ask_dir(batch, attempt) / "request.json"

    def gave_up_file(self, batch: int) -> Path:
        return self.batch_dir(batch) / "gave_up.json"

    def reward_files(self, batch: int, attempt: int, k: int) -> RewardFiles:
        """The files of reply ``k`` of ask ``attempt`` of batch ``batch``."""
        d = self.ask_dir(batch, attempt)
        name = f"reward_b{batch:02d}_a{attempt}_k{k}"
        return RewardFiles(name, d, d / f"{name}.py", d / f"{name}.check.json",
                           d / f"{name}.error.txt")

    def batches_asked(self) -> int:
        """How many ``rounds/bNN`` directories there are."""
        rounds = self.root / "rounds"
        return len(list(rounds.glob("b*"))) if rounds.is_dir() else 0

    def job_dir(self, key: str) -> Path:
        """``jobs/<key>``: a job's result, state, checkpoint and logs."""
        return self.jobs_dir / key

    def job_dirs(self) -> list[Path]:
        """Every job directory, by key."""
        return sorted(p for p in self.jobs_dir.iterdir() if p.is_dir()) if self.jobs_dir.is_dir() else []

    @staticmethod
    def result_file(job_dir: Path) -> Path:
        return job_dir / "result.json"

    def record_files(self) -> list[Path]:
        """The small records a study commits of a finished run, those present (no checkpoint,
        log or prompt): the config and command-line overrides, the summary, the batch records,
        the best reward with its record and evaluation, and under ``rounds/`` every reward's
        code and check, the designer's replies and the batches given up on.
        ``candidates.json`` repeats ``rounds.json`` and stays out; the jobs' results are
        :meth:`result_file` of each of :meth:`job_dirs`."""
        fixed = [self.config_file, self.hydra_overrides_file, self.summary_file,
                 self.rounds_file, self.best_record, self.eval_file, self.best_reward]
        rounds = self.root / "rounds"
        asked: list[Path] = []
        if rounds.is_dir():
            for batch in sorted(rounds.glob("b*")):
                asked += [f for f in sorted(batch.rglob("*"))
                          if f.name in ("replies.json", "gave_up.json")
                          or f.name.endswith((".py", ".check.json"))]
        return [f for f in fixed if f.is_file()] + [f for f in asked if f.is_file()]

    @staticmethod
    def checkpoint_file(job_dir: Path) -> Path:
        return job_dir / "checkpoint.pt"


def describe_run_dir(run_dir: Path) -> str:
    """What a run directory holds, in a few words, for the line a resume starts with.

    E.g. ``"2 batches asked; 5 jobs finished, 1 to continue from its checkpoint; finished
    before"`` (nothing is read but file names and ``summary.json``'s status).
    """
    layout = RunLayout(run_dir)
    batches = layout.batches_asked()
    jobs = layout.job_dirs()
    done = sum(layout.result_file(d).exists() for d in jobs)
    partial = [d for d in jobs
               if layout.checkpoint_file(d).exists() and not layout.result_file(d).exists()]
    parts = [f"{batches} batch{'es' if batches != 1 else ''} asked",
             f"{done} job{'s' if done != 1 else ''} finished"]
    if partial:
        parts[-1] += f", {len(partial)} to continue from its checkpoint"
    summary = layout.summary_file
    if summary.exists():
        try:
            status = json.loads(summary.read_text()).get("status", "")
        except (OSError, ValueError):
            status = "unreadable"
        parts.append(f"summary: {status}")
    return "; ".join(parts)
