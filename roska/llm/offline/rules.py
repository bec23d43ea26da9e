"""The paper's analysis rules, applied to the best design and the measurements of its policy.

Each rule is an object of :data:`RULES` (applied in that order) that reads a :class:`Revision`
(the best design being edited, its :class:`~roska.llm.feedback.FeedbackStats`, the notes so far)
and edits it:

1. :class:`NearZeroTaskScore`: every reported task-score value, max and min within
   :data:`ZERO_SCORE_TOL` of 0 -> the whole reward is rewritten.
2. :class:`FlatTerms`: a term with ``max - min <= FLAT_RTOL * max(|max|, |min|) + FLAT_ATOL`` is
   repaired as its transform's row says (:data:`FLAT_FIXES`): a temperature is re-solved so that
   the term's mean sits mid-range (factor clipped to [0.1, 10]; a mid-range flat term gets it
   halved), an ``inverse`` becomes an ``exp``, a threshold moves x2 or /2, a linear term is
   dropped (re-transformed when task-aligned). The constant alive bonus is exempt.
3. :class:`DominantTerm`: ``|mean| >= DOMINANCE_RATIO x`` the sum of the other terms' ``|mean|``
   -> its weight x ``clip(others / |mean|, 0.05, 0.5)``.
4. :class:`KeptTerms`: notes on the terms no rule touched.

A term a rule touched (or dropped) is *locked*: the revision draw leaves it as the rule left it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Protocol

from roska.llm.feedback import TASK_SCORE, FeedbackStats, SeriesStats
from roska.llm.offline.design import Design, TermChoice, round_opt, round_sig
from roska.llm.offline.library import Family, TermDef
from roska.llm.offline.transforms import TRANSFORMS

#: task score counts as "near zero" when every reported value is within this of 0
ZERO_SCORE_TOL = 0.05
#: a term is flat when max - min <= FLAT_RTOL * max(|max|, |min|) + FLAT_ATOL
FLAT_RTOL = 0.05
FLAT_ATOL = 1e-6
#: a term dominates when |mean| >= DOMINANCE_RATIO * sum of the other terms' |mean|
DOMINANCE_RATIO = 5.0
#: a dominant term's weight factor is clip(others / |mean|, DOMINANCE_MIN_FACTOR, 0.5)
DOMINANCE_MIN_FACTOR = 0.05


@dataclasses.dataclass
class Revision:
    """The working state of the rules on one best design.

    Attributes:
        family: the design's family.
        best: the best design, unchanged.
        design: its copy, as the rules edit it.
        stats: the measurements of the best policy (``None`` when none came with it).
        notes: the analysis so far, one markdown bullet each.
        locked: terms a rule touched or dropped.
        edits: how many constants the rules changed.
        rewrite: set by a rule that asks for a new reward instead of a revision.
    """

    family: Family
    best: Design
    design: Design
    stats: FeedbackStats | None
    notes: list[str] = dataclasses.field(default_factory=list)
    locked: set[str] = dataclasses.field(default_factory=set)
    edits: int = 0
    rewrite: bool = False

    @property
    def series(self) -> Mapping[str, SeriesStats]:
        """The measured series by name (none without measurements).

        Returns:
            Mapping[str, SeriesStats]: ``stats.series``, or an empty mapping.
        """
        return {} if self.stats is None else self.stats.series

    def touch(self, name: str, note: str, edits: int = 1) -> None:
        """Record that a rule changed term ``name``.

        Args:
            name (str): the term.
            note (str): the analysis bullet explaining it.
            edits (int): constants changed.
        """
        self.locked.add(name)
        self.edits += edits
        self.notes.append(note)


class Rule(Protocol):
    """An analysis rule: reads the feedback, edits the revision."""

    @property
    def name(self) -> str:
        """The rule's name."""
        ...

    def apply(self, rev: Revision) -> None:
        """Edit ``rev`` (its design, notes, locks, ``rewrite`` flag).

        Args:
            rev (Revision): the revision.
        """
        ...


def score_near_zero(score: SeriesStats) -> bool:
    """Rule 1's test: whether a task-score series stays within :data:`ZERO_SCORE_TOL` of zero.

    Args:
        score (SeriesStats): the task-score series.

    Returns:
        bool: ``True`` when every finite reported value (points, max, min) is near zero.
    """
    vals = [v for v in (*score.values, score.max, score.min) if math.isfinite(v)]
    return bool(vals) and all(abs(v) <= ZERO_SCORE_TOL for v in vals)


