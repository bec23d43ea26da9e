"""How far a revision moves from the best design: drift profiles and the revision draw.

``drift`` in [0, 1] picks a :class:`DriftProfile` by interpolating between the anchors of
:data:`ANCHORS`: 0 re-tunes one or two constants a little, :data:`DEFAULT_DRIFT` reproduces the
revisions of GPT-4o (calibrated on the 20 GPT-4o rewards published with the official ROSKA
release: Humanoid and AllegroHand, 5 iterations each of Eureka and ROSKA), 1 rewrites the reward
from the term library every time.

The calibrated profile: a revision of the designs of iterations 0-1 adds 0, 1 or 2 terms (with
P = 0.3, 0.45, 0.25: ROSKA's Humanoid added one, its AllegroHand two then one), a later one
mostly none (0.8, 0.17, 0.03); a term is dropped in 6% of revisions; 2-5 constants are
re-tuned, each by a factor in [0.5, 1/1.2] or [1.2, 2.5] (Humanoid 1->4 re-tuned 3-4 constants
a round: temperatures 0.2 -> 0.55, penalty factors 0.05 -> 0.3 and 3 -> 6 over three rounds;
AllegroHand's weights went x2-2.5 a round); 5% of revisions change a term's transform.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from roska.llm.offline.design import Design, round_sig
from roska.llm.offline.library import TermDef
from roska.llm.offline.rules import Revision
from roska.llm.offline.sampling import addable, draw_choice, ordered, pick, random_design
from roska.llm.offline.transforms import TRANSFORMS

#: requests of rounds up to this one revise the designs of iterations 0 and 1 ("early")
EARLY_ROUNDS = 2
#: the smallest factor that counts as re-tuning a constant
MIN_CHANGE = 1.2


@dataclasses.dataclass(frozen=True)
class DriftProfile:
    """The distribution of one revision.

    Attributes:
        add_early: P(0, 1, 2 terms added) in the revisions of iterations 0 and 1.
        add_late: the same, later.
        p_drop: probability of leaving out one (unlocked, not task-aligned) term.
        retune: range of the number of constants re-tuned (rounded; the rules' own edits count).
        factor: range ``(lo, hi)`` of a re-tuning factor (``lo <= 1 / MIN_CHANGE``,
            ``hi >= MIN_CHANGE``); interpolated in log space.
        p_switch: probability of changing one term's transform.
        p_rewrite: probability of writing a new design from the library instead.
    """

    add_early: tuple[float, float, float]
    add_late: tuple[float, float, float]
    p_drop: float
    retune: tuple[float, float]
    factor: tuple[float, float] = dataclasses.field(metadata={"log": True})
    p_switch: float
    p_rewrite: float

    def adds(self, round_index: int) -> tuple[float, float, float]:
        """P(0, 1, 2 terms added) for a request of round ``round_index``.

        Args:
            round_index (int): the request's round.

        Returns:
            tuple[float, float, float]: the probabilities.
        """
        return self.add_early if round_index <= EARLY_ROUNDS else self.add_late

    def retune_counts(self) -> tuple[int, int]:
        """Inclusive range of the number of re-tuned constants.

        Returns:
            tuple[int, int]: ``(lo, hi)``.
        """
        lo, hi = (int(round(x)) for x in self.retune)
        return lo, max(lo, hi)


def _lerp(a: float, b: float, t: float, log: bool) -> float:
    if log:
        return math.exp((1.0 - t) * math.log(a) + t * math.log(b))
    return (1.0 - t) * a + t * b


def interpolate(a: DriftProfile, b: DriftProfile, t: float) -> DriftProfile:
    """The profile a fraction ``t`` of the way from ``a`` to ``b``, field by field.

    Args:
        a (DriftProfile): at ``t = 0``.
        b (DriftProfile): at ``t = 1``.
        t (float): in [0, 1].

    Returns:
        DriftProfile: the mix (fields marked ``log`` are interpolated in log space).
    """
    values: dict[str, Any] = {}  # each field's value: a float or a tuple of them
    for f in dataclasses.fields(DriftProfile):
        x, y, log = getattr(a, f.name), getattr(b, f.name), bool(f.metadata.get("log"))
        if isinstance(x, tuple):
            values[f.name] = tuple(_lerp(u, v, t, log) for u, v in zip(x, y, strict=True))
        else:
            values[f.name] = _lerp(x, y, t, log)
    return DriftProfile(**values)


#: ``(drift, profile)``, by increasing drift
ANCHORS: tuple[tuple[float, DriftProfile], ...] = (
    (
        0.0,
        DriftProfile(
            add_early=(1.0, 0.0, 0.0),
            add_late=(1.0, 0.0, 0.0),
            p_drop=0.0,
            retune=(1, 2),
            factor=(0.67, 1.5),
            p_switch=0.0,
            p_rewrite=0.0,
        ),
    ),
    (
        0.3,
        DriftProfile(
            add_early=(0.3, 0.45, 0.25),
            add_late=(0.8, 0.17, 0.03),
            p_drop=0.06,
            retune=(2, 5),
            factor=(0.5, 2.5),
            p_switch=0.05,
            p_rewrite=0.0,
        ),
    ),
    (
        1.0,
        DriftProfile(
            add_early=(0.2, 0.4, 0.4),
            add_late=(0.2, 0.4, 0.4),
            p_drop=0.5,
            retune=(3, 8),
            factor=(0.2, 5.0),
            p_switch=0.5,
            p_rewrite=1.0,
        ),
    ),
)

#: named drift levels
DRIFT_LEVELS: Mapping[str, float] = MappingProxyType(
    {"conservative": 0.0, "gpt4o": 0.3, "rewrite": 1.0}
)
#: the calibrated default (GPT-4o's revisions)
DEFAULT_DRIFT = DRIFT_LEVELS["gpt4o"]


def resolve_drift(drift: float | str) -> float:
    """A drift value from a number in [0, 1] or a name of :data:`DRIFT_LEVELS`.

    Args:
        drift (float | str): the setting.

    Returns:
        float: the drift.

    Raises:
        ValueError: for an unknown name or a number outside [0, 1].
    """
    if isinstance(drift, str) and drift.strip().lower() in DRIFT_LEVELS:
        return DRIFT_LEVELS[drift.strip().lower()]
    try:
        value = float(drift)
    except (TypeError, ValueError):
        raise ValueError(
            f"llm.drift: {drift!r} is neither a number in [0, 1] nor one of "
            f"{', '.join(DRIFT_LEVELS)}"
        ) from None
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"llm.drift must be in [0, 1], got {drift!r}")
    return value


def profile_for(drift: float) -> DriftProfile:
    """The profile of ``drift`` (piecewise-linear between :data:`ANCHORS`).

    Args:
        drift (float): in [0, 1].

    Returns:
        DriftProfile: the profile.
    """
    for (x0, p0), (x1, p1) in zip(ANCHORS, ANCHORS[1:], strict=False):
        if drift <= x1:
            return interpolate(p0, p1, (drift - x0) / (x1 - x0))
    return ANCHORS[-1][1]


def draw_factor(rng: np.random.Generator, profile: DriftProfile, up: bool | None = None) -> float:
    """A re-tuning factor: log-uniform in ``[lo, 1 / MIN_CHANGE]`` or ``[MIN_CHANGE, hi]``.

    Args:
        rng (np.random.Generator): the generator.
        profile (DriftProfile): gives ``(lo, hi)``.
        up (bool | None): the direction (default: either, with equal odds).

    Returns:
        float: the factor.
    """
    up = bool(rng.random() < 0.5) if up is None else up
    lo, hi = profile.factor
    top = math.log(hi) if up else -math.log(lo)
    mag = rng.uniform(math.log(MIN_CHANGE), max(top, math.log(MIN_CHANGE)))
    return math.exp(mag if up else -mag)


def revise(
    rev: Revision,
    avail: list[TermDef],
    profile: DriftProfile,
    rng: np.random.Generator,
    round_index: int,
) -> tuple[Design, list[str]]:
    """One sample of a revision: the rules' design, moved as ``profile`` draws.

    In order: maybe a full rewrite (``p_rewrite``); maybe drop one term; maybe switch one
    term's transform; re-tune a drawn number of constants (minus the rules' own edits); add 0-2
    terms. Terms the rules locked are left alone and dropped ones do not come back. When the
    measurements asked for no change, the task-aligned weight is among the re-tuned, upwards.

    Args:
        rev (Revision): the rules' revision of the best design.
        avail (list[TermDef]): the terms available for the task.
        profile (DriftProfile): the drift profile.
        rng (np.random.Generator): the sample's generator.
        round_index (int): the request's round.

    Returns:
        tuple[Design, list[str]]: the design (origin ``refine`` or ``rewrite``) and notes.
    """
    fam, locked = rev.family, rev.locked
    if rng.random() < profile.p_rewrite:
        d = random_design(fam, avail, rev.best.task, rng)
        d.origin = "rewrite"
        return d, ["- I write a new reward from the term library rather than revise this one."]
    d, notes = rev.design.copy(), []
    d.origin = "refine"
    free = [c for c in d.terms if c.name not in locked]
    dropped: set[str] = set()
    if rng.random() < profile.p_drop and len(d.terms) >= 2:
        cands = [c for c in free if not fam.term(c.name).primary]
        if cands:
            c = cands[pick(rng, len(cands))]
            d.terms.remove(c)
            free.remove(c)
            dropped.add(c.name)
            notes.append(f"- I leave out `{c.name}`.")
    if rng.random() < profile.p_switch:
        cands = [c for c in free if len(fam.term(c.name).transforms) > 1]
        if cands:
            c = cands[pick(rng, len(cands))]
            td = fam.term(c.name)
            others = [t for t in td.transforms if t.name != c.transform]
            new = draw_choice(dataclasses.replace(td, transforms=tuple(others)), rng)
            c.transform, c.weight, c.temperature = new.transform, new.weight, new.temperature
            free.remove(c)
            notes.append(f"- `{c.name}` now uses a {c.transform} transform.")
    consts = [(c, a) for c in free for a in ("weight", "temperature") if getattr(c, a) is not None]
    lo, hi = profile.retune_counts()
    n = min(max(int(rng.integers(lo, hi + 1)) - rev.edits, 0), len(consts))
    order = [int(i) for i in rng.permutation(len(consts))]
    strengthen = rev.stats is not None and not locked
    if strengthen:  # the measurements ask for no change: push the task-aligned term
        task_w = [
            i for i, (c, a) in enumerate(consts) if a == "weight" and fam.term(c.name).primary
        ]
        order = task_w + [i for i in order if i not in task_w]
    changes = []
    for rank, i in enumerate(order[:n]):
        c, attr = consts[i]
        old = getattr(c, attr)
        up = True if strengthen and rank == 0 and fam.term(c.name).primary else None
        setattr(c, attr, round_sig(old * draw_factor(rng, profile, up)))
        label = "weight" if attr == "weight" else TRANSFORMS[c.transform].parameter
        changes.append(f"`{c.name}_{label}` {old:g} -> {getattr(c, attr):g}")
        if up:
            notes.append(
                f"- No rule asks for a change; I strengthen the task-aligned `{c.name}` "
                f"(weight -> {c.weight:g})."
            )
    if changes:
        notes.append("- I re-tune " + ", ".join(changes) + ".")
    adds = profile.adds(round_index)
    for _ in range(pick(rng, len(adds), list(adds))):
        joinable = addable(fam, avail, d.terms, locked | dropped)
        if not joinable:
            break
        t = joinable[pick(rng, len(joinable), [x.p_include for x in joinable])]
        d.terms.append(draw_choice(t, rng))
        notes.append(f"- I add `{t.name}` ({t.doc}).")
    d.terms = ordered(avail, d.terms)
    return d, notes
