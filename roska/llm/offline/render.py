"""A design as python source (``compute_reward``) and as a line of prose."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from roska.llm.offline.design import DESIGN_TAG, Design, TermChoice, round_sig
from roska.llm.offline.families import family_named
from roska.llm.offline.library import HELPER_DEPS, HELPERS, TermDef
from roska.llm.offline.transforms import TRANSFORMS


def _helpers_for(terms: Sequence[TermDef]) -> list[str]:
    out: list[str] = []

    def add(name: str) -> None:
        for dep in HELPER_DEPS.get(name, ()):
            add(dep)
        if name not in out:
            out.append(name)

    for t in terms:
        for h in t.helpers:
            add(h)
    return out


def render_code(design: Design, spec: Mapping[str, Any]) -> str:
    """The reward module of ``design``: imports, helpers, ``compute_reward``.

    ``compute_reward`` takes the design's inputs (in ``spec`` order) and returns ``(total,
    terms)``: float32 ``[N]`` tensors, ``total = sum(terms.values())``. Weights and parameters
    are named constants (``<term>_weight``, ``<term>_temperature`` or ``<term>_threshold``).

    Args:
        design (Design): the design.
        spec (Mapping[str, FieldSpec]): the task's reward-input spec (parameter order and types).

    Returns:
        str: python source; its first line is the ``# roska-design:`` comment.
    """
    fam = family_named(design.family, spec)
    defs = [fam.term(t.name) for t in design.terms]
    inputs = {name for d in defs for name in d.inputs}
    params = [n for n in spec if n in inputs]
    out = [f"{DESIGN_TAG} {design.to_json()}", "import torch", "from typing import Dict, Tuple", ""]
    for h in _helpers_for(defs):
        out += ["", HELPERS[h].rstrip("\n"), ""]
    out += ["", "def compute_reward("]
    out += [f"    {name}: {spec[name].annotation()}," for name in params]
    out.append(") -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:")
    for d, c in zip(defs, design.terms, strict=True):
        tr = TRANSFORMS[c.transform]
        weight, param = f"{d.name}_weight", f"{d.name}_{tr.parameter}"
        out.append(f"    # {d.name}: {d.doc}")
        out += [f"    {line}" for line in d.raw_lines(spec)]
        out.append(f"    {weight} = {round_sig(c.weight)!r}")
        if c.temperature is not None:
            out.append(f"    {param} = {round_sig(c.temperature)!r}")
        out.append(f"    {d.name} = {tr.code(d.sense, f'{d.name}_raw', weight, param)}")
        out.append("")
    first, *rest = [d.name for d in defs]
    out.append(f"    total = {first}")
    out += [f"    total = total + {name}" for name in rest]
    out.append("    terms: Dict[str, torch.Tensor] = {")
    out += [f'        "{d.name}": {d.name},' for d in defs]
    out.append("    }")
    out.append("    return total, terms")
    return "\n".join(out) + "\n"


def describe(term: TermDef, choice: TermChoice) -> str:
    """One bullet of prose: the term, its transform and constants, what it measures.

    Args:
        term (TermDef): the library's term.
        choice (TermChoice): the design's choice for it.

    Returns:
        str: a markdown bullet.
    """
    par = ""
    if choice.temperature is not None:
        par = f", {TRANSFORMS[choice.transform].parameter} {round_sig(choice.temperature):g}"
    return f"- `{term.name}` ({choice.transform}, weight {round_sig(choice.weight):g}{par}): {term.doc}"