def is_flat(s: SeriesStats) -> bool:
    """Rule 2's test: whether a term's values are near identical throughout training.

    Args:
        s (SeriesStats): the term's series.

    Returns:
        bool: ``max - min <= FLAT_RTOL * max(|max|, |min|) + FLAT_ATOL``.
    """
    if not (math.isfinite(s.max) and math.isfinite(s.min)):
        return False
    return s.max - s.min <= FLAT_RTOL * max(abs(s.max), abs(s.min)) + FLAT_ATOL


@dataclasses.dataclass(frozen=True)
class NearZeroTaskScore:
    """Rule 1: a task score near zero throughout asks for a new reward."""

    name: str = "near_zero_task_score"

    def apply(self, rev: Revision) -> None:  # noqa: D102 - see Rule
        score = rev.series.get(TASK_SCORE)
        if score is None:
            return
        if score_near_zero(score):
            vals = [v for v in (*score.values, score.max, score.min) if math.isfinite(v)]
            top = max(abs(v) for v in vals)
            rev.notes.append(
                f"- task score: it stays near zero throughout (|value| <= {top:.3g}), so I "
                "rewrite the whole reward function and put the task-aligned term first."
            )
            rev.rewrite = True
            return
        rev.notes.append(
            f"- task score: mean {score.mean:.3g}, max {score.max:.3g}: the policy makes "
            "progress, so I keep the structure and fix the components."
        )


def _level(c: TermChoice, s: SeriesStats) -> float:
    """The term's mean as a fraction of its weight, in [0, 1]."""
    w = c.weight if c.weight else 1.0
    return min(max(abs(s.mean) / w, 0.0), 1.0) if math.isfinite(s.mean) else 0.0


def flat_temperature_factor(transform: str, level: float) -> float:
    """Temperature factor putting a flat exp/tanh term back mid-range (0.5 of its weight).

    Args:
        transform (str): a transform with a ``ratio`` (``exp``, ``tanh``).
        level (float): the term's mean over its weight.

    Returns:
        float: the factor, clipped to [0.1, 10]; 0.5 when the term already sits mid-range.
    """
    ratio = TRANSFORMS[transform].ratio
    if ratio is None:
        raise ValueError(f"transform {transform!r} has no temperature to re-solve")
    u = min(max(level, 1e-6), 1.0 - 1e-6)
    factor = min(max(ratio(u) / ratio(0.5), 0.1), 10.0)
    if 0.8 <= factor <= 1.25:  # already mid-range yet flat: sharpen it
        factor = 0.5
    return factor


def _parameter(c: TermChoice) -> float:
    """The temperature or threshold of a term whose transform has one (the repairs below but
    :func:`_fix_linear` are of such transforms)."""
    if c.temperature is None:
        raise ValueError(f"term {c.name!r}: its {c.transform} transform has no temperature")
    return c.temperature


def _retemper(td: TermDef, c: TermChoice, s: SeriesStats, d: Design) -> tuple[str, int]:
    old = _parameter(c)
    c.temperature = round_sig(old * flat_temperature_factor(c.transform, _level(c, s)))
    return f"I change its temperature {old:g} -> {c.temperature:g}.", 1


def _to_exp(td: TermDef, c: TermChoice, s: SeriesStats, d: Design) -> tuple[str, int]:
    old = _parameter(c)
    try:
        spec = td.transform("exp")
    except KeyError:
        c.temperature = round_sig(old * 0.5)
        return f"I halve its temperature to {c.temperature:g}.", 1
    u = _level(c, s)
    if u > 0:
        dist = max(1.0 / max(u, 1e-6) - old, 1e-3)
    elif spec.temperature is not None:
        dist = spec.temperature
    else:
        raise ValueError(f"term {td.name!r}: its exp transform has no default temperature")
    c.transform, c.weight = "exp", round_sig(spec.weight)
    c.temperature = round_sig(max(float(dist) / math.log(2.0), 1e-3))
    return (
        f"I rewrite it as weight * exp(-x / temperature) with temperature {c.temperature:g}.",
        2,
    )


def _move_threshold(td: TermDef, c: TermChoice, s: SeriesStats, d: Design) -> tuple[str, int]:
    old, loosen = _parameter(c), TRANSFORMS[c.transform].loosen
    if loosen is None:
        raise ValueError(f"transform {c.transform!r} has no threshold to move")
    # a bonus that (almost) never fires is loosened, one that always fires is tightened
    c.temperature = round_sig(old * (loosen if _level(c, s) < 0.5 else 1.0 / loosen))
    return f"I move its threshold {old:g} -> {c.temperature:g}.", 1


