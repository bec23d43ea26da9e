"""Designs drawn from a family's term library (first designs, rewrites, added terms)."""

from __future__ import annotations

import math

import numpy as np

from roska.llm.offline.design import Design, TermChoice, round_opt, round_sig
from roska.llm.offline.library import Family, TermDef, TransformSpec
from roska.llm.offline.transforms import PENALTY_SENSES

#: P(k terms besides the task-aligned one), k = 0, 1, ..., in a design drawn from the library
#: (GPT-4o's first rewards have 1 to 5 components, most often 3 or 4)
EXTRA_TERMS: tuple[float, ...] = (0.1, 0.2, 0.3, 0.25, 0.15)
#: log-range of the jitter of a drawn constant around the library's default
JITTER = 0.9
#: weight factor of the task-aligned term in a rewrite (penalties get its inverse)
REWRITE_EMPHASIS = 2.0


def pick(rng: np.random.Generator, n: int, weights: list[float] | None = None) -> int:
    """An index in ``range(n)``, uniform or proportional to ``weights``.

    Args:
        rng (np.random.Generator): the generator.
        n (int): how many to choose from (>= 1).
        weights (list[float] | None): non-negative weights.

    Returns:
        int: the index.
    """
    if weights is None:
        return int(rng.integers(n))
    p = np.asarray(weights, dtype=float)
    return int(rng.choice(n, p=p / p.sum()))


def draw_term(
    term: TermDef, spec: TransformSpec, rng: np.random.Generator, scale: float = 1.0
) -> TermChoice:
    """A choice of ``term`` with constants jittered around the library's defaults.

    Args:
        term (TermDef): the term.
        spec (TransformSpec): one of its transforms.
        rng (np.random.Generator): the generator.
        scale (float): factor on the drawn weight.

    Returns:
        TermChoice: the choice (constants rounded as written in the code).
    """
    lo, hi = spec.weight_range
    w = min(max(spec.weight * math.exp(rng.uniform(-JITTER, JITTER)), lo), hi) * scale
    temp = None
    if spec.temperature is not None:
        tlo, thi = spec.temperature_range or (spec.temperature, spec.temperature)
        temp = min(max(spec.temperature * math.exp(rng.uniform(-JITTER, JITTER)), tlo), thi)
    return TermChoice(term.name, spec.name, round_sig(w), round_opt(temp))


def draw_choice(term: TermDef, rng: np.random.Generator, scale: float = 1.0) -> TermChoice:
    """:func:`draw_term` with a transform drawn uniformly among the term's.

    Args:
        term (TermDef): the term.
        rng (np.random.Generator): the generator.
        scale (float): factor on the drawn weight.

    Returns:
        TermChoice: the choice.
    """
    return draw_term(term, term.transforms[pick(rng, len(term.transforms))], rng, scale)


def ordered(avail: list[TermDef], terms: list[TermChoice]) -> list[TermChoice]:
    """``terms`` in library order.

    Args:
        avail (list[TermDef]): the available terms, in library order.
        terms (list[TermChoice]): the choices.

    Returns:
        list[TermChoice]: sorted choices.
    """
    order = {t.name: i for i, t in enumerate(avail)}
    return sorted(terms, key=lambda c: order.get(c.name, len(order)))


def addable(
    fam: Family, avail: list[TermDef], terms: list[TermChoice], exclude: set[str]
) -> list[TermDef]:
    """The terms that may join ``terms``: absent, not excluded, no group already present.

    Args:
        fam (Family): the family.
        avail (list[TermDef]): the available terms.
        terms (list[TermChoice]): the design's terms.
        exclude (set[str]): names that may not join.

    Returns:
        list[TermDef]: candidates, in library order.
    """
    present = {c.name for c in terms}
    groups = {fam.term(n).group for n in present} - {None}
    return [
        t
        for t in avail
        if t.name not in present
        and t.name not in exclude
        and (t.group is None or t.group not in groups)
    ]


def random_design(
    fam: Family,
    avail: list[TermDef],
    task: str,
    rng: np.random.Generator,
    emphasis: float = 1.0,
    primary: tuple[str, str] | None = None,
) -> Design:
    """A design drawn from the library: a task-aligned term and 0-4 others.

    The others are drawn without replacement, in proportion to their ``p_include``, each with a
    uniformly drawn transform; every constant is jittered around its default.

    Args:
        fam (Family): the family.
        avail (list[TermDef]): its terms available for the task.
        task (str): task name.
        rng (np.random.Generator): the generator.
        emphasis (float): factor on the task-aligned weight; penalties get ``1 / emphasis``.
        primary (tuple[str, str] | None): ``(term, transform)`` of the task-aligned term
            (default: drawn).

    Returns:
        Design: the design (round 0, sample 0, origin ``fresh``: the caller sets them).
    """
    if primary is None:
        primaries = [t for t in avail if t.primary]
        p = primaries[pick(rng, len(primaries))]
        terms = [draw_choice(p, rng, emphasis)]
    else:
        p = fam.term(primary[0])
        terms = [draw_term(p, p.transform(primary[1]), rng, emphasis)]
    for _ in range(pick(rng, len(EXTRA_TERMS), list(EXTRA_TERMS))):
        cands = addable(fam, avail, terms, set())
        if not cands:
            break
        t = cands[pick(rng, len(cands), [c.p_include for c in cands])]
        terms.append(draw_choice(t, rng, 1.0 / emphasis if t.sense in PENALTY_SENSES else 1.0))
    return Design(fam.name, task, ordered(avail, terms))
