"""The generic term library: built from any task's field table, for tasks no family knows.

A task of your own has field names no family of :data:`~roska.llm.offline.library.FAMILIES`
expects; its library is made from its reward-input spec by these rules, applied to the batched
floating-point tensor fields of per-copy shape ``()`` or ``(k,)`` (``[N]`` or ``[N, k]``):

* **distance to a target** (task-aligned): a field named ``*target*`` or ``*goal*`` and a
  position-like field of the same width (named ``*pos*``/``*loc*``/``*point*``/``*tip*``; else
  any other field of that width that is not a velocity or an action): their distance;
* **velocity towards the target** (task-aligned): a velocity-like field of that width: its
  component along the direction from the position to the target;
* **progress** (task-aligned): a scalar ``X`` with a ``prev_X``: ``X - prev_X``;
* **a distance or error field** (task-aligned): ``*dist*``/``*error*``: its norm;
* **posture**: ``*up*`` (a 3-vector's z, or a scalar projection) as an alignment, ``*height*``
  as a gain;
* **speed** costs for velocity-like fields (``*vel*``, ``*speed*``), an **action cost** for
  ``*action*`` fields, and an **alive** bonus.

Without a task-aligned term, the posture terms are taken as task-aligned; failing those, every
field no rule claimed gets a ``level`` (its mean, more is better) and a ``magnitude`` (its mean
square, less is better) term, all task-aligned: the task score's feedback then tells which
direction trains. Only a spec without one usable field has no library.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from roska.llm.offline.library import Family, TermDef, TransformSpec

#: the generic family's name, as written in a design's ``# roska-design:`` line
GENERIC = "generic"

T = TransformSpec

DISTANCE = (
    T("exp", 1.0, (0.3, 3.0), 0.3, (0.05, 1.0)),
    T("linear", 1.0, (0.2, 5.0)),
    T("inverse", 0.1, (0.05, 0.5), 0.1, (0.02, 0.5)),
)
GAIN = (T("linear", 0.5, (0.1, 2.0)), T("tanh", 1.0, (0.5, 2.0), 1.0, (0.3, 3.0)))
ALIGNMENT = (T("linear", 0.2, (0.05, 0.5)), T("exp", 0.2, (0.05, 0.5), 0.2, (0.05, 0.5)))
SPEED = (T("linear", 0.05, (0.01, 0.3)), T("exp", 0.2, (0.05, 0.5), 1.0, (0.3, 3.0)))
ACTION = (T("linear", 0.02, (0.002, 0.1)), T("exp", 0.2, (0.05, 0.5), 0.5, (0.2, 2.0)))
MAGNITUDE = (T("linear", 0.1, (0.02, 0.5)), T("exp", 0.5, (0.1, 1.0), 1.0, (0.3, 3.0)))


def _has(name: str, *parts: str) -> bool:
    low = name.lower()
    return any(p in low for p in parts)


def _tokens(name: str) -> set[str]:
    return set(name.lower().split("_"))


def is_target(n: str) -> bool:
    return _has(n, "target", "goal")


def is_velocity(n: str) -> bool:
    return _has(n, "vel", "speed")


def is_action(n: str) -> bool:
    return _has(n, "action") or n.lower() in ("ctrl", "control", "controls")


def is_prev(n: str) -> bool:
    return bool(_tokens(n) & {"prev", "last", "old"})


def is_position(n: str) -> bool:
    return _has(n, "pos", "loc", "point", "tip") or bool(_tokens(n) & {"xy", "xyz"})


def usable_fields(spec: Mapping[str, Any]) -> dict[str, tuple[int, ...]]:
    """``{name: per-copy shape}`` of the fields the generic rules may read, in spec order."""
    out = {}
    for name, f in spec.items():
        shape = tuple(getattr(f, "shape", ()))
        dtype = getattr(f, "dtype", None)
        floating = dtype is None or bool(getattr(dtype, "is_floating_point", True))
        if (
            getattr(f, "kind", "tensor") == "tensor"
            and getattr(f, "batched", True)
            and floating
            and len(shape) <= 1
            and (shape == () or shape[0] >= 1)
            and name.isidentifier()
        ):
            out[name] = shape
    return out


def generic_family(spec: Mapping[str, Any]) -> Family | None:
    """The generic library of ``spec`` (``None`` when no field is usable).

    Deterministic in ``spec``: the same spec always gives the same terms in the same order.
    """
    fields = usable_fields(spec)
    if not fields:
        return None
    dtypes = {n: getattr(spec[n], "dtype", None) for n in fields}

    def ref(n: str) -> str:  # a float32 view of a field
        d = dtypes[n]
        return n if d is None or str(d) == "torch.float32" else f"{n}.float()"

    def norm(expr: str, shape: tuple[int, ...]) -> str:
        return f"torch.abs({expr})" if shape == () else f"torch.norm({expr}, p=2, dim=-1)"

    used_names = set(spec)
    claimed: set[str] = set()
    task: list[TermDef] = []
    posture: list[TermDef] = []
    rest: list[TermDef] = []

    def term_name(base: str) -> str:
        name = base
        while name in used_names:
            name += "_term"
        used_names.add(name)
        return name

    def term(base: str, doc: str, inputs: tuple[str, ...], sense: str, transforms: Any,
             raw: list[str], p_include: float = 0.4) -> TermDef:
        name = term_name(base)
        lines = [line.replace("@RAW", f"{name}_raw").replace("@TMP", f"{name}_dir") for line in raw]
        return TermDef(name=name, doc=doc, inputs=inputs, sense=sense,
                       transforms=tuple(transforms), raw=tuple(lines), p_include=p_include)

    targets = [n for n in fields if is_target(n) and not is_velocity(n)]
    movers = [n for n in fields if not (is_target(n) or is_velocity(n) or is_action(n)
                                        or is_prev(n))]
    velocities = [n for n in fields if is_velocity(n) and not is_prev(n)]
    for t in targets:
        same = [p for p in movers if fields[p] == fields[t]]
        positions = [p for p in same if is_position(p)] or same
        for p in positions:
            claimed |= {p, t}
            shape = fields[t]
            task.append(term(
                f"{p}_to_{t}", f"distance from {p} to {t}", (p, t), "distance", DISTANCE,
                [f"@RAW = {norm(f'{ref(p)} - {ref(t)}', shape)}"],
            ))
            for v in velocities:
                if fields[v] != shape or shape == ():
                    continue
                claimed.add(v)
                task.append(term(
                    f"{v}_toward_{t}", f"{v} along the direction from {p} to {t}", (v, p, t),
                    "gain", GAIN,
                    [f"@TMP = {ref(t)} - {ref(p)}",
                     "@TMP = @TMP / torch.norm(@TMP, p=2, dim=-1, keepdim=True).clamp_min(1e-6)",
                     f"@RAW = ({ref(v)} * @TMP).sum(dim=-1)"],
                ))
    for n, shape in fields.items():
        for prefix in ("prev_", "last_"):
            prev = prefix + n
            if shape == () and prev in fields and not is_prev(n):
                claimed |= {n, prev}
                task.append(term(f"{n}_gain", f"change of {n} since the previous step", (n, prev),
                                 "gain", GAIN, [f"@RAW = {ref(n)} - {ref(prev)}"]))
                break
    for n, shape in fields.items():
        if n not in claimed and _has(n, "dist", "error") and not is_velocity(n):
            claimed.add(n)
            task.append(term(f"{n}_term", f"{n}, the smaller the better", (n,), "distance",
                             DISTANCE, [f"@RAW = {norm(ref(n), shape)}"]))
    for n, shape in fields.items():
        if n in claimed or is_velocity(n) or is_action(n):
            continue
        if "up" in _tokens(n) or _has(n, "upright"):
            if shape == (3,):
                raw, ok = f"@RAW = {ref(n)}[:, 2]", True
            else:
                raw, ok = f"@RAW = {ref(n)}", shape == ()
            if ok:
                claimed.add(n)
                posture.append(term(f"{n}_upright", f"{n}'s alignment with the world's up axis",
                                    (n,), "alignment", ALIGNMENT, [raw], p_include=0.6))
        elif _has(n, "height") and shape == ():
            claimed.add(n)
            posture.append(term(f"{n}_height", f"{n}, the higher the better", (n,), "gain",
                                GAIN, [f"@RAW = {ref(n)}"], p_include=0.4))
    for v in velocities:
        claimed.add(v)
        rest.append(term(f"{v}_speed", f"magnitude of {v}: no needless motion", (v,), "cost",
                         SPEED, [f"@RAW = {norm(ref(v), fields[v])}"], p_include=0.4))
    for a in (n for n in fields if is_action(n)):
        claimed.add(a)
        mean_sq = f"({ref(a)} * {ref(a)})" + ("" if fields[a] == () else ".mean(dim=-1)")
        rest.append(term("action_cost" if a == "actions" else f"{a}_cost",
                         f"mean squared {a}: smooth, economical control", (a,), "cost", ACTION,
                         [f"@RAW = {mean_sq}"], p_include=0.6))
    if not task:
        task, posture = posture, []
    if not task:
        for n, shape in fields.items():
            if n in claimed:
                continue
            mean = ref(n) if shape == () else f"{ref(n)}.mean(dim=-1)"
            mean_sq = f"({ref(n)} * {ref(n)})" + ("" if shape == () else ".mean(dim=-1)")
            task.append(term(f"{n}_level", f"mean of {n}, the higher the better", (n,), "gain",
                             GAIN, [f"@RAW = {mean}"]))
            task.append(term(f"{n}_magnitude", f"mean square of {n}, the smaller the better",
                             (n,), "cost", MAGNITUDE, [f"@RAW = {mean_sq}"]))
    if not task:  # only costs were found: the first of them leads
        task, rest = rest[:1], rest[1:]
    first = next(iter(fields))
    one = ref(first) if fields[first] == () else f"{ref(first)}[:, 0]"
    rest.append(term("alive", "a bonus for every step the episode goes on", (first,), "constant",
                     (T("linear", 0.5, (0.1, 1.0)),), [f"@RAW = torch.ones_like({one})"],
                     p_include=0.2))
    terms = [dataclasses.replace(t, group="task") for t in task] + posture + rest
    return Family(GENERIC, tuple(terms))
