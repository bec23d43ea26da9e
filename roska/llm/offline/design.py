"""A design (the terms, transforms and constants of one reward) and its JSON comment line.

Every generated reward carries its design as one machine-readable comment line::

    # roska-design: {"v": 1, "family": ..., "task": ..., "round": r, "sample": k,
    #                "origin": "fresh"|"refine"|"rewrite", "terms": [{"name": ...,
    #                "transform": ..., "weight": w, "temperature": t or null}, ...]}

(on one line), so that given the best code text the designer recovers what it wrote
(:func:`parse_design`), and given a run's stored replies, what it already wrote in that run.
"""

from __future__ import annotations

import dataclasses
import json
import re
from typing import Any

DESIGN_TAG = "# roska-design:"
DESIGN_VERSION = 1

#: ``(name, transform, weight, temperature)`` of each term, sorted: what makes two designs the
#: same reward
Fingerprint = tuple[tuple[str, str, float, float | None], ...]


def round_sig(x: float) -> float:
    """Round to 4 significant digits (the value written in the code).

    Args:
        x (float): a constant.

    Returns:
        float: the rounded value.
    """
    return float(f"{float(x):.4g}")


def round_opt(x: float | None) -> float | None:
    """:func:`round_sig`, passing ``None`` through.

    Args:
        x (float | None): a constant or ``None``.

    Returns:
        float | None: the rounded value.
    """
    return None if x is None else round_sig(x)


@dataclasses.dataclass
class TermChoice:
    """One term of a design.

    Attributes:
        name: the term's name in the library.
        transform: its transform.
        weight: its weight (> 0; the transform gives the sign).
        temperature: temperature or threshold (``None`` for ``linear``).
    """

    name: str
    transform: str
    weight: float
    temperature: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON form.

        Returns:
            dict[str, Any]: the fields.
        """
        return dataclasses.asdict(self)


@dataclasses.dataclass
class Design:
    """A reward function, as the offline designer describes it.

    Attributes:
        family: the term library's family.
        task: task name.
        terms: the chosen terms, in library order.
        round: the design round.
        sample: index of the sample within its request.
        origin: ``fresh`` (drawn from the library), ``refine`` (a revision of the best design),
            ``rewrite`` (drawn anew after feedback); ``explore`` in designs of older runs.
    """

    family: str
    task: str
    terms: list[TermChoice]
    round: int = 0
    sample: int = 0
    origin: str = "fresh"

    def term(self, name: str) -> TermChoice | None:
        """The choice for term ``name``, if the design has it.

        Args:
            name (str): term name.

        Returns:
            TermChoice | None: the choice.
        """
        for t in self.terms:
            if t.name == name:
                return t
        return None

    @property
    def names(self) -> list[str]:
        """Term names."""
        return [t.name for t in self.terms]

    def fingerprint(self) -> Fingerprint:
        """The canonical identity of the reward: terms, transforms and rounded constants.

        Order, round, sample and origin do not matter: two designs with equal fingerprints
        write the same reward.

        Returns:
            Fingerprint: hashable, sorted by term name.
        """
        return tuple(
            sorted(
                (t.name, t.transform, round_sig(t.weight), round_opt(t.temperature))
                for t in self.terms
            )
        )

    def to_json(self) -> str:
        """The one-line JSON of the ``# roska-design:`` comment.

        Returns:
            str: compact JSON.
        """
        return json.dumps(
            {
                "v": DESIGN_VERSION,
                "family": self.family,
                "task": self.task,
                "round": self.round,
                "sample": self.sample,
                "origin": self.origin,
                "terms": [t.to_dict() for t in self.terms],
            },
            separators=(", ", ": "),
        )

    @classmethod
    def from_json(cls, text: str) -> Design:
        """Parse :meth:`to_json` output.

        Args:
            text (str): the JSON.

        Returns:
            Design: the design.

        Raises:
            ValueError: when the JSON is not a design.
        """
        d = json.loads(text)
        if not isinstance(d, dict) or d.get("v") != DESIGN_VERSION:
            raise ValueError("not a roska design")
        terms = [
            TermChoice(
                name=str(t["name"]),
                transform=str(t["transform"]),
                weight=float(t["weight"]),
                temperature=None if t.get("temperature") is None else float(t["temperature"]),
            )
            for t in d["terms"]
        ]
        return cls(
            family=str(d["family"]),
            task=str(d["task"]),
            terms=terms,
            round=int(d.get("round", 0)),
            sample=int(d.get("sample", 0)),
            origin=str(d.get("origin", "fresh")),
        )

    def copy(self) -> Design:
        """A deep copy.

        Returns:
            Design: the copy.
        """
        return dataclasses.replace(self, terms=[dataclasses.replace(t) for t in self.terms])


_DESIGN_RE = re.compile(r"^[ \t]*" + re.escape(DESIGN_TAG) + r"[ \t]*(\{.*\})[ \t]*$", re.M)


def parse_design(text: str | None) -> Design | None:
    """Recover the design from reward code or a whole reply (its ``# roska-design:`` line).

    Args:
        text (str | None): code or reply text.

    Returns:
        Design | None: the last valid design line's design, or ``None``.
    """
    for m in reversed(list(_DESIGN_RE.finditer(text or ""))):
        try:
            return Design.from_json(m.group(1))
        except (ValueError, KeyError, TypeError):
            continue
    return None
