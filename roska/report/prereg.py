"""A pre-registered analysis: the comparisons fixed in advance, tested and verdicted first.

A study folder (``results/<study>/``) may hold ``preregistration.json`` beside its
human-readable ``PREREGISTRATION.md``. When a folder given to ``python -m roska.report`` holds
one (:func:`find_preregistration` looks for ``<root>/preregistration.json`` in each root),
``report.md`` and ``results.md`` start with the section :func:`prereg_section`: the
registered comparisons, family by family, each with its paired test and a verdict by the rule
fixed here (:func:`verdict`), then the provenance of the runs the verdicts rest on (whether
each run's first process ran a commit that descends from the registration's). A line then
says that everything below it is exploratory. Without the file the report is what it was.

The file (:meth:`Preregistration.load` checks it; a bad one is a :class:`PreregError` that
names the file and the key)::

    {"registered_at": "<the commit's hash; empty while it is not known>",
     "endpoint": "held-out evaluation",
     "alpha": 0.05,
     "families": [
       {"name": "primary",
        "comparisons": [{"task": "ant", "a": "roska", "b": "eureka"},
                        {"task": "humanoid", "a": "roska", "b": "eureka"}]},
       {"name": "secondary",
        "comparisons": [{"task": "ant", "a": "roska", "b": "roska_frozen", "scale": "cpu"}]}]}

An optional top-level ``"sensitivity"`` lists pre-specified re-analyses, each a registered
family's comparisons on a subset of the seeds (e.g. the seeds no pilot had run)::

    "sensitivity": [{"name": "unseen seeds", "family": "primary", "seeds": [3, 4, 5, 6, 7]}]

Each is printed after the families (its intervals and unadjusted p; no verdict: the verdicts
are the families').

``endpoint`` is a heading of :data:`~roska.report.tables.SCORES` (``"MTS"`` or ``"held-out
evaluation"``); ``a`` and ``b`` are the report's method names (``roska``, ``eureka``,
``roska_frozen``, ``roska_fixed(alpha=1)``: :attr:`~roska.report.runs.Run.method`);
``scale`` is optional (needed only where the runs of a task and its two methods span more than
one scale). A comparison is ``a − b``: the endpoint of A's run minus B's, paired by seed.

Verdict rule (:func:`verdict`): with ``p`` the two-sided paired t-test of the ``n`` seed-paired
differences (:func:`~roska.report.tables.paired_test`) and ``p (Holm)`` Holm's step-down over
the family's registered comparisons only (:func:`~roska.report.tables.holm`; a missing
comparison counts in the family with p = 1, so that the family is the one registered):

- fewer than 2 pairs: ``missing: <what is missing>``;
- ``p (Holm) < alpha`` and mean difference > 0: ``<A> better than <B>``;
- ``p (Holm) < alpha`` and mean difference < 0: ``<A> worse than <B>``;
- otherwise: ``no difference resolved``.

Worked example: a family of two, alpha 0.05. Ant's roska − eureka differences over seeds
0, 1, 2 are 0.9, 1.0, 1.1: mean 1, s = 0.1, t = 1 / (0.1 / sqrt 3) = 17.32 with 2 degrees of
freedom, p = 1 − t / sqrt(t² + 2) = 0.0033 (Student's t with 2 degrees of freedom), interval
1 ± 4.303 × 0.1 / sqrt 3 = 1 ± 0.25. Humanoid's are 1, 2, 3: mean 2, s = 1, t = 3.46,
p = 1 − sqrt(6 / 7) = 0.0742. Holm: 2 × 0.0033 = 0.0066, then max(0.0066, 1 × 0.0742) =
0.0742. So ant reads ``roska better than eureka`` (0.0066 < 0.05), humanoid ``no difference
resolved`` (0.0742), although its interval, 2 ± 2.48, is printed all the same.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import subprocess
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from roska.provenance import DIRTY
from roska.report.runs import Run, finite
from roska.report.tables import (
    DASH,
    SCORES,
    Groups,
    Paired,
    Score,
    by_seed,
    fmt_diff,
    fmt_p,
    holm,
    md_table,
    paired_test,
)

#: The file a study folder holds its machine-readable pre-registration in.
FILENAME = "preregistration.json"
#: The human-readable pre-registration looked for beside it (linked when present).
HUMAN_FILENAME = "PREREGISTRATION.md"
#: Fewer seed pairs than this make a comparison ``missing`` (a t-test needs 2).
MIN_PAIRS = 2
#: What a commit (registered or recorded) must look like to be handed to git.
_COMMIT = re.compile(r"[0-9a-fA-F]{4,64}")
#: The keys of the file, of a family and of a comparison (``scale`` is optional).
_TOP_KEYS = ("registered_at", "endpoint", "alpha", "families")
_FAMILY_KEYS = ("name", "comparisons")
_OPTIONAL_TOP_KEYS = ("sensitivity",)
_SENSITIVITY_KEYS = ("name", "family", "seeds")
_COMPARISON_KEYS = ("task", "a", "b")
_OPTIONAL_COMPARISON_KEYS = ("scale",)
#: The line between the pre-registered section and the rest of the report.
EXPLORATORY = (
    "**Everything below is exploratory** (not pre-registered): its comparisons, Holm families "
    "and verdicts were not fixed in advance, so they suggest and do not confirm."
)


class PreregError(ValueError):
    """A pre-registration file that cannot be used (its message names the file and the key)."""


@dataclasses.dataclass(frozen=True)
class Comparison:
    """One registered comparison: ``a − b`` on one task, paired by seed.

    Attributes:
        task: the task.
        a: the method (report name) whose endpoint is minuend.
        b: the method it is compared with.
        scale: the scale, or ``None`` (the one scale the task's runs of ``a`` and ``b`` have).
    """

    task: str
    a: str
    b: str
    scale: str | None = None


@dataclasses.dataclass(frozen=True)
class Family:
    """A family of comparisons, Holm-adjusted together and with no other.

    Attributes:
        name: its name (``"primary"``, ``"secondary"``).
        comparisons: its comparisons, in the registered order (at least one).
    """

    name: str
    comparisons: tuple[Comparison, ...]


@dataclasses.dataclass(frozen=True)
class Sensitivity:
    """A pre-specified re-analysis: a family's comparisons on some of the seeds only.

    Attributes:
        name: its name (printed).
        family: the registered family whose comparisons it re-tests.
        seeds: the seeds kept (a pair counts when both its runs have one of them).
    """

    name: str
    family: str
    seeds: tuple[int, ...]


@dataclasses.dataclass(frozen=True)
class Preregistration:
    """``preregistration.json``, read and checked.

    Attributes:
        path: the file.
        registered_at: the commit the pre-registration was committed at (``""``: not yet known).
        endpoint: the score compared (a heading of :data:`~roska.report.tables.SCORES`).
        alpha: the family-wise error rate of every family, in (0, 1).
        families: the families, in the registered order (at least one).
        sensitivity: the pre-specified re-analyses on subsets of the seeds (may be empty).
    """

    path: Path
    registered_at: str
    endpoint: str
    alpha: float
    families: tuple[Family, ...]
    sensitivity: tuple[Sensitivity, ...] = ()

    @property
    def score(self) -> Score:
        """Score: what :attr:`endpoint` reads from a run."""
        return dict(SCORES)[self.endpoint]

    @classmethod
    def load(cls, path: str | Path) -> Preregistration:
        """Read and check a pre-registration file.

        Args:
            path: the JSON file.

        Returns:
            The pre-registration.

        Raises:
            PreregError: the file cannot be read, is not JSON, or a key is missing, unknown or
                of a bad value (unknown endpoint, alpha outside (0, 1), a family without
                comparisons, a comparison of a method with itself or registered twice); the
                message names the file and the key.
        """
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except OSError as err:
            raise PreregError(f"{path}: cannot be read ({err.strerror or err})") from err
        except json.JSONDecodeError as err:
            raise PreregError(f"{path}: not valid JSON ({err})") from err
        return cls(path=path, **_parse(data, str(path)))


def _fail(where: str, key: str, what: str) -> PreregError:
    return PreregError(f"{where}: key '{key}': {what}")


def _obj(value: Any, where: str, key: str, required: Sequence[str],
         optional: Sequence[str] = ()) -> dict[str, Any]:
    """``value`` as a JSON object with exactly the ``required`` keys (and some ``optional``)."""
    if not isinstance(value, dict):
        raise _fail(where, key or "(top level)", f"expected an object, got {_kind(value)}")
    prefix = f"{key}." if key else ""
    for k in required:
        if k not in value:
            raise _fail(where, prefix + k, "missing")
    for k in value:
        if k not in required and k not in optional:
            allowed = ", ".join(f"'{x}'" for x in (*required, *optional))
            raise _fail(where, prefix + str(k), f"unknown key (allowed: {allowed})")
    return value


def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            type(None): "null"}.get(type(value), "a number")


def _text(value: Any, where: str, key: str, empty: bool = False) -> str:
    if not isinstance(value, str):
        raise _fail(where, key, f"expected a string, got {_kind(value)}")
    if not empty and not value.strip():
        raise _fail(where, key, "empty")
    return value.strip()


def _parse(data: Any, where: str) -> dict[str, Any]:
    """The fields of a :class:`Preregistration` (but its path) from the decoded JSON."""
    top = _obj(data, where, "", _TOP_KEYS, _OPTIONAL_TOP_KEYS)
    registered = _text(top["registered_at"], where, "registered_at", empty=True)
    if registered and not _COMMIT.fullmatch(registered):
        raise _fail(where, "registered_at",
                    f"{registered!r} is not a commit hash (hexadecimal; \"\" while unknown)")
    names = [h for h, _ in SCORES]
    endpoint = top["endpoint"]
    if endpoint not in names:
        raise _fail(where, "endpoint", f"unknown endpoint {endpoint!r} (one of: "
                    + ", ".join(f"'{n}'" for n in names) + ")")
    alpha = top["alpha"]
    if not finite(alpha) or not 0 < alpha < 1:
        raise _fail(where, "alpha", f"{alpha!r} is not a number in (0, 1)")
    fams = top["families"]
    if not isinstance(fams, list) or not fams:
        raise _fail(where, "families", "expected a non-empty list of families")
    families: list[Family] = []
    for i, raw in enumerate(fams):
        key = f"families[{i}]"
        fam = _obj(raw, where, key, _FAMILY_KEYS)
        name = _text(fam["name"], where, f"{key}.name")
        if name in {f.name for f in families}:
            raise _fail(where, f"{key}.name", f"family {name!r} registered twice")
        comps = fam["comparisons"]
        if not isinstance(comps, list) or not comps:
            raise _fail(where, f"{key}.comparisons",
                        f"family {name!r} has no comparisons (expected a non-empty list)")
        parsed: list[Comparison] = []
        for j, rc in enumerate(comps):
            ckey = f"{key}.comparisons[{j}]"
            c = _obj(rc, where, ckey, _COMPARISON_KEYS, _OPTIONAL_COMPARISON_KEYS)
            comp = Comparison(
                task=_text(c["task"], where, f"{ckey}.task"),
                a=_text(c["a"], where, f"{ckey}.a"),
                b=_text(c["b"], where, f"{ckey}.b"),
                scale=_text(c["scale"], where, f"{ckey}.scale") if "scale" in c else None,
            )
            if comp.a == comp.b:
                raise _fail(where, f"{ckey}.b", f"compares {comp.a!r} with itself")
            if comp in parsed:
                raise _fail(where, ckey, f"{comp.task}: {comp.a} − {comp.b} registered twice "
                            f"in family {name!r}")
            parsed.append(comp)
        families.append(Family(name, tuple(parsed)))
    return {"registered_at": registered, "endpoint": endpoint, "alpha": float(alpha),
            "families": tuple(families),
            "sensitivity": _parse_sensitivity(top.get("sensitivity", []), where,
                                              [f.name for f in families])}


def _parse_sensitivity(raw: Any, where: str, families: Sequence[str]) -> tuple[Sensitivity, ...]:
    if not isinstance(raw, list):
        raise _fail(where, "sensitivity", f"expected a list, got {_kind(raw)}")
    out: list[Sensitivity] = []
    for i, entry in enumerate(raw):
        key = f"sensitivity[{i}]"
        e = _obj(entry, where, key, _SENSITIVITY_KEYS)
        name = _text(e["name"], where, f"{key}.name")
        family = _text(e["family"], where, f"{key}.family")
        if family not in families:
            raise _fail(where, f"{key}.family", f"no registered family {family!r} (families: "
                        + ", ".join(repr(f) for f in families) + ")")
        seeds = e["seeds"]
        if (not isinstance(seeds, list) or not seeds
                or not all(isinstance(x, int) and not isinstance(x, bool) for x in seeds)):
            raise _fail(where, f"{key}.seeds", "expected a non-empty list of seeds (integers)")
        out.append(Sensitivity(name, family, tuple(sorted(set(seeds)))))
    return tuple(out)


def find_preregistration(roots: Sequence[str | Path]) -> Preregistration | None:
    """The pre-registration of the report's run roots: ``<root>/preregistration.json``.

    Args:
        roots: the folders the report searches for runs (as given on the command line).

    Returns:
        The one pre-registration found (several roots may hold the same file), or ``None``.

    Raises:
        PreregError: a file is bad (:meth:`Preregistration.load`), or the roots hold more
            than one pre-registration.
    """
    found: dict[Path, Path] = {}
    for root in roots:
        p = Path(root) / FILENAME
        if p.exists():
            found.setdefault(p.resolve(), p)
    if len(found) > 1:
        raise PreregError("more than one pre-registration among the runs' folders: "
                          + ", ".join(str(p) for p in found.values())
                          + " (report one study at a time)")
    return Preregistration.load(next(iter(found.values()))) if found else None


# -- the tests -------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Result:
    """One registered comparison, tested.

    Attributes:
        comparison: what was registered.
        scale: the scale compared (``None`` when none could be chosen).
        test: the paired test (:func:`~roska.report.tables.paired_test`) of the endpoint.
        p_holm: its Holm-adjusted p-value within its family (NaN when missing).
        verdict: the verdict (:func:`verdict`).
        runs: the runs the test rests on (both runs of every seed pair), by seed.
    """

    comparison: Comparison
    scale: str | None
    test: Paired
    p_holm: float
    verdict: str
    runs: tuple[Run, ...]


def verdict(test: Paired, p_holm: float, alpha: float, a: str, b: str,
            missing: str = "") -> str:
    """The registered verdict on ``a − b`` (the rule of this module's docstring).

    Args:
        test: the paired test.
        p_holm: its Holm-adjusted p-value within its family.
        alpha: the family-wise error rate.
        a: A's name.
        b: B's name.
        missing: what is missing, said when there are fewer than :data:`MIN_PAIRS` pairs.

    Returns:
        ``"missing: ..."`` for fewer than :data:`MIN_PAIRS` pairs; ``"<a> better than <b>"``
        where ``p_holm < alpha`` and the mean difference > 0; ``"<a> worse than <b>"`` where
        ``p_holm < alpha`` and it is < 0; else ``"no difference resolved"``.
    """
    if test.n < MIN_PAIRS or not finite(p_holm):
        return f"missing: {missing or f'fewer than {MIN_PAIRS} seed pairs'}"
    if p_holm < alpha and test.mean > 0:
        return f"{a} better than {b}"
    if p_holm < alpha and test.mean < 0:
        return f"{a} worse than {b}"
    return "no difference resolved"


def _seeds(runs: Sequence[Run], score: Score) -> list[int]:
    return sorted({r.seed for r in runs if finite(score(r))})


def _scale(c: Comparison, runs: Sequence[Run]) -> tuple[str | None, str]:
    """The scale ``c`` compares at, or ``None`` and why none is."""
    if c.scale is not None:
        return c.scale, ""
    found = sorted({r.scale for r in runs if r.task == c.task and r.method in (c.a, c.b)})
    if len(found) == 1:
        return found[0], ""
    if not found:
        return None, f"no {c.a} or {c.b} runs on {c.task}"
    return None, (f"{c.task} runs of {c.a} and {c.b} at scales {', '.join(found)}; the "
                  "comparison names none")


def _missing(c: Comparison, scale: str, a: Sequence[Run], b: Sequence[Run], endpoint: str,
             score: Score, n: int) -> str:
    """What a comparison with fewer than :data:`MIN_PAIRS` pairs lacks, in words."""
    at = f"{c.task} (scale={scale})"
    absent = [m for m, g in ((c.a, a), (c.b, b)) if not g]
    if absent:
        return f"no {' or '.join(absent)} runs on {at}"
    sa, sb = _seeds(a, score), _seeds(b, score)
    seeds = "; ".join(f"{m}: " + (("seed" if len(s) == 1 else "seeds") + " "
                                   + ", ".join(map(str, s)) if s else "none")
                      for m, s in ((c.a, sa), (c.b, sb)))
    return (f"{n} seed pair{'' if n == 1 else 's'} on {at} with a finite {endpoint}, "
            f"{MIN_PAIRS} needed (seeds with one: {seeds})")


def family_results(prereg: Preregistration, family: Family, runs: Sequence[Run],
                   groups: Groups) -> list[Result]:
    """Test a family's comparisons and Holm-adjust them within the family.

    Args:
        prereg: the pre-registration (endpoint, alpha).
        family: the family.
        runs: every run of the report.
        groups: ``runs`` by ``(task, method, scale)``.

    Returns:
        A :class:`Result` per registered comparison, in the registered order. Holm's ``m`` is
        the number registered: a missing comparison takes p = 1 in the adjustment.
    """
    score = prereg.score
    rows: list[tuple[Comparison, str | None, Paired, str, tuple[Run, ...]]] = []
    for c in family.comparisons:
        scale, why = _scale(c, runs)
        a = by_seed(groups.get((c.task, c.a, scale), [])) if scale is not None else []
        b = by_seed(groups.get((c.task, c.b, scale), [])) if scale is not None else []
        test = paired_test(a, b, score)
        if test.n < MIN_PAIRS and scale is not None:
            why = _missing(c, scale, a, b, prereg.endpoint, score, test.n)
        paired = set(_seeds(a, score)) & set(_seeds(b, score))
        used = tuple(by_seed(r for r in [*a, *b] if r.seed in paired))
        rows.append((c, scale, test, why, used))
    ps = [t.p if t.n >= MIN_PAIRS and finite(t.p) else 1.0 for _, _, t, _, _ in rows]
    adjusted = holm(ps)
    results = []
    for (c, scale, test, why, used), p_holm in zip(rows, adjusted, strict=True):
        if test.n < MIN_PAIRS:
            p_holm = math.nan
        results.append(Result(c, scale, test, p_holm,
                              verdict(test, p_holm, prereg.alpha, c.a, c.b, why), used))
    return results


# -- provenance ------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Provenance:
    """Whether the runs of the registered comparisons were started after the registration.

    Attributes:
        checked: ``""`` when checked; else why not (``"not checked: ..."``).
        descend: labels of the runs whose first commit descends from ``registered_at``.
        dirty: those of :attr:`descend` whose first commit had local changes (``+dirty``).
        not_descend: labels of the runs whose first commit does not descend from it.
        unknown: ``(label, why)`` of the runs whose first commit is not known or not found.
    """

    checked: str
    descend: tuple[str, ...] = ()
    dirty: tuple[str, ...] = ()
    not_descend: tuple[str, ...] = ()
    unknown: tuple[tuple[str, str], ...] = ()


def _git(repo: Path, *args: str) -> int | None:
    """``git -C repo ARGS``'s exit status; ``None`` when git cannot be run."""
    try:
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True,
                              timeout=30, check=False).returncode
    except (OSError, subprocess.SubprocessError):
        return None


def provenance(prereg: Preregistration, runs: Sequence[Run]) -> Provenance:
    """Check each run's first commit (``Summary.commits[0]``) against ``registered_at``.

    ``git merge-base --is-ancestor REGISTERED FIRST`` in the repository that holds the
    pre-registration file, ``FIRST`` with its ``+dirty`` suffix stripped (exit 0: descends,
    1: does not). A run is *unknown* with no commits recorded, an empty first commit, or one
    not in the repository. Nothing here fails: where git cannot answer at all, the whole
    check is ``not checked`` with the reason.

    Args:
        prereg: the pre-registration.
        runs: the runs to check (each once).

    Returns:
        The counts, as labels.
    """
    if not prereg.registered_at:
        return Provenance("not checked: `registered_at` is empty (the pre-registration's "
                          "commit is not recorded yet)")
    repo = prereg.path.resolve().parent
    top = _git(repo, "rev-parse", "--show-toplevel")
    if top is None:
        return Provenance("not checked: git is not available")
    if top != 0:
        return Provenance(f"not checked: the folder of `{prereg.path.name}` is not in a git "
                          "repository")
    reg = prereg.registered_at
    if _git(repo, "rev-parse", "--verify", "--quiet", f"{reg}^{{commit}}") != 0:
        return Provenance(f"not checked: `registered_at` {reg} is not a commit of the "
                          "repository holding the pre-registration (a shallow clone?)")
    answers: dict[str, int | None] = {}
    descend: list[str] = []
    dirty: list[str] = []
    not_descend: list[str] = []
    unknown: list[tuple[str, str]] = []
    for r in sorted(runs, key=lambda r: (r.task, r.method, r.scale, r.seed, r.label)):
        commits = r.summary.commits
        if not commits:
            unknown.append((r.label, "no commits recorded"))
            continue
        first = commits[0]
        commit = first.removesuffix(DIRTY)
        if not commit:
            unknown.append((r.label, "its first commit is unknown"))
            continue
        if not _COMMIT.fullmatch(commit):
            unknown.append((r.label, f"{first!r} is not a commit hash"))
            continue
        if commit not in answers:
            answers[commit] = _git(repo, "merge-base", "--is-ancestor", reg, commit)
        rc = answers[commit]
        if rc == 0:
            descend.append(r.label)
            if first.endswith(DIRTY):
                dirty.append(r.label)
        elif rc == 1:
            not_descend.append(r.label)
        else:
            unknown.append((r.label, f"commit {commit[:12]} is not in the repository"))
    return Provenance("", tuple(descend), tuple(dirty), tuple(not_descend), tuple(unknown))


def _provenance_lines(prereg: Preregistration, runs: Sequence[Run]) -> list[str]:
    reg = prereg.registered_at
    check = provenance(prereg, runs)
    head = (f"{len(runs)} runs enter these comparisons (both runs of every seed pair); "
            "each is checked by the commit its first process ran (`summary.json`'s `commits`)")
    if check.checked:
        return [f"{head}: {check.checked}.", ""]
    lines = [
        f"{head} against `registered_at` {reg}: "
        f"**{len(check.descend)}** descend from it"
        + (f" ({len(check.dirty)} of them with local changes, `+dirty`)" if check.dirty else "")
        + f", **{len(check.not_descend)}** do not, **{len(check.unknown)}** unknown.",
        "",
    ]
    if check.not_descend:
        lines += ["- do not descend (started before the registration, or on another branch): "
                  + ", ".join(check.not_descend)]
    if check.dirty:
        lines += ["- with local changes (`+dirty`): " + ", ".join(check.dirty)]
    if check.unknown:
        lines += ["- unknown: " + "; ".join(f"{label} ({why})" for label, why in check.unknown)]
    return lines + ([""] if len(lines) > 2 else [])


# -- the section -----------------------------------------------------------------------------
def _link(path: Path, base: Path) -> str:
    rel = Path(os.path.relpath(os.path.abspath(path), os.path.abspath(base))).as_posix()
    return f"[`{rel}`]({rel})"


def rule_text(alpha: float) -> str:
    """The verdict rule, as the section states it.

    Args:
        alpha: the registered family-wise error rate.

    Returns:
        The sentence.
    """
    return (
        "p is the two-sided paired t-test of the seed-paired differences (A − B, only seeds "
        "both ran with a finite endpoint); **p (Holm)** is Holm's step-down over the family's "
        "registered comparisons only (a missing comparison counts in the family with p = 1). "
        f"Verdict rule, fixed in code (`roska.report.prereg.verdict`): **A better than B** "
        f"where p (Holm) < {alpha:g} and the mean difference > 0; **A worse than B** where "
        f"p (Holm) < {alpha:g} and the mean difference < 0; **no difference resolved** "
        f"otherwise; **missing** (with what is missing) where fewer than {MIN_PAIRS} seed "
        "pairs exist."
    )


def prereg_section(prereg: Preregistration, runs: Sequence[Run], groups: Groups,
                   links_from: Path, level: str = "###") -> list[str]:
    """The section "Pre-registered comparisons", then the line :data:`EXPLORATORY`.

    A pure function of the records, the pre-registration and the git history (for the
    provenance), so that ``--check`` can compare it.

    Args:
        prereg: the pre-registration.
        runs: every run of the report (labelled).
        groups: ``runs`` by ``(task, method, scale)``.
        links_from: the folder of the markdown file the section goes into (links to the
            pre-registration are relative to it).
        level: the markdown heading of the section (its families take one ``#`` more).

    Returns:
        The lines: the pre-registration named (path, commit, endpoint, alpha, families), the
        rule, per family a table (task, scale, A − B, n pairs, mean ± 95% CI, p, p (Holm),
        verdict), the provenance of the runs compared, then :data:`EXPLORATORY` and a blank.
    """
    sub = level + "#"
    human = prereg.path.parent / HUMAN_FILENAME
    named = _link(prereg.path, links_from)
    if human.is_file():
        named += f" (in words: {_link(human, links_from)})"
    fams = ", ".join(f"{f.name} ({len(f.comparisons)} comparison"
                     f"{'' if len(f.comparisons) == 1 else 's'})" for f in prereg.families)
    reg = (f"registered at commit `{prereg.registered_at}`" if prereg.registered_at
           else "its commit not recorded yet (`registered_at` is empty)")
    lines = [
        f"{level} Pre-registered comparisons",
        "",
        f"Pre-registration: {named}, {reg}. Endpoint: `{prereg.endpoint}`; "
        f"alpha = {prereg.alpha:g} per family; families: {fams}.",
        "",
        rule_text(prereg.alpha),
        "",
    ]
    covered: dict[Path, Run] = {}
    for family in prereg.families:
        rows = []
        for res in family_results(prereg, family, runs, groups):
            c = res.comparison
            rows.append([c.task, res.scale or DASH, f"{c.a} − {c.b}", res.test.n,
                         fmt_diff(*res.test.ci, show_n=False), fmt_p(res.test.p),
                         fmt_p(res.p_holm), res.verdict])
            for r in res.runs:
                covered.setdefault(r.path, r)
        lines += [f"{sub} {family.name}", ""]
        lines += md_table(["task", "scale", "comparison (A − B)", "n pairs",
                           f"mean difference ± 95% CI ({prereg.endpoint})", "p", "p (Holm)",
                           "verdict"], rows)
        lines.append("")
    for sens in prereg.sensitivity:
        lines += sensitivity_lines(prereg, sens, runs, groups, sub)
    lines += [f"{sub} Provenance", ""]
    lines += _provenance_lines(prereg, list(covered.values()))
    return lines + [EXPLORATORY, ""]



def sensitivity_lines(prereg: Preregistration, sens: Sensitivity, runs: Sequence[Run],
                      groups: Groups, level: str = "####") -> list[str]:
    """The table of one pre-specified re-analysis: its family's comparisons, seeds kept only.

    Args:
        prereg: the pre-registration (endpoint).
        sens: the re-analysis.
        runs: every run of the report.
        groups: ``runs`` by ``(task, method, scale)``.
        level: the markdown heading of its title.

    Returns:
        The lines: the title, what it is, and a row per comparison (n pairs, mean difference
        ± 95 % CI, unadjusted p); no verdicts.
    """
    family = next(f for f in prereg.families if f.name == sens.family)
    keep = set(sens.seeds)
    rows = []
    for c in family.comparisons:
        scale, _ = _scale(c, runs)
        a = [r for r in groups.get((c.task, c.a, scale), []) if r.seed in keep] if scale else []
        b = [r for r in groups.get((c.task, c.b, scale), []) if r.seed in keep] if scale else []
        test = paired_test(by_seed(a), by_seed(b), prereg.score)
        rows.append([c.task, scale or DASH, f"{c.a} − {c.b}", test.n,
                     fmt_diff(*test.ci, show_n=False), fmt_p(test.p)])
    seeds = ", ".join(str(x) for x in sens.seeds)
    return [
        f"{level} Sensitivity: {sens.name}", "",
        f"Family {sens.family}'s comparisons on seeds {seeds} only (pre-specified); the "
        "p-values are not adjusted and carry no verdict: the verdicts are the family's above.",
        "",
        *md_table(["task", "scale", "comparison (A − B)", "n pairs",
                   f"mean difference ± 95% CI ({prereg.endpoint})", "p"], rows),
        "",
    ]
