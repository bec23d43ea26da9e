"""Which term library a task gets: a family of the library's, or the generic one.

The layers: :mod:`~roska.llm.offline.library` holds the families' tables,
:mod:`~roska.llm.offline.generic` builds a library from any field table on top of it, and this
module, above both, chooses between them; neither of those imports it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from roska.llm.offline.generic import GENERIC, generic_family
from roska.llm.offline.library import FAMILIES, Family, OfflineDesignError


def family_for(spec: Mapping[str, Any]) -> Family:
    """The family whose task-aligned terms ``spec`` supports.

    Args:
        spec (Mapping[str, FieldSpec]): the task's reward-input spec.

    Returns:
        Family: the first matching family of :data:`~roska.llm.offline.library.FAMILIES`; for
        a task none fits (your own task's field names), the generic library built from its
        field table (:func:`~roska.llm.offline.generic.generic_family`).

    Raises:
        OfflineDesignError: when not one field is usable (no batched float tensor ``[N]`` or
            ``[N, k]``).
    """
    for fam in FAMILIES:
        if any(t.primary for t in fam.available(spec)):
            return fam
    generic = generic_family(spec)
    if generic is not None:
        return generic
    raise OfflineDesignError(
        "the offline designer has no reward-term library for a task with reward inputs "
        f"{sorted(spec)} (the generic library needs a batched float tensor field of shape "
        "[N] or [N, k]); known families: "
        + "; ".join(
            f"{f.name} (needs {' + '.join(t.inputs)})"
            for f in FAMILIES
            for t in f.terms
            if t.primary
        )
    )


def family_named(name: str, spec: Mapping[str, Any] | None = None) -> Family:
    """The family called ``name``.

    Args:
        name (str): family name.
        spec (Mapping[str, FieldSpec] | None): the task's reward-input spec: the generic
            family (:data:`~roska.llm.offline.generic.GENERIC`) is built from it.

    Returns:
        Family: the family.

    Raises:
        KeyError: for an unknown name (or ``"generic"`` without a spec that has one).
    """
    if name == GENERIC and spec is not None:
        fam = generic_family(spec)
        if fam is not None:
            return fam
    for f in FAMILIES:
        if f.name == name:
            return f
    raise KeyError(f"unknown design family {name!r}")