def _fix_linear(td: TermDef, c: TermChoice, s: SeriesStats, d: Design) -> tuple[str, int]:
    if td.primary:
        alt = next((t for t in td.transforms if t.temperature is not None), None)
        if alt is not None:
            c.transform, c.weight, c.temperature = (
                alt.name,
                round_sig(alt.weight),
                round_opt(alt.temperature),
            )
            return f"I rewrite it with a {alt.name} transform (temperature {c.temperature:g}).", 2
        c.weight = round_sig(c.weight * 2.0)
        return f"I double its scale to {c.weight:g}.", 1
    d.terms.remove(c)
    return "I drop it.", 0


#: the flat-term repairs, by :attr:`Transform.flat_fix`; each edits the choice (or drops it
#: from the design) and returns ``(note, constants changed)``
FLAT_FIXES: Mapping[str, Callable[[TermDef, TermChoice, SeriesStats, Design], tuple[str, int]]] = (
    MappingProxyType(
        {
            "retemper": _retemper,
            "to_exp": _to_exp,
            "threshold": _move_threshold,
            "linear": _fix_linear,
        }
    )
)


@dataclasses.dataclass(frozen=True)
class FlatTerms:
    """Rule 2: a term that hardly varies gives RL nothing to optimise; repair or drop it."""

    name: str = "flat_terms"

    def apply(self, rev: Revision) -> None:  # noqa: D102 - see Rule
        for c in list(rev.design.terms):
            td = rev.family.term(c.name)
            s = rev.series.get(c.name)
            if s is None or td.sense == "constant" or not is_flat(s):
                continue
            fix = FLAT_FIXES[TRANSFORMS[c.transform].flat_fix]
            tail, edits = fix(td, c, s, rev.design)
            rev.touch(
                c.name,
                f"- `{c.name}`: nearly constant (from {s.min:.3g} to {s.max:.3g}), RL cannot "
                f"optimise it; {tail}",
                edits,
            )


@dataclasses.dataclass(frozen=True)
class DominantTerm:
    """Rule 3: a term whose magnitude dwarfs the others' is rescaled."""

    name: str = "dominant_term"

    def apply(self, rev: Revision) -> None:  # noqa: D102 - see Rule
        series = rev.series
        means = {
            c.name: abs(series[c.name].mean)
            for c in rev.best.terms
            if c.name in series and math.isfinite(series[c.name].mean)
        }
        if len(means) < 2:
            return
        name = max(means, key=lambda k: means[k])
        others = sum(v for k, v in means.items() if k != name)
        c = rev.design.term(name)
        if c is None or means[name] <= 0 or means[name] < DOMINANCE_RATIO * others:
            return
        factor = min(max(others / means[name], DOMINANCE_MIN_FACTOR), 0.5)
        old = c.weight
        c.weight = round_sig(c.weight * factor)
        rev.touch(
            name,
            f"- `{name}`: its magnitude (mean {series[name].mean:.3g}) dwarfs the other "
            f"components (sum of |mean| {others:.3g}), so I rescale its weight "
            f"{old:g} -> {c.weight:g}.",
        )


@dataclasses.dataclass(frozen=True)
class KeptTerms:
    """Rule 4: say why the other measured terms stay as they are."""

    name: str = "kept_terms"

    def apply(self, rev: Revision) -> None:  # noqa: D102 - see Rule
        for c in rev.best.terms:
            s = rev.series.get(c.name)
            if c.name in rev.locked or s is None:
                continue
            if rev.family.term(c.name).sense == "constant":
                rev.notes.append(
                    f"- `{c.name}`: a constant bonus per step by construction (mean "
                    f"{s.mean:.3g}); its effect shows in the episode length."
                )
                continue
            rev.notes.append(
                f"- `{c.name}`: values from {s.min:.3g} to {s.max:.3g} (mean {s.mean:.3g}): "
                "it varies and is in scale with the others."
            )


#: the rules, in the order they apply
RULES: tuple[Rule, ...] = (NearZeroTaskScore(), FlatTerms(), DominantTerm(), KeptTerms())


def apply_rules(
    family: Family, best: Design, stats: FeedbackStats, rules: tuple[Rule, ...] = RULES
) -> Revision:
    """Apply ``rules`` in order to ``best`` (stopping at the first that asks for a rewrite).

    Args:
        family (Family): the design's family.
        best (Design): the best design (not modified).
        stats (FeedbackStats): the measurements of its policy.
        rules (tuple[Rule, ...]): the rules.

    Returns:
        Revision: the edited copy, notes, locks; ``rewrite`` set when a rule asked for one or
        nothing is left of the design.
    """
    rev = Revision(family, best, best.copy(), stats)
    for rule in rules:
        rule.apply(rev)
        if rev.rewrite:
            return rev
    if not rev.design.terms:
        rev.notes.append("- Nothing is left of the design: I rewrite it.")
        rev.rewrite = True
    return rev
