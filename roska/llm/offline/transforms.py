"""The transforms that turn a term's raw quantity into its reward contribution: one table.

Each :class:`Transform` carries everything the other modules ask of it (the code template per
term sense, the name of its second constant, how the flat-term rule repairs it), so no code
dispatches on a transform's name.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from types import MappingProxyType

#: senses of the terms whose raw quantity is a cost (less is better, >= 0)
PENALTY_SENSES = frozenset({"cost", "distance"})


@dataclasses.dataclass(frozen=True)
class Transform:
    """One way of turning ``<term>_raw`` (a float32 ``[N]`` tensor) into a reward.

    Attributes:
        name: the transform's name, as written in a design.
        parameter: suffix of its second named constant (``temperature``, ``threshold``), or
            ``None`` when the weight is its only constant.
        expr: code templates ``{sense: template}`` (``"*"``: any other sense) with the
            placeholders ``{w}`` (the weight), ``{x}`` (the raw quantity), ``{p}`` (the
            parameter); each evaluates to a float32 ``[N]`` tensor.
        flat_fix: the repair of the flat-term rule (a key of
            :data:`roska.llm.offline.rules.FLAT_FIXES`).
        ratio: for temperature transforms, the map from a term's level ``u`` in (0, 1) (its mean
            over its weight) to the ``x / temperature`` that produces it; the flat-term rule
            re-solves the temperature with it.
        loosen: for thresholds, the factor on the threshold that lets the bonus fire more often.
    """

    name: str
    parameter: str | None
    expr: Mapping[str, str]
    flat_fix: str
    ratio: Callable[[float], float] | None = None
    loosen: float | None = None

    def code(self, sense: str, raw: str, weight: str, parameter: str) -> str:
        """The contribution's expression for a term of ``sense``.

        Args:
            sense (str): the term's sense (``gain``, ``alignment``, ``distance``, ``cost``,
                ``constant``).
            raw (str): name of the raw ``[N]`` tensor.
            weight (str): name of the weight constant.
            parameter (str): name of the parameter constant (unused without one).

        Returns:
            str: a python expression of a float32 ``[N]`` tensor.
        """
        template = self.expr.get(sense, self.expr["*"])
        return template.format(w=weight, x=raw, p=parameter)


def _table(*rows: Transform) -> Mapping[str, Transform]:
    return MappingProxyType({t.name: t for t in rows})


#: every transform, by name
TRANSFORMS: Mapping[str, Transform] = _table(
    Transform(
        "linear",
        None,
        MappingProxyType({"*": "{w} * {x}", "cost": "-{w} * {x}", "distance": "-{w} * {x}"}),
        flat_fix="linear",
    ),
    Transform(
        "exp",
        "temperature",
        MappingProxyType(
            {"*": "{w} * torch.exp(-{x} / {p})", "alignment": "{w} * torch.exp(-(1.0 - {x}) / {p})"}
        ),
        flat_fix="retemper",
        ratio=lambda u: -math.log(u),  # w * exp(-x / T) = u * w
    ),
    Transform(
        "tanh",
        "temperature",
        MappingProxyType({"*": "{w} * torch.tanh({x} / {p})"}),
        flat_fix="retemper",
        ratio=math.atanh,  # w * tanh(x / T) = u * w
    ),
    Transform(
        "inverse",
        "temperature",
        MappingProxyType({"*": "{w} / ({x} + {p})"}),
        flat_fix="to_exp",
    ),
    Transform(
        "below",
        "threshold",
        MappingProxyType({"*": "{w} * ({x} < {p}).float()"}),
        flat_fix="threshold",
        loosen=2.0,
    ),
    Transform(
        "above",
        "threshold",
        MappingProxyType({"*": "{w} * ({x} > {p}).float()"}),
        flat_fix="threshold",
        loosen=0.5,
    ),
)


def transform(name: str) -> Transform:
    """The transform called ``name``.

    Args:
        name (str): its name.

    Returns:
        Transform: the table's row.

    Raises:
        KeyError: for an unknown name.
    """
    try:
        return TRANSFORMS[name]
    except KeyError:
        raise KeyError(f"unknown transform {name!r}; known: {', '.join(TRANSFORMS)}") from None
