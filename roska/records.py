"""The run directory's records: one typed dataclass per file kind, one JSON form, one version.

Everything a run writes about itself goes through this module, and everything that reads a run
(``roska.report``, resume) reads through it::

    <run>/config.yaml                      the resolved config (Hydra's YAML)
    <run>/summary.json                     Summary           (written when the run ends)
    <run>/rounds.json                      RoundsFile        (every batch, updated as they end)
    <run>/clock.json                       each process's seconds (roska.evolution.clock)
    <run>/candidates.json                  CandidatesFile    (every candidate of the run)
    <run>/best/best.json                   BestRecord        (+ policy.pt, reward.py)
    <run>/rounds/bNN/askA/<name>.check.json  RewardCheck     (a reward that passed its checks)
    <run>/rounds/bNN/gave_up.json          GaveUpRecord      (a batch whose rewards all failed)
    <run>/jobs/<key>/result.json           JobResult         (+ state.pt)

JSON is strict (``json.loads`` of any file parses under ``python -m json.tool``): a non-finite
float is written as ``null`` and read back as ``nan``; a record's ``status`` says why it has no
score. Each file carries ``schema_version``; a file of another version raises
:class:`RecordError` naming the file and both versions; a damaged one (truncated, not JSON)
raises :class:`CorruptRecord` naming the file and what to do about it.

Paths are stored relative: a record's path fields (``metadata={"path": True}``) are written
relative to the run directory (a check record's relative to its own directory, where its code
and TorchScript files lie), and read back as absolute paths under the directory the record is
read from. A run directory moved or copied elsewhere reads its own files. A path outside that
directory is kept absolute (and records of older roskas, which stored absolute paths, read as
they were written).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import os
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from roska.metrics import mts

#: Version of the record layout this roska writes and reads.
SCHEMA_VERSION = 2

R = TypeVar("R", bound="Record")
F = TypeVar("F", bound="FileRecord")


class RecordError(ValueError):
    """A run record is missing, unreadable, or of another schema version; the message says which."""


class CorruptRecord(RecordError):
    """A record file that exists but does not parse (truncated, altered); names the file."""


def path_field(default: Any = None) -> Any:
    """A dataclass field holding a file path: stored relative to the record's root directory."""
    return dataclasses.field(default=default, metadata={"path": True})


# -- strict JSON -----------------------------------------------------------------------------------
def strict(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced by ``None`` (JSON has no NaN or inf)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Write ``obj`` as strict JSON, atomically (a temporary file, then ``os.replace``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(strict(obj), indent=1, allow_nan=False))
    os.replace(tmp, path)


def read_json(path: str | os.PathLike[str]) -> Any:
    """Parse a JSON file; a missing or malformed file is a :class:`RecordError` naming it."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise RecordError(f"{path}: missing") from None
    except (OSError, ValueError) as err:
        raise CorruptRecord(f"{path}: unreadable ({type(err).__name__}: {err})") from None


def sha256_file(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _nan_if_none(x: Any) -> float:
    return math.nan if x is None else float(x)


def _from_value(tp: Any, value: Any, where: str) -> Any:
    """``value`` (parsed JSON) as type ``tp``: records recursively, ``null`` floats as NaN."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _from_value(args[0], value, where) if len(args) == 1 else value
    if tp is float:
        return _nan_if_none(value)
    if isinstance(tp, type) and issubclass(tp, Record):
        if not isinstance(value, Mapping):
            raise RecordError(f"{where}: expected an object, got {type(value).__name__}")
        return tp._from_mapping(value, where)
    if origin is list:
        (arg,) = typing.get_args(tp) or (Any,)
        if not isinstance(value, list):
            raise RecordError(f"{where}: expected a list, got {type(value).__name__}")
        return [_from_value(arg, v, f"{where}[{i}]") for i, v in enumerate(value)]
    if origin is dict:
        _, arg = typing.get_args(tp) or (str, Any)
        if not isinstance(value, Mapping):
            raise RecordError(f"{where}: expected an object, got {type(value).__name__}")
        return {k: _from_value(arg, v, f"{where}.{k}") for k, v in value.items()}
    return value


def _hints(cls: type) -> dict[str, Any]:
    """The resolved type hints of a record class (once per class: a run's records are read by
    the thousand, trials and epochs)."""
    return _cached_hints(cls)


@functools.cache
def _cached_hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


# -- relative paths --------------------------------------------------------------------------------
def _type_has_paths(tp: Any) -> bool:
    if isinstance(tp, type) and issubclass(tp, Record):
        return _has_paths(tp)
    return any(_type_has_paths(a) for a in typing.get_args(tp))


def _has_paths(cls: type) -> bool:
    return _cached_has_paths(cls)


@functools.cache
def _cached_has_paths(cls: type) -> bool:
    hints = _hints(cls)
    return any(f.metadata.get("path") or _type_has_paths(hints[f.name])
               for f in dataclasses.fields(cls))


def _convert(tp: Any, value: Any, fn: Any) -> Any:
    """``value`` (JSON data of type ``tp``) with ``fn`` applied to every path field in it."""
    if value is None:
        return None
    if isinstance(tp, type) and issubclass(tp, Record):
        if not isinstance(value, Mapping) or not _has_paths(tp):
            return value
        hints = _hints(tp)
        out = dict(value)
        for f in dataclasses.fields(tp):
            v = value.get(f.name)
            if v is None:
                continue
            if f.metadata.get("path"):
                out[f.name] = fn(v) if isinstance(v, str) and v else v
            elif _type_has_paths(hints[f.name]):
                out[f.name] = _convert(hints[f.name], v, fn)
        return out
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return _convert(args[0], value, fn) if len(args) == 1 else value
    if origin is list and isinstance(value, list):
        (arg,) = typing.get_args(tp) or (Any,)
        return [_convert(arg, v, fn) for v in value]
    if origin is dict and isinstance(value, Mapping):
        _, arg = typing.get_args(tp) or (str, Any)
        return {k: _convert(arg, v, fn) for k, v in value.items()}
    return value


def relative_to_root(path: str, root: Path) -> str:
    """``path`` relative to ``root`` (POSIX form) when it lies inside it, else absolute."""
    p = os.path.abspath(path)
    for a, r in ((p, os.path.abspath(root)), (os.path.realpath(p), os.path.realpath(root))):
        try:
            return Path(a).relative_to(r).as_posix()
        except ValueError:
            continue
    return p


def under_root(path: str, root: Path) -> str:
    """A stored ``path`` as an absolute path: a relative one under ``root``."""
    return path if os.path.isabs(path) else str(Path(root) / path)


@dataclasses.dataclass
class Record:
    """Base of every record: ``to_json``/``from_json`` through the dataclass's type hints."""

    def to_json(self) -> dict[str, Any]:
        """The record as strict-JSON-ready data (non-finite floats as ``None``)."""
        return strict(dataclasses.asdict(self))

    @classmethod
    def _from_mapping(cls: type[R], data: Mapping[str, Any], where: str) -> R:
        hints = _hints(cls)
        kwargs = {}
        for f in dataclasses.fields(cls):
            if f.name in data:
                kwargs[f.name] = _from_value(hints[f.name], data[f.name], f"{where}.{f.name}")
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise RecordError(f"{where}: field {f.name!r} missing")
        return cls(**kwargs)

    @classmethod
    def from_json(cls: type[R], data: Any, where: str = "") -> R:
        """Build from parsed JSON; wrong shapes are a :class:`RecordError` naming ``where``."""
        if not isinstance(data, Mapping):
            raise RecordError(f"{where or cls.__name__}: expected an object")
        return cls._from_mapping(data, where or cls.__name__)


@dataclasses.dataclass
class FileRecord(Record):
    """A record that is a whole file: written with its ``schema_version``, checked on read."""

    schema_version: int = SCHEMA_VERSION

    #: directories between the file and the root its paths are relative to (the run directory)
    _root_depth: ClassVar[int] = 0
    #: what to do about a damaged file of this kind (appended to :class:`CorruptRecord`)
    _repair: ClassVar[str] = (
        "it is derived from the run's other records: resume the run "
        "(python -m roska.main resume=<run dir>) to write it again"
    )

    @classmethod
    def root_of(cls, path: str | os.PathLike[str]) -> Path:
        """The directory this kind of record at ``path`` stores its paths relative to."""
        parents = Path(os.path.abspath(path)).parents
        return parents[min(cls._root_depth, len(parents) - 1)]

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the record (strict JSON, atomic, paths relative) and return its path."""
        self.schema_version = SCHEMA_VERSION
        root = self.root_of(path)
        write_json(path, _convert(type(self), self.to_json(),
                                  lambda p: relative_to_root(p, root)))
        return Path(path)

    @classmethod
    def load(cls: type[F], path: str | os.PathLike[str]) -> F:
        """Read a record file; another schema version is a clear :class:`RecordError`.

        A damaged file is a :class:`CorruptRecord` naming it and what to do. Relative paths
        come back absolute, under the directory the file is read from.
        """
        try:
            data = read_json(path)
        except CorruptRecord as err:
            raise CorruptRecord(f"{err}; {cls._repair}") from None
        if not isinstance(data, Mapping):
            raise CorruptRecord(f"{path}: expected a JSON object; {cls._repair}")
        version = data.get("schema_version", 1)
        if version != SCHEMA_VERSION:
            raise RecordError(
                f"{path}: written by roska's run-record schema version {version}; this roska "
                f"reads version {SCHEMA_VERSION}. Re-run it, or read it with the roska that "
                "wrote it."
            )
        root = cls.root_of(path)
        return cls.from_json(_convert(cls, data, lambda p: under_root(p, root)), str(path))


# -- rewards ---------------------------------------------------------------------------------------
@dataclasses.dataclass
class RewardSpec(Record):
    """What a policy trains on: ``builtin`` (``human``/``sparse``) or ``code`` (a checked reward).

    Attributes:
        kind: ``"builtin"`` or ``"code"``.
        name: the built-in's name, or the candidate's name.
        check: for ``code``: the path of its :class:`RewardCheck` file.
    """

    kind: str
    name: str
    check: str | None = path_field()


@dataclasses.dataclass
class TermStatsRecord(Record):
    """Statistics of one reward term (or the total) over the dry run's batch."""

    mean: float
    min: float
    max: float


@dataclasses.dataclass
class DryRunRecord(Record):
    """What the dry run measured (:class:`roska.reward.compile.DryRunReport` as data)."""

    num_envs: int
    total: TermStatsRecord
    terms: dict[str, TermStatsRecord]
    elapsed_s: float


@dataclasses.dataclass
class RewardCheck(FileRecord):
    """A reward that passed the static checks, the TorchScript compile and the dry run, once.

    Jobs load the reward from this record (after verifying both hashes) instead of checking it
    again: the compiled function is the saved TorchScript file, not the code re-imported.

    Attributes:
        name: the candidate's name.
        code_path: the checked module file.
        sha256: SHA-256 of ``code_path``'s bytes.
        script_path: the saved TorchScript function (``torch.jit.load`` gives it back).
        script_sha256: SHA-256 of ``script_path``'s bytes.
        function_name: the reward function's name in the code.
        arg_names: its parameters (reward-state names, in order): the signature.
        dry_run: the dry run's measurements.
    """

    _root_depth: ClassVar[int] = 0  # its files lie beside it: paths relative to its directory
    _repair: ClassVar[str] = "delete it (and resume) to check the reward again"

    name: str = ""
    code_path: str = path_field("")
    sha256: str = ""
    script_path: str = path_field("")
    script_sha256: str = ""
    function_name: str = "compute_reward"
    arg_names: list[str] = dataclasses.field(default_factory=list)
    dry_run: DryRunRecord | None = None


# -- searches and jobs -----------------------------------------------------------------------------
@dataclasses.dataclass
class TrialRecord(Record):
    """One evaluated fusion ratio of an alpha search (:mod:`roska.evolution.search`).

    Attributes:
        alpha (float): the fusion ratio evaluated.
        score (float): the score returned by the callback (as returned, possibly non-finite).
        epochs (int): epochs spent by this evaluation.
        frames (int): frames spent by this evaluation.
        index (int): 0-based position in the order of evaluation.
        kind (str): how the alpha was chosen: ``"initial"`` (SC-BO's initial design),
            ``"acquisition"`` (maximiser of log-EI), ``"grid"`` (best log-EI on the grid, because
            the maximiser was already evaluated), ``"gap"`` (midpoint of the widest gap, if the
            grid is exhausted), ``"uniform"`` or ``"fixed"``.
        acq_value (float | None): log-EI at ``alpha`` when chosen by the acquisition, else None.
        se (float): the standard error of ``score`` as given by the callback (known observation
            noise, used by SC-BO's GP); NaN when unknown. Written as null when NaN, and records
            written before this field existed read back with NaN.
    """

    alpha: float
    score: float
    epochs: int
    frames: int
    index: int = 0
    kind: str = ""
    acq_value: float | None = None
    se: float = math.nan


@dataclasses.dataclass
class SearchRecord(Record):
    """An alpha search: every trial, the best alpha and, for SC-BO, the GP posterior."""

    best_alpha: float
    best_score: float
    total_epochs: int
    total_frames: int
    trials: list[TrialRecord] = dataclasses.field(default_factory=list)
    posterior: dict[str, Any] | None = None
    overhead_s: list[float] = dataclasses.field(default_factory=list)

    def best_trial(self) -> TrialRecord | None:
        """The trial whose alpha is the best alpha (first on ties), or ``None``."""
        for t in self.trials:
            if math.isfinite(self.best_alpha) and abs(t.alpha - self.best_alpha) < 1e-12:
                return t
        return None


def epoch_record(d: Mapping[str, Any]) -> dict[str, Any]:
    """An epoch record read from JSON, with its ``null`` figures back as NaN."""
    out = dict(d)
    for k, v in d.items():
        if v is None and k not in ("epoch", "frames"):
            out[k] = math.nan
        elif isinstance(v, Mapping):
            out[k] = {kk: math.nan if vv is None else vv for kk, vv in v.items()}
    return out


@dataclasses.dataclass
class JobResult(FileRecord):
    """What a training job returns (``jobs/<key>/result.json``).

    Attributes:
        key: the job's key (its directory name).
        status: ``"ok"`` or ``"failed"``.
        reason: why it failed (empty when ok).
        records: per-epoch records (``EpochRecord.to_dict()``) of the policy's lineage in this
            job: the best trial's epochs (search jobs), then the training after it.
        search: the alpha search, for jobs that evolve a policy.
        state_path: the kept state (``state.pt``), when ok: under ``policy.keep=best`` the one
            its fitness scored, the state after the first :attr:`best_epoch` epochs of
            :attr:`records`; under ``keep=last`` the state at the end.
        state_sha256: SHA-256 of ``state_path``'s bytes, recorded by the orchestrator when the
            result comes back (empty: not recorded yet); every use of the state verifies it.
        last_state_path: the state at the end of training (``last.pt``) where it is not the
            kept one: a winner's extension continues from it.
        last_sha256: its SHA-256, as :attr:`state_sha256`.
        fitness, fitness_se: the fitness of the job's epochs (:mod:`roska.fitness`; windows
            and noise over the phase it continues) and its standard error.
        best_epoch: epochs of :attr:`records` trained by the kept state (-1: unknown, records
            of an older roska).
        validation_frames: env steps of the validation rounds (``fitness=validation``).
        epochs, frames: every epoch and frame the job trained (all trials included).
        fault: whose fault a failure is: ``"candidate"`` (its reward or its training: raised,
            non-finite, too slow, over the memory ceiling, killed the worker; permanent, never
            retried) or ``"infrastructure"`` (the machine or the run: out of memory outside the
            reward, disk full, interrupted, a bug; retried on resume); empty when ok.
    """

    _root_depth: ClassVar[int] = 2  # jobs/<key>/result.json
    _repair: ClassVar[str] = (
        "delete the job's directory to train the job again (resuming the run does it)"
    )

    key: str = ""
    status: str = "ok"
    reason: str = ""
    fault: str = ""
    records: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    search: SearchRecord | None = None
    state_path: str | None = path_field()
    state_sha256: str = ""
    epochs: int = 0
    frames: int = 0
    last_state_path: str | None = path_field()
    last_sha256: str = ""
    fitness: float = math.nan
    fitness_se: float = math.nan
    best_epoch: int = -1
    validation_frames: int = 0

    def __post_init__(self) -> None:
        self.records = [epoch_record(r) for r in self.records]

    @property
    def end_state(self) -> tuple[str | None, str]:
        """The state at the end of training and its SHA-256 (what a continuation starts from)."""
        if self.last_state_path:
            return self.last_state_path, self.last_sha256
        return self.state_path, self.state_sha256

    @property
    def mts(self) -> float:
        """float: the max per-epoch task score of :attr:`records` (NaN without records)."""
        return mts(self.records)


# -- candidates, batches, the best, the summary ----------------------------------------------------
@dataclasses.dataclass
class CandidateRecord(Record):
    """One reward of one batch and what became of it.

    Attributes:
        batch, index: where it was asked.
        name: its name (file stem of its code).
        status: ``"ok"``, ``"compile_error"`` or ``"train_failed"``.
        error: the execution-error feedback (compile) or the training failure.
        reward: what its job trained on.
        code_path: its code (``None`` for built-ins, or a reply without code).
        score: ``V``: the MTS of its evaluation phase (NaN, written ``null``, unless ok).
        epochs, frames: its job's totals.
        search: its alpha search (evolved candidates).
        job: its job's key.
    """

    batch: int
    index: int
    name: str
    status: str
    error: str = ""
    reward: RewardSpec | None = None
    code_path: str | None = path_field()
    score: float = math.nan
    epochs: int = 0
    frames: int = 0
    search: SearchRecord | None = None
    job: str | None = None


@dataclasses.dataclass
class BatchRecord(Record):
    """One batch of the schedule: its candidates, winner and outcome."""

    batch: int
    dp_round: int
    candidates: list[CandidateRecord] = dataclasses.field(default_factory=list)
    outcome: str = ""
    winner: str | None = None
    winner_score: float | None = None
    best_score_before: float | None = None
    feedback_from: str | None = None
    extension: str | None = None


@dataclasses.dataclass
class RoundsFile(FileRecord):
    """``rounds.json``: the batches so far."""

    batches: list[BatchRecord] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class CandidatesFile(FileRecord):
    """``candidates.json``: every candidate of the run, failed ones included."""

    candidates: list[CandidateRecord] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class BestRecord(FileRecord):
    """``best/best.json``: theta_best's V, the batch it came from, and its reward."""

    _root_depth: ClassVar[int] = 1  # best/best.json

    score: float = math.nan
    batch: int = 0
    reward: RewardSpec | None = None
    code_path: str | None = path_field()
    se: float = math.nan
    best_epoch: int = -1


@dataclasses.dataclass
class BestEntry(Record):
    """The best after one batch: its score and reward (code path, or the built-in's name)."""

    batch: int
    score: float
    code: str | None = path_field()
    reward: str = ""


@dataclasses.dataclass
class LLMUsage(Record):
    """What the designer was asked and what it cost.

    ``cost_usd`` is every reply's recorded cost; ``cost_usd_spent`` the part of the replies the
    API answered for this run, ``cost_usd_replayed`` the part read back from a response cache
    (``llm.replay``, a shared ``llm.cache_dir``: paid by the run that recorded them, not by
    this one). ``cached_replies`` counts the latter.
    """

    calls: int = 0
    replies: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float = 0.0
    cached_replies: int = 0
    cost_usd_spent: float = 0.0
    cost_usd_replayed: float = 0.0

    def add(self, reply: Any) -> None:
        """Count one :class:`~roska.llm.base.Reply` (its ``cached`` flag says whose cost)."""
        self.replies += 1
        self.prompt_tokens += int(reply.prompt_tokens)
        self.completion_tokens += int(reply.completion_tokens)
        self.cost_usd += float(reply.cost_usd)
        if reply.cached:
            self.cached_replies += 1
            self.cost_usd_replayed += float(reply.cost_usd)
        else:
            self.cost_usd_spent += float(reply.cost_usd)


@dataclasses.dataclass
class EvalRecord(FileRecord):
    """``best/eval.json``: the final policy's held-out evaluation (and optional retraining).

    Attributes:
        episodes: complete episodes scored.
        score: their mean fitness (the task score's scale).
        ci95: 95% bootstrap interval over episodes.
        episode_scores: each episode's fitness.
        seed: the evaluation seed.
        checkpoint_sha256: SHA-256 of the evaluated ``best/policy.pt``.
        retrain_mts: MTS of each from-scratch retraining of the final reward.
        retrain_jobs: their job keys.
    """

    _root_depth: ClassVar[int] = 1  # best/eval.json
    _repair: ClassVar[str] = "delete it (and resume) to evaluate the final policy again"

    episodes: int = 0
    score: float = math.nan
    ci95: list[float] = dataclasses.field(default_factory=list)
    episode_scores: list[float] = dataclasses.field(default_factory=list)
    seed: int = 0
    checkpoint_sha256: str = ""
    retrain_mts: list[float] = dataclasses.field(default_factory=list)
    retrain_jobs: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Summary(FileRecord):
    """``summary.json``: one shape for every method.

    Attributes:
        task, method, scale, seed: what ran.
        label: the method row's report name (``roska_fixed(alpha=0.5)``).
        mts: the paper's MTS of the final policy: the max per-epoch mean task score of its last
            training phase (up to its kept state), whatever the fitness.
        fitness: the fitness every decision used (``mts``, ``smoothed``, ``validation``).
        fitness_value, fitness_se: the final policy's fitness (its V) and standard error.
        keep: ``policy.keep``: ``best`` (the scored state) or ``last``.
        best_epoch: epochs of its job's records trained by the kept state (the job is the
            last of ``best_history``'s batch: the winner's candidate job or its extension).
        final_window: the mean task score of the last 10 % (at least one) of the kept
            policy's last-phase epochs up to its kept state.
        validation_frames: env steps of every validation round (``fitness=validation``),
            beside ``tts_frames`` (which counts training only).
        tts_epochs, tts_frames: every epoch and frame the run trained (exact TTS).
        planned_tts_epochs: the TTS its method's schedule plans at its scale (equal to
            ``tts_epochs`` when nothing failed).
        sequential_epochs: epochs the final policy trained in sequence (its own lineage:
            from-scratch start, best alpha trials, post-training and extensions).
        frames_per_epoch: ``num_envs x ppo.horizon``.
        batches, candidates, failed_candidates: counts.
        best_batch: the batch theta_best came from.
        best_reward, best_checkpoint: files of the final policy's reward and state.
        best_history: the best after each batch.
        llm: designer usage.
        eval_score: the final policy's mean fitness on held-out episodes (deterministic
            actions, fresh seeds; NaN/``null`` without an evaluation).
        eval_ci95: its 95% bootstrap interval over episodes.
        eval_episodes: how many episodes.
        retrain_mts, retrain_mts_std, retrain_seeds: the final reward retrained from scratch
            (``eval.retrain_seeds`` seeds, T_eureka each): mean and sample std of their MTS.
        wall_s: seconds of this process (a resumed run counts only its own).
        run_wall_s: seconds of every process that worked on the run (``clock.json``, to
            within its 30 s beat; a killed process's time is counted, including work its
            successor redid); NaN when an earlier process's time is unknown (resumed from a
            directory written before the clock) or in records from before it.
        processes: how many processes worked on the run (1: never resumed; 0: not recorded).
        commits: the commit each of those processes ran, in order (``""``: unknown: an installed
            wheel, or a process from before commits were kept; ``+dirty``: with local changes;
            :func:`roska.provenance.source_commit`).
        status: ``"finished"`` (the whole schedule ran) or ``"stopped"`` (a batch failed for
            good: the summary is of the best so far; resuming asks that batch afresh).
        stop_reason: why a stopped run stopped.
    """

    task: str = ""
    method: str = ""
    scale: str = ""
    seed: int = 0
    label: str = ""
    mts: float = math.nan
    fitness: str = "mts"
    fitness_value: float = math.nan
    fitness_se: float = math.nan
    keep: str = "last"
    best_epoch: int = -1
    final_window: float = math.nan
    validation_frames: int = 0
    tts_epochs: int = 0
    tts_frames: int = 0
    planned_tts_epochs: int = 0
    sequential_epochs: int = 0
    frames_per_epoch: int = 0
    batches: int = 0
    candidates: int = 0
    failed_candidates: int = 0
    best_batch: int = 0
    best_reward: str | None = path_field()
    best_checkpoint: str | None = path_field()
    best_history: list[BestEntry] = dataclasses.field(default_factory=list)
    llm: LLMUsage = dataclasses.field(default_factory=LLMUsage)
    eval_score: float = math.nan
    eval_ci95: list[float] = dataclasses.field(default_factory=list)
    eval_episodes: int = 0
    retrain_mts: float = math.nan
    retrain_mts_std: float = math.nan
    retrain_seeds: int = 0
    wall_s: float = 0.0
    run_wall_s: float = math.nan
    processes: int = 0
    commits: list[str] = dataclasses.field(default_factory=list)
    status: str = "finished"
    stop_reason: str = ""


@dataclasses.dataclass
class GaveUpRecord(FileRecord):
    """``rounds/bNN/gave_up.json``: a batch whose rewards all failed their checks for good.

    A resumed run replays the ``attempts`` stored asks, then asks afresh (as many attempts
    again as one run makes) instead of replaying the same failures.
    """

    _root_depth: ClassVar[int] = 2

    batch: int = 0
    attempts: int = 0
    reason: str = ""


@dataclasses.dataclass
class Best:
    """``theta_best`` and ``R_best`` while a run runs: the state file, the reward, its records, V.

    Not a file: :class:`BestRecord` and ``best/`` are what a run writes of it.

    Attributes:
        state_path: the trained state (``jobs/<key>/state.pt``).
        reward: the reward it trained on.
        code_path: the reward's checked code (``None``: a built-in).
        code: that code's text ("" for a built-in).
        records: the epoch records of its last training phase (V is scored on them).
        score: V, its fitness.
        batch: the batch it won.
        lineage: epochs this policy trained in sequence, from its from-scratch start.
        state_sha256: SHA-256 of ``state_path``, verified before every use.
        se: V's standard error.
        best_epoch: epochs of its job's records trained by the kept state.
        trained: epochs of :attr:`records` trained by the kept state (all under
            ``policy.keep=last``).
        scored: how many of :attr:`records` lead up to the epoch that scored it.
    """

    state_path: str
    reward: RewardSpec
    code_path: str | None
    code: str
    records: list[dict[str, Any]]
    score: float
    batch: int
    lineage: int = 0
    state_sha256: str = ""
    se: float = math.nan
    best_epoch: int = -1
    trained: int = 0
    scored: int = 0


# -- a job's checkpoints (torch files: they hold tensors) --------------------------------------------
#: version of the checkpoints' layout
CHECKPOINT_FORMAT = 1


@dataclasses.dataclass
class PhaseCheckpoint:
    """A job stopped in its final training phase: what its result needs, and the trainer.

    Attributes:
        job: the job's fingerprint (a checkpoint of another job is refused).
        search: its alpha search's record (``SearchRecord.to_json()``), if it searched.
        records: epoch records before the phase (the search's best trial).
        epochs: epochs trained before the phase.
        frames: frames trained before the phase.
        phase: the phase's epoch records so far.
        log_step: the logger's step at the last epoch (later steps are dropped on resume).
        trainer: :meth:`~roska.rl.trainer.PPOTrainer.resume_state` at the end of that epoch.
        keeper: the phase's :class:`~roska.evolution.keep.Keeper` (its scores, best and kept
            state), ``None`` in checkpoints of an older roska.
        best_trial: the search's best trial (its states, records and fitness), if it searched.
        validation_frames: env steps of the search's validation rounds.
    """

    job: str
    search: dict[str, Any] | None
    records: list[dict[str, Any]]
    epochs: int
    frames: int
    phase: list[dict[str, Any]]
    log_step: int
    trainer: dict[str, Any]
    keeper: dict[str, Any] | None = None
    best_trial: dict[str, Any] | None = None
    validation_frames: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {"format": CHECKPOINT_FORMAT, **dataclasses.asdict(self)}


@dataclasses.dataclass
class SearchCheckpoint:
    """A job stopped in its alpha search: every trial so far, and the best one's policy.

    Attributes:
        job: the job's fingerprint.
        trials: per trial, ``alpha``, ``score``, ``epochs``, ``frames``.
        best: index of the best trial (highest finite score, the first on ties), or ``None``.
        best_policy: its ``state`` and ``records``, or ``None``.
    """

    job: str
    trials: list[dict[str, Any]]
    best: int | None
    best_policy: dict[str, Any] | None

    #: ``stage`` of a search checkpoint (one of the final phase has none)
    STAGE: ClassVar[str] = "search"

    def to_dict(self) -> dict[str, Any]:
        return {"format": CHECKPOINT_FORMAT, "stage": self.STAGE, **dataclasses.asdict(self)}


def checkpoint_from_dict(d: Any) -> PhaseCheckpoint | SearchCheckpoint:
    """The typed checkpoint of a loaded ``checkpoint.pt``.

    Raises:
        ValueError: not a checkpoint of :data:`CHECKPOINT_FORMAT` (the message says what).
    """
    if not isinstance(d, Mapping) or d.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"not of layout {CHECKPOINT_FORMAT}")
    try:
        if d.get("stage") == SearchCheckpoint.STAGE:
            return SearchCheckpoint(d["job"], list(d["trials"]), d["best"], d["best_policy"])
        return PhaseCheckpoint(d["job"], d["search"], list(d["records"]), int(d["epochs"]),
                               int(d["frames"]), list(d["phase"]), int(d["log_step"]),
                               d["trainer"], d.get("keeper"), d.get("best_trial"),
                               int(d.get("validation_frames", 0)))
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(f"of layout {CHECKPOINT_FORMAT} but lacks {err}") from None


__all__ = [
    "SCHEMA_VERSION",
    "CHECKPOINT_FORMAT",
    "BatchRecord",
    "Best",
    "BestEntry",
    "BestRecord",
    "CandidateRecord",
    "CandidatesFile",
    "CorruptRecord",
    "DryRunRecord",
    "EvalRecord",
    "FileRecord",
    "GaveUpRecord",
    "JobResult",
    "LLMUsage",
    "PhaseCheckpoint",
    "Record",
    "RecordError",
    "RewardCheck",
    "RewardSpec",
    "RoundsFile",
    "SearchCheckpoint",
    "SearchRecord",
    "Summary",
    "TermStatsRecord",
    "TrialRecord",
    "checkpoint_from_dict",
    "epoch_record",
    "path_field",
    "read_json",
    "sha256_file",
    "strict",
    "write_json",
]
