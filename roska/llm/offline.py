"""The embedded offline reward designer (``llm=offline``): a real designer, no network.

It writes complete, TorchScript-compatible reward functions as *text*, from a library of reward
terms per task family, and answers feedback with the paper's analysis rules. Its replies are
markdown (prose + one fenced python block), exactly like an LLM's, and go through the same
extraction, checks and compilation.

**Term libraries.** A family (:data:`FAMILIES`) is a list of :class:`TermDef`; a term is
*available* for a task when every input it reads is a tensor field of the task's
``reward_state_spec`` (with the right per-copy shape), so tasks that share IsaacGymEnvs' names
share the library. A task's family is the first whose task-aligned (primary) terms are
available: ``locomotion`` (ant, humanoid), ``hand`` (shadow_hand, allegro_hand,
shadow_hand_upside_down), ``franka_cabinet``.

**Designs.** A :class:`Design` is a list of :class:`TermChoice` (term, transform, weight,
temperature). Every generated reward carries its design as one machine-readable comment line::

    # roska-design: {"v": 1, "family": ..., "task": ..., "round": r, "sample": k,
    #                "origin": "fresh"|"refine"|"explore"|"rewrite", "terms": [{"name": ...,
    #                "transform": ..., "weight": w, "temperature": t or null}, ...]}

(on one line), so that given the best code text the designer recovers what it wrote
(:func:`parse_design`). Weights and temperatures are named constants inside the function
(``<term>_weight``, ``<term>_temperature`` or ``<term>_threshold``); the term dict holds the
weighted contributions, ``total = sum(terms)``.

**Rules** (applied to the recovered best design and its :class:`~roska.llm.feedback.FeedbackStats`):

1. *Near-zero task score* (every reported task-score value, max and min within
   :data:`ZERO_SCORE_TOL` of 0) -> rewrite: fresh designs that emphasise the task-aligned term
   (weight x :data:`REWRITE_EMPHASIS`, penalties halved), sample 0 switching to another
   task-term/transform combination than the best design's.
2. *Flat term* (``max - min <= FLAT_RTOL * max(|max|, |min|) + FLAT_ATOL``): with a temperature,
   the temperature is re-solved so that the term's mean sits mid-range (factor clipped to
   [0.1, 10]; a mid-range flat term gets its temperature halved); an ``inverse`` transform is
   rewritten as ``exp``; a threshold bonus moves its threshold x2 or /2; a linear term is
   dropped, or, when task-aligned, rewritten with a temperature transform. The constant alive
   bonus is exempt (it is flat by construction; its effect shows in the episode length).
3. *Dominant term* (``|mean| >= DOMINANCE_RATIO x`` the sum of the other terms' ``|mean|``):
   its weight is multiplied by ``clip(others / |mean|, 0.05, 0.5)``.

When no rule fires, sample 0 keeps the design and strengthens the task-aligned term x1.25. Terms a
rule touched are locked for the round; samples 1..K-1 explore around sample 0 (jitter the other
weights and temperatures, add, drop or re-transform an unlocked term). Execution-error feedback
starts again from scratch. Everything is drawn from a generator seeded by
``(seed, request.seed, round, hash of the request's context)``: same inputs, same replies.

Token counts in its replies are estimates (:func:`roska.llm.base.estimate_tokens`), cost is 0.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from roska.llm.base import DesignContext, DesignRequest, Reply, estimate_tokens
from roska.llm.feedback import FeedbackStats

MODEL_NAME = "roska-offline"
DESIGN_TAG = "# roska-design:"
DESIGN_VERSION = 1

#: task score counts as "near zero" when every reported value is within this of 0
ZERO_SCORE_TOL = 0.05
#: a term is flat when max - min <= FLAT_RTOL * max(|max|, |min|) + FLAT_ATOL
FLAT_RTOL = 0.05
FLAT_ATOL = 1e-6
#: a term dominates when |mean| >= DOMINANCE_RATIO * sum of the other terms' |mean|
DOMINANCE_RATIO = 5.0
#: a dominant term's weight factor is clip(others / |mean|, DOMINANCE_MIN_FACTOR, 0.5)
DOMINANCE_MIN_FACTOR = 0.05
#: weight factor of the task-aligned term in a rewrite
REWRITE_EMPHASIS = 2.0

_TEMPERATURE_TRANSFORMS = ("exp", "tanh", "inverse")
_THRESHOLD_TRANSFORMS = ("below", "above")
_PENALTY_SENSES = ("cost", "distance")


class OfflineDesignError(ValueError):
    """The offline designer has no term library for a task's reward-input state."""


# ------------------------------------------------------------------------------------------
# term library
# ------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class TransformSpec:
    """One way of turning a term's raw quantity into a reward, with its default parameters.

    Attributes:
        name: ``linear``, ``exp``, ``tanh``, ``inverse``, ``below`` or ``above``.
        weight: default weight.
        weight_range: range random weights are drawn from.
        temperature: default temperature (threshold for ``below``/``above``); ``None`` for
            ``linear``.
        temperature_range: range random temperatures are drawn from.
    """

    name: str
    weight: float
    weight_range: tuple[float, float]
    temperature: float | None = None
    temperature_range: tuple[float, float] | None = None


@dataclasses.dataclass(frozen=True)
class TermDef:
    """A reward term of a family's library.

    Attributes:
        name: the term's name (its key in the reward's term dict).
        doc: one line describing it (code comment and prose).
        inputs: the reward-input fields it reads.
        sense: ``gain`` (more is better), ``alignment`` (a cosine, 1 is best), ``distance`` or
            ``cost`` (less is better, >= 0), ``constant`` (a per-step bonus).
        transforms: allowed transforms, the first is the default.
        raw: ``spec -> code lines`` that assign ``<name>_raw`` (a float32 ``[N]`` tensor).
        helpers: helper functions the raw code calls.
        group: terms of one group are mutually exclusive (``"task"``: the task-aligned term).
        core: part of the family's canonical design.
        p_include: probability of appearing in a random fresh design.
        check: optional ``spec -> bool`` for shape requirements.
    """

    name: str
    doc: str
    inputs: tuple[str, ...]
    sense: str
    transforms: tuple[TransformSpec, ...]
    raw: Callable[[Mapping[str, Any]], list[str]]
    helpers: tuple[str, ...] = ()
    group: str | None = None
    core: bool = False
    p_include: float = 0.4
    check: Callable[[Mapping[str, Any]], bool] | None = None

    @property
    def primary(self) -> bool:
        """Whether the term is task-aligned."""
        return self.group == "task"

    def transform(self, name: str) -> TransformSpec:
        """The spec of transform ``name``.

        Args:
            name (str): transform name.

        Returns:
            TransformSpec: its spec.

        Raises:
            KeyError: when the term does not allow it.
        """
        for t in self.transforms:
            if t.name == name:
                return t
        raise KeyError(f"term {self.name!r} has no transform {name!r}")

    def available(self, spec: Mapping[str, Any]) -> bool:
        """Whether every input exists as a tensor field of ``spec`` (and ``check`` passes).

        Args:
            spec (Mapping[str, FieldSpec]): the task's reward-input spec.

        Returns:
            bool: availability.
        """
        for name in self.inputs:
            f = spec.get(name)
            if f is None or getattr(f, "kind", "tensor") != "tensor":
                return False
        return self.check is None or bool(self.check(spec))


@dataclasses.dataclass(frozen=True)
class Family:
    """A task family's term library.

    Attributes:
        name: family name.
        terms: its terms, in the order they appear in generated code.
    """

    name: str
    terms: tuple[TermDef, ...]

    def available(self, spec: Mapping[str, Any]) -> list[TermDef]:
        """The terms whose inputs ``spec`` has.

        Args:
            spec (Mapping[str, FieldSpec]): reward-input spec.

        Returns:
            list[TermDef]: available terms, in library order.
        """
        return [t for t in self.terms if t.available(spec)]

    def term(self, name: str) -> TermDef:
        """The term called ``name``.

        Args:
            name (str): term name.

        Returns:
            TermDef: the term.

        Raises:
            KeyError: when the family has none of that name.
        """
        for t in self.terms:
            if t.name == name:
                return t
        raise KeyError(f"family {self.name!r} has no term {name!r}")


def _shape(spec: Mapping[str, Any], name: str) -> tuple[int, ...]:
    return tuple(getattr(spec[name], "shape", ()))


def _vec(n: int, *names: str) -> Callable[[Mapping[str, Any]], bool]:
    def check(spec: Mapping[str, Any]) -> bool:
        return all(_shape(spec, k) == (n,) for k in names)

    return check


def _lines(*lines: str) -> Callable[[Mapping[str, Any]], list[str]]:
    return lambda spec: list(lines)


T = TransformSpec

# -- shared terms ----------------------------------------------------------------------------
ACTION_COST = TermDef(
    name="action_cost",
    doc="mean squared action: smooth, economical control",
    inputs=("actions",),
    sense="cost",
    transforms=(T("linear", 0.02, (0.002, 0.1)), T("exp", 0.2, (0.05, 0.5), 0.5, (0.2, 2.0))),
    raw=_lines("action_cost_raw = (actions * actions).mean(dim=-1)"),
    core=True,
    p_include=0.6,
)
JOINT_VELOCITY = TermDef(
    name="joint_velocity",
    doc="mean squared joint velocity: no needless flailing",
    inputs=("dof_vel",),
    sense="cost",
    transforms=(T("linear", 0.002, (0.0005, 0.01)), T("exp", 0.1, (0.02, 0.3), 20.0, (5.0, 80.0))),
    raw=_lines("joint_velocity_raw = (dof_vel * dof_vel).mean(dim=-1)"),
    p_include=0.3,
)

# -- locomotion ------------------------------------------------------------------------------
LOCOMOTION = Family(
    "locomotion",
    (
        TermDef(
            name="progress",
            doc="speed towards the target, m/s (change of the potential -distance/dt)",
            inputs=("potentials", "prev_potentials"),
            sense="gain",
            transforms=(T("linear", 1.0, (0.5, 2.0)), T("tanh", 2.0, (1.0, 4.0), 3.0, (1.0, 6.0))),
            raw=_lines("progress_raw = (potentials - prev_potentials).float()"),
            group="task",
            core=True,
        ),
        TermDef(
            name="forward_velocity",
            doc="torso velocity along the horizontal direction to the target, m/s",
            inputs=("velocity", "torso_position", "targets"),
            sense="gain",
            transforms=(T("linear", 1.0, (0.5, 2.0)), T("tanh", 2.0, (1.0, 4.0), 3.0, (1.0, 6.0))),
            raw=_lines(
                "forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]",
                "forward_velocity_dir = forward_velocity_dir / torch.norm("
                "forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)",
                "forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)",
            ),
            group="task",
            check=_vec(3, "velocity", "torso_position", "targets"),
        ),
        TermDef(
            name="heading",
            doc="alignment of the torso's forward axis with the direction to the target",
            inputs=("heading_proj",),
            sense="alignment",
            transforms=(T("linear", 0.5, (0.1, 1.0)), T("exp", 0.5, (0.1, 1.0), 0.3, (0.1, 1.0))),
            raw=_lines("heading_raw = heading_proj"),
            core=True,
            p_include=0.7,
        ),
        TermDef(
            name="upright",
            doc="alignment of the torso's up axis with the world's up axis",
            inputs=("up_proj",),
            sense="alignment",
            transforms=(
                T("linear", 0.1, (0.05, 0.5)),
                T("exp", 0.2, (0.05, 0.5), 0.2, (0.05, 0.5)),
            ),
            raw=_lines("upright_raw = up_proj"),
            core=True,
            p_include=0.7,
        ),
        TermDef(
            name="height",
            doc="torso height above the ground, m",
            inputs=("torso_position",),
            sense="gain",
            transforms=(
                T("linear", 0.2, (0.05, 0.5)),
                T("tanh", 0.2, (0.05, 0.5), 1.0, (0.5, 2.0)),
            ),
            raw=_lines("height_raw = torso_position[:, 2]"),
            check=_vec(3, "torso_position"),
            p_include=0.3,
        ),
        TermDef(
            name="alive",
            doc="a bonus for every step the robot keeps going",
            inputs=("torso_position",),
            sense="constant",
            transforms=(T("linear", 0.5, (0.1, 1.0)),),
            raw=_lines("alive_raw = torch.ones_like(torso_position[:, 0])"),
            core=True,
            p_include=0.6,
        ),
        TermDef(
            name="energy",
            doc="mean |action x joint velocity|, the power spent",
            inputs=("actions", "dof_vel"),
            sense="cost",
            transforms=(
                T("linear", 0.05, (0.01, 0.2)),
                T("exp", 0.2, (0.05, 0.5), 2.0, (0.5, 8.0)),
            ),
            raw=_lines("energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)"),
            core=True,
            p_include=0.6,
        ),
        ACTION_COST,
        TermDef(
            name="joint_limit",
            doc="fraction of joints within 2% of a limit",
            inputs=("dof_pos", "dof_limits_lower", "dof_limits_upper"),
            sense="cost",
            transforms=(T("linear", 0.2, (0.05, 1.0)),),
            raw=_lines(
                "joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)",
                "joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0",
                "joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)",
            ),
            core=True,
            p_include=0.5,
        ),
        TermDef(
            name="spin",
            doc="torso angular speed, rad/s",
            inputs=("ang_velocity",),
            sense="cost",
            transforms=(
                T("linear", 0.02, (0.005, 0.1)),
                T("exp", 0.1, (0.02, 0.3), 2.0, (0.5, 5.0)),
            ),
            raw=_lines("spin_raw = torch.norm(ang_velocity, p=2, dim=-1)"),
            p_include=0.3,
        ),
    ),
)

# -- dexterous hands -------------------------------------------------------------------------
HAND = Family(
    "hand",
    (
        TermDef(
            name="rotation_distance",
            doc="angle between the object's and the goal's orientation, rad",
            inputs=("object_rot", "goal_rot"),
            sense="distance",
            transforms=(
                T("inverse", 1.0, (0.5, 2.0), 0.1, (0.05, 0.3)),
                T("exp", 2.0, (1.0, 5.0), 0.5, (0.2, 1.5)),
                T("linear", 1.0, (0.5, 2.0)),
            ),
            raw=_lines("rotation_distance_raw = rotation_angle(object_rot, goal_rot)"),
            helpers=("rotation_angle",),
            group="task",
            core=True,
            check=_vec(4, "object_rot", "goal_rot"),
        ),
        TermDef(
            name="position_distance",
            doc="distance between the object and its goal position, m",
            inputs=("object_pos", "goal_pos"),
            sense="distance",
            transforms=(
                T("linear", 10.0, (2.0, 20.0)),
                T("exp", 1.0, (0.3, 3.0), 0.05, (0.02, 0.2)),
            ),
            raw=_lines("position_distance_raw = torch.norm(object_pos - goal_pos, p=2, dim=-1)"),
            core=True,
            p_include=0.7,
            check=_vec(3, "object_pos", "goal_pos"),
        ),
        TermDef(
            name="fingertip_distance",
            doc="mean distance from the fingertips to the object, m",
            inputs=("fingertip_pos", "object_pos"),
            sense="distance",
            transforms=(
                T("exp", 0.5, (0.1, 1.0), 0.05, (0.02, 0.15)),
                T("linear", 2.0, (0.5, 5.0)),
            ),
            raw=_lines(
                "fingertip_distance_tips = fingertip_pos.reshape([fingertip_pos.shape[0], -1, 3])",
                "fingertip_distance_raw = torch.norm("
                "fingertip_distance_tips - object_pos.unsqueeze(1), p=2, dim=-1).mean(dim=-1)",
            ),
            p_include=0.5,
            check=lambda spec: (
                _vec(3, "object_pos")(spec)
                and len(_shape(spec, "fingertip_pos")) >= 1
                and math.prod(_shape(spec, "fingertip_pos")) % 3 == 0
            ),
        ),
        ACTION_COST,
        TermDef(
            name="object_speed",
            doc="linear speed of the object, m/s (keeps it from being thrown)",
            inputs=("object_linvel",),
            sense="cost",
            transforms=(T("linear", 0.5, (0.1, 2.0)), T("exp", 0.2, (0.05, 0.5), 0.2, (0.05, 1.0))),
            raw=_lines("object_speed_raw = torch.norm(object_linvel, p=2, dim=-1)"),
            p_include=0.3,
        ),
        JOINT_VELOCITY,
        TermDef(
            name="success",
            doc="bonus while the orientation is within the threshold of the goal",
            inputs=("object_rot", "goal_rot"),
            sense="distance",
            transforms=(T("below", 5.0, (1.0, 20.0), 0.1, (0.05, 0.4)),),
            raw=_lines("success_raw = rotation_angle(object_rot, goal_rot)"),
            helpers=("rotation_angle",),
            core=True,
            p_include=0.6,
            check=_vec(4, "object_rot", "goal_rot"),
        ),
    ),
)


# -- franka cabinet --------------------------------------------------------------------------
def _drawer_raw(name: str) -> Callable[[Mapping[str, Any]], list[str]]:
    def raw(spec: Mapping[str, Any]) -> list[str]:
        expr = (
            "cabinet_dof_pos" if _shape(spec, "cabinet_dof_pos") == () else "cabinet_dof_pos[:, -1]"
        )
        return [f"{name}_raw = {expr}"]

    return raw


FRANKA_CABINET = Family(
    "franka_cabinet",
    (
        TermDef(
            name="drawer_opening",
            doc="how far the drawer is open (its joint position, m)",
            inputs=("cabinet_dof_pos",),
            sense="gain",
            transforms=(
                T("linear", 5.0, (2.0, 10.0)),
                T("tanh", 2.0, (1.0, 5.0), 0.2, (0.1, 0.4)),
            ),
            raw=_drawer_raw("drawer_opening"),
            group="task",
            core=True,
            check=lambda spec: len(_shape(spec, "cabinet_dof_pos")) <= 1,
        ),
        TermDef(
            name="handle_distance",
            doc="distance from the gripper's grasp point to the drawer handle, m",
            inputs=("franka_grasp_pos", "drawer_grasp_pos"),
            sense="distance",
            transforms=(
                T("exp", 1.0, (0.3, 2.0), 0.1, (0.03, 0.3)),
                T("inverse", 0.1, (0.05, 0.3), 0.05, (0.02, 0.2)),
                T("linear", 2.0, (0.5, 5.0)),
            ),
            raw=_lines(
                "handle_distance_raw = torch.norm(franka_grasp_pos - drawer_grasp_pos, p=2, dim=-1)"
            ),
            core=True,
            p_include=0.8,
            check=_vec(3, "franka_grasp_pos", "drawer_grasp_pos"),
        ),
        TermDef(
            name="gripper_alignment",
            doc="alignment of the gripper's forward/up axes with the handle's inward/up axes",
            inputs=("franka_grasp_rot", "drawer_grasp_rot"),
            sense="alignment",
            transforms=(
                T("linear", 0.5, (0.1, 1.0)),
                T("exp", 0.5, (0.1, 1.0), 0.3, (0.1, 1.0)),
            ),
            raw=_lines(
                "gripper_alignment_n = franka_grasp_rot.shape[0]",
                "gripper_alignment_fwd = rotate_vector(franka_grasp_rot, axis_batch(0.0, 0.0, 1.0, "
                "gripper_alignment_n, franka_grasp_rot))",
                "gripper_alignment_in = rotate_vector(drawer_grasp_rot, axis_batch(-1.0, 0.0, 0.0, "
                "gripper_alignment_n, drawer_grasp_rot))",
                "gripper_alignment_up = rotate_vector(franka_grasp_rot, axis_batch(0.0, 1.0, 0.0, "
                "gripper_alignment_n, franka_grasp_rot))",
                "gripper_alignment_dup = rotate_vector(drawer_grasp_rot, axis_batch(0.0, 0.0, 1.0, "
                "gripper_alignment_n, drawer_grasp_rot))",
                "gripper_alignment_raw = 0.5 * ((gripper_alignment_fwd * gripper_alignment_in)"
                ".sum(dim=-1) + (gripper_alignment_up * gripper_alignment_dup).sum(dim=-1))",
            ),
            helpers=("rotate_vector", "axis_batch"),
            core=True,
            p_include=0.6,
            check=_vec(4, "franka_grasp_rot", "drawer_grasp_rot"),
        ),
        TermDef(
            name="fingers_around_handle",
            doc="1 when the left finger is above and the right finger below the handle",
            inputs=("franka_lfinger_pos", "franka_rfinger_pos", "drawer_grasp_pos"),
            sense="gain",
            transforms=(T("linear", 0.25, (0.1, 1.0)),),
            raw=_lines(
                "fingers_around_handle_raw = ((franka_lfinger_pos[:, 2] > drawer_grasp_pos[:, 2])"
                " & (franka_rfinger_pos[:, 2] < drawer_grasp_pos[:, 2])).float()"
            ),
            core=True,
            p_include=0.5,
            check=_vec(3, "franka_lfinger_pos", "franka_rfinger_pos", "drawer_grasp_pos"),
        ),
        TermDef(
            name="open_bonus",
            doc="bonus while the drawer is open beyond the threshold, m",
            inputs=("cabinet_dof_pos",),
            sense="gain",
            transforms=(T("above", 1.0, (0.5, 3.0), 0.2, (0.05, 0.35)),),
            raw=_drawer_raw("open_bonus"),
            p_include=0.4,
            check=lambda spec: len(_shape(spec, "cabinet_dof_pos")) <= 1,
        ),
        ACTION_COST,
        JOINT_VELOCITY,
    ),
)

#: the families, in detection order
FAMILIES: tuple[Family, ...] = (HAND, FRANKA_CABINET, LOCOMOTION)

HELPERS: dict[str, str] = {
    "quat_conjugate": """\
def quat_conjugate(q: torch.Tensor) -> torch.Tensor:
    # (x, y, z, w) -> (-x, -y, -z, w)
    return torch.cat([-q[:, 0:3], q[:, 3:4]], dim=-1)
""",
    "quat_mul": """\
def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    # Hamilton product of (x, y, z, w) quaternions
    ax = a[:, 0]
    ay = a[:, 1]
    az = a[:, 2]
    aw = a[:, 3]
    bx = b[:, 0]
    by = b[:, 1]
    bz = b[:, 2]
    bw = b[:, 3]
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    w = aw * bw - ax * bx - ay * by - az * bz
    return torch.stack([x, y, z, w], dim=-1)
""",
    "rotation_angle": """\
def rotation_angle(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    # angle of the rotation between two (x, y, z, w) orientations, in [0, pi]
    diff = quat_mul(q1, quat_conjugate(q2))
    s = torch.clamp(torch.norm(diff[:, 0:3], p=2, dim=-1), max=1.0)
    return 2.0 * torch.asin(s)
""",
    "rotate_vector": """\
def rotate_vector(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    # rotate vectors v [N, 3] by (x, y, z, w) quaternions q [N, 4]
    u = q[:, 0:3]
    w = q[:, 3:4]
    t = 2.0 * torch.cross(u, v, dim=-1)
    return v + w * t + torch.cross(u, t, dim=-1)
""",
    "axis_batch": """\
def axis_batch(x: float, y: float, z: float, n: int, like: torch.Tensor) -> torch.Tensor:
    # the vector (x, y, z) repeated for n copies, on like's device and dtype
    axis = torch.tensor([x, y, z], dtype=like.dtype, device=like.device)
    return axis.unsqueeze(0).repeat(n, 1)
""",
}
_HELPER_DEPS = {"rotation_angle": ("quat_conjugate", "quat_mul")}


def family_for(spec: Mapping[str, Any]) -> Family:
    """The family whose task-aligned terms ``spec`` supports.

    Args:
        spec (Mapping[str, FieldSpec]): the task's reward-input spec.

    Returns:
        Family: the first matching family of :data:`FAMILIES`.

    Raises:
        OfflineDesignError: when no family fits.
    """
    for fam in FAMILIES:
        if any(t.primary for t in fam.available(spec)):
            return fam
    raise OfflineDesignError(
        "the offline designer has no reward-term library for a task with reward inputs "
        f"{sorted(spec)}; known families: "
        + "; ".join(
            f"{f.name} (needs {' + '.join(t.inputs)})"
            for f in FAMILIES
            for t in f.terms
            if t.primary
        )
    )


# ------------------------------------------------------------------------------------------
# designs
# ------------------------------------------------------------------------------------------
def _r(x: float) -> float:
    """Round to 4 significant digits (the value written in the code)."""
    return float(f"{float(x):.4g}")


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
        origin: ``fresh``, ``refine`` (rules applied), ``explore`` (rules + exploration),
            ``rewrite`` (fresh after a near-zero task score).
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

    def signature(self) -> tuple[Any, ...]:
        """What makes two designs the same reward (terms, transforms, parameters).

        Returns:
            tuple: hashable signature.
        """
        return tuple((t.name, t.transform, _r(t.weight), t.temperature) for t in self.terms)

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
        return Design(
            self.family,
            self.task,
            [dataclasses.replace(t) for t in self.terms],
            self.round,
            self.sample,
            self.origin,
        )


_DESIGN_RE = re.compile(r"^[ \t]*" + re.escape(DESIGN_TAG) + r"[ \t]*(\{.*\})[ \t]*$", re.M)


def parse_design(text: str) -> Design | None:
    """Recover the design from reward code or a whole reply (its ``# roska-design:`` line).

    Args:
        text (str): code or reply text.

    Returns:
        Design | None: the last valid design line's design, or ``None``.
    """
    for m in reversed(list(_DESIGN_RE.finditer(text or ""))):
        try:
            return Design.from_json(m.group(1))
        except (ValueError, KeyError, TypeError):
            continue
    return None


# ------------------------------------------------------------------------------------------
# code generation
# ------------------------------------------------------------------------------------------
def _transform_expr(term: TermDef, choice: TermChoice) -> str:
    x = f"{term.name}_raw"
    w = f"{term.name}_weight"
    p = f"{term.name}_{'threshold' if choice.transform in _THRESHOLD_TRANSFORMS else 'temperature'}"
    tr, sense = choice.transform, term.sense
    if tr == "linear":
        return f"-{w} * {x}" if sense in _PENALTY_SENSES else f"{w} * {x}"
    if tr == "exp":
        if sense == "alignment":
            return f"{w} * torch.exp(-(1.0 - {x}) / {p})"
        return f"{w} * torch.exp(-{x} / {p})"
    if tr == "tanh":
        return f"{w} * torch.tanh({x} / {p})"
    if tr == "inverse":
        return f"{w} / ({x} + {p})"
    if tr == "below":
        return f"{w} * ({x} < {p}).float()"
    if tr == "above":
        return f"{w} * ({x} > {p}).float()"
    raise ValueError(f"unknown transform {tr!r}")


def _helpers_for(terms: Sequence[TermDef]) -> list[str]:
    out: list[str] = []

    def add(name: str) -> None:
        for dep in _HELPER_DEPS.get(name, ()):
            add(dep)
        if name not in out:
            out.append(name)

    for t in terms:
        for h in t.helpers:
            add(h)
    return out


def render_code(design: Design, spec: Mapping[str, Any]) -> str:
    """The reward module of ``design``: imports, helpers, ``compute_reward``.

    Args:
        design (Design): the design.
        spec (Mapping[str, FieldSpec]): the task's reward-input spec (parameter order and types).

    Returns:
        str: python source; its first line is the ``# roska-design:`` comment.
    """
    fam = _family_named(design.family)
    defs = [fam.term(t.name) for t in design.terms]
    inputs = {name for d in defs for name in d.inputs}
    params = [n for n in spec if n in inputs]
    out = [f"{DESIGN_TAG} {design.to_json()}", "import torch", "from typing import Dict, Tuple", ""]
    for h in _helpers_for(defs):
        out += ["", HELPERS[h].rstrip("\n"), ""]
    out += ["", "def compute_reward("]
    for name in params:
        out.append(f"    {name}: {spec[name].annotation()},")
    out.append(") -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:")
    for d, c in zip(defs, design.terms, strict=True):
        out.append(f"    # {d.name}: {d.doc}")
        out += [f"    {line}" for line in d.raw(spec)]
        out.append(f"    {d.name}_weight = {_r(c.weight)!r}")
        if c.temperature is not None:
            kind = "threshold" if c.transform in _THRESHOLD_TRANSFORMS else "temperature"
            out.append(f"    {d.name}_{kind} = {_r(c.temperature)!r}")
        out.append(f"    {d.name} = {_transform_expr(d, c)}")
        out.append("")
    first, *rest = [d.name for d in defs]
    out.append(f"    total = {first}")
    out += [f"    total = total + {name}" for name in rest]
    out.append("    terms: Dict[str, torch.Tensor] = {")
    out += [f'        "{d.name}": {d.name},' for d in defs]
    out.append("    }")
    out.append("    return total, terms")
    return "\n".join(out) + "\n"


def _family_named(name: str) -> Family:
    for f in FAMILIES:
        if f.name == name:
            return f
    raise KeyError(f"unknown design family {name!r}")


def _describe(d: TermDef, c: TermChoice) -> str:
    par = ""
    if c.temperature is not None:
        kind = "threshold" if c.transform in _THRESHOLD_TRANSFORMS else "temperature"
        par = f", {kind} {_r(c.temperature):g}"
    return f"- `{d.name}` ({c.transform}, weight {_r(c.weight):g}{par}): {d.doc}"


# ------------------------------------------------------------------------------------------
# the designer
# ------------------------------------------------------------------------------------------
@dataclasses.dataclass
class _Plan:
    """Sample 0 of a feedback round, with the notes explaining it."""

    design: Design | None
    notes: list[str]
    locked: set[str]
    rewrite: bool


class OfflineDesigner:
    """The embedded reward designer.

    Args:
        seed (int): the designer's own seed (combined with each request's seed).
        num_explore_tries (int): attempts to draw a sample distinct from the others.

    Attributes:
        model: ``"roska-offline"``.
        temperature: ``None`` (not a sampling model).
    """

    model = MODEL_NAME
    temperature = None

    def __init__(self, seed: int = 0, num_explore_tries: int = 25) -> None:
        self.seed = int(seed)
        self.num_explore_tries = int(num_explore_tries)

    # -- public --------------------------------------------------------------------------------
    def generate(self, request: DesignRequest) -> list[Reply]:
        """Write ``request.n`` reward functions for ``request.context``.

        Args:
            request (DesignRequest): the request (its ``context`` is required).

        Returns:
            list[Reply]: markdown replies, ``model="roska-offline"``, cost 0, estimated tokens.

        Raises:
            ValueError: when the request has no context.
            OfflineDesignError: when the task has no term library.
        """
        ctx = request.context
        if ctx is None:
            raise ValueError("the offline designer reads DesignRequest.context; it is None")
        t0 = time.perf_counter()
        designs, prose = self.design(ctx, request.n, request.seed)
        spec = ctx.reward_state_spec
        prompt_tokens = sum(estimate_tokens(m.get("content", "")) for m in request.messages)
        share = [
            prompt_tokens // request.n + (1 if i < prompt_tokens % request.n else 0)
            for i in range(request.n)
        ]
        latency = time.perf_counter() - t0
        replies = []
        for i, (d, p) in enumerate(zip(designs, prose, strict=True)):
            text = f"{p}\n\n```python\n{render_code(d, spec)}```\n"
            replies.append(
                Reply(
                    text=text,
                    model=MODEL_NAME,
                    prompt_tokens=share[i],
                    completion_tokens=estimate_tokens(text),
                    cost_usd=0.0,
                    cached=False,
                    latency_s=latency,
                    note="token counts estimated (max of words and characters/4), no tokenizer",
                )
            )
        return replies

    def design(
        self, ctx: DesignContext, n: int, request_seed: int | None = None
    ) -> tuple[list[Design], list[str]]:
        """The ``n`` designs for a context, and the prose introducing each.

        Args:
            ctx (DesignContext): the request's context.
            n (int): number of samples.
            request_seed (int | None): the request's seed.

        Returns:
            tuple[list[Design], list[str]]: designs and their prose.
        """
        spec = ctx.reward_state_spec
        fam = family_for(spec)
        avail = fam.available(spec)
        rng = np.random.default_rng(self._seed_sequence(ctx, n, request_seed))
        rngs = [np.random.default_rng(s) for s in rng.bit_generator.seed_seq.spawn(n)]
        best = parse_design(ctx.best_code) if ctx.best_code else None
        if best is not None and best.family != fam.name:
            best = None
        if best is not None:  # keep only terms this task still supports
            names = {t.name for t in avail}
            best.terms = [t for t in best.terms if t.name in names]
            if not best.terms:
                best = None

        if ctx.error_feedback is not None:
            failed = parse_design(ctx.failed_code or "")
            avoid = {failed.signature()} if failed is not None else set()
            designs = self._fresh_batch(fam, avail, ctx, n, rngs, "fresh", avoid=avoid)
            head = (
                "The previous reward function failed with the error above, so I start again "
                "from scratch with a new design."
            )
            return designs, [self._prose(fam, d, ctx, [head]) for d in designs]

        if ctx.feedback is None and best is None:
            designs = self._fresh_batch(fam, avail, ctx, n, rngs, "fresh")
            head = f"Reward design {{k}} of {n} for the {ctx.task_name} task: {ctx.description}."
            return designs, [
                self._prose(fam, d, ctx, [head.format(k=i + 1)]) for i, d in enumerate(designs)
            ]

        if best is None:
            note = (
                "The best reward so far carries no `# roska-design:` line I can read, so I "
                "rewrite it with a fresh design that puts the task-aligned term first."
            )
            plan = _Plan(None, [note], set(), True)
        else:
            plan = self._apply_rules(fam, avail, best, ctx.feedback, ctx.round_index)
        if plan.rewrite or plan.design is None:
            designs = self._rewrite_batch(fam, avail, ctx, n, rngs, best)
            return designs, [self._prose(fam, d, ctx, plan.notes) for d in designs]
        first = plan.design
        designs = [first]
        seen = {first.signature()}
        if best is not None:
            seen.add(best.signature())
        prose = [self._prose(fam, first, ctx, plan.notes)]
        for k in range(1, n):
            d, extra = self._explore(fam, avail, plan, rngs[k], k, seen)
            seen.add(d.signature())
            designs.append(d)
            prose.append(self._prose(fam, d, ctx, plan.notes + extra))
        return designs, prose

    # -- seeding -------------------------------------------------------------------------------
    def _seed_sequence(
        self, ctx: DesignContext, n: int, request_seed: int | None
    ) -> np.random.SeedSequence:
        payload = json.dumps(
            {
                "task": ctx.task_name,
                "round": ctx.round_index,
                "n": n,
                "best": ctx.best_code,
                "error": ctx.error_feedback,
                "failed": ctx.failed_code,
                "feedback": ctx.feedback.to_dict() if ctx.feedback is not None else None,
                "inputs": sorted(ctx.reward_state_spec),
            },
            sort_keys=True,
        )
        digest = int(hashlib.sha256(payload.encode("utf-8")).hexdigest()[:16], 16)
        rs = 0 if request_seed is None else int(request_seed) & 0xFFFFFFFF
        return np.random.SeedSequence([self.seed & 0xFFFFFFFF, rs, int(ctx.round_index), digest])

    # -- fresh designs -------------------------------------------------------------------------
    def _canonical(self, fam: Family, avail: list[TermDef], ctx: DesignContext) -> Design:
        terms = []
        primary_done = False
        for t in avail:
            if not t.core:
                continue
            if t.primary:
                if primary_done:
                    continue
                primary_done = True
            tr = t.transforms[0]
            terms.append(TermChoice(t.name, tr.name, _r(tr.weight), _opt(tr.temperature)))
        if not primary_done:
            t = next(t for t in avail if t.primary)
            tr = t.transforms[0]
            terms.insert(0, TermChoice(t.name, tr.name, _r(tr.weight), _opt(tr.temperature)))
        return Design(fam.name, ctx.task_name, _ordered(avail, terms), ctx.round_index, 0, "fresh")

    def _random_design(
        self,
        fam: Family,
        avail: list[TermDef],
        ctx: DesignContext,
        rng: np.random.Generator,
        emphasis: float = 1.0,
        primary: tuple[str, str] | None = None,
    ) -> Design:
        primaries = [t for t in avail if t.primary]
        if primary is None:
            p = primaries[int(rng.integers(len(primaries)))]
            ptr = p.transforms[int(rng.integers(len(p.transforms)))]
        else:
            p = next(t for t in primaries if t.name == primary[0])
            ptr = p.transform(primary[1])
        terms = [_draw(p, ptr, rng, emphasis)]
        for t in avail:
            if (
                t.primary
                or t.group is not None
                and any(fam.term(c.name).group == t.group for c in terms)
            ):
                continue
            if rng.random() < t.p_include:
                tr = t.transforms[int(rng.integers(len(t.transforms)))]
                scale = 0.5 if emphasis > 1.0 and t.sense in _PENALTY_SENSES else 1.0
                terms.append(_draw(t, tr, rng, scale))
        if len(terms) < 2:
            rest = [t for t in avail if not t.primary]
            if rest:
                t = rest[int(rng.integers(len(rest)))]
                terms.append(_draw(t, t.transforms[0], rng, 1.0))
        return Design(fam.name, ctx.task_name, _ordered(avail, terms), ctx.round_index, 0, "fresh")

    def _unique(self, make: Callable[[], Design], seen: set[tuple[Any, ...]]) -> Design:
        d = make()
        for _ in range(self.num_explore_tries):
            if d.signature() not in seen:
                break
            d = make()
        return d

    def _fresh_batch(
        self,
        fam: Family,
        avail: list[TermDef],
        ctx: DesignContext,
        n: int,
        rngs: list[np.random.Generator],
        origin: str,
        avoid: set[tuple[Any, ...]] | None = None,
    ) -> list[Design]:
        seen = set(avoid or ())
        out = []
        for k in range(n):
            canon = self._canonical(fam, avail, ctx)
            if k == 0 and canon.signature() not in seen:
                d = canon
            else:
                d = self._unique(lambda r=rngs[k]: self._random_design(fam, avail, ctx, r), seen)
            d.sample, d.origin = k, origin
            seen.add(d.signature())
            out.append(d)
        return out

    def _rewrite_batch(
        self,
        fam: Family,
        avail: list[TermDef],
        ctx: DesignContext,
        n: int,
        rngs: list[np.random.Generator],
        best: Design | None,
    ) -> list[Design]:
        combos = [(t.name, tr.name) for t in avail if t.primary for tr in t.transforms]
        old = None
        if best is not None:
            old = next(
                ((c.name, c.transform) for c in best.terms if fam.term(c.name).primary), None
            )
        start = combos.index(old) + 1 if old in combos else 0
        seen = {best.signature()} if best is not None else set()
        out = []
        for k in range(n):
            combo = combos[(start + k) % len(combos)] if k < len(combos) else None
            if k == 0:
                d = self._canonical(fam, avail, ctx)
                d.terms = [c for c in d.terms if not fam.term(c.name).primary]
                p_name, p_transform = combos[start % len(combos)]
                p = fam.term(p_name)
                tr = p.transform(p_transform)
                d.terms.append(
                    TermChoice(
                        p.name, tr.name, _r(tr.weight * REWRITE_EMPHASIS), _opt(tr.temperature)
                    )
                )
                for c in d.terms:
                    if fam.term(c.name).sense in _PENALTY_SENSES:
                        c.weight = _r(c.weight * 0.5)
                d.terms = _ordered(avail, d.terms)
            else:
                d = self._unique(
                    lambda r=rngs[k], c=combo: self._random_design(
                        fam, avail, ctx, r, REWRITE_EMPHASIS, c
                    ),
                    seen,
                )
            d.sample, d.origin = k, "rewrite"
            seen.add(d.signature())
            out.append(d)
        return out

    # -- feedback rules ------------------------------------------------------------------------
    def _apply_rules(
        self,
        fam: Family,
        avail: list[TermDef],
        best: Design,
        stats: FeedbackStats | None,
        round_index: int,
    ) -> _Plan:
        notes: list[str] = []
        if stats is None:
            d = best.copy()
            d.round, d.sample, d.origin = round_index, 0, "refine"
            return _Plan(d, ["No measurements came with the best reward; I vary it."], set(), False)
        score = stats.series.get("task_score")
        if score is not None and score_near_zero(score):
            vals = [v for v in (*score.values, score.max, score.min) if math.isfinite(v)]
            top = max((abs(v) for v in vals), default=math.nan)
            notes.append(
                f"- task score: it stays near zero throughout (|value| <= {top:.3g}), so I "
                "rewrite the whole reward function and put the task-aligned term first."
            )
            return _Plan(best, notes, set(), True)
        if score is not None:
            notes.append(
                f"- task score: mean {score.mean:.3g}, max {score.max:.3g}: the policy makes "
                "progress, so I keep the structure and fix the components."
            )
        d = best.copy()
        d.round, d.sample, d.origin = round_index, 0, "refine"
        locked: set[str] = set()
        # rule 2: flat terms
        for c in list(d.terms):
            td = fam.term(c.name)
            s = stats.series.get(c.name)
            if s is None or not is_flat(s) or td.sense == "constant":
                continue
            note = self._fix_flat(fam, td, c, s, d)
            locked.add(c.name)
            notes.append(note)
        # rule 3: a dominant term
        means = {
            c.name: abs(stats.series[c.name].mean)
            for c in best.terms
            if c.name in stats.series and math.isfinite(stats.series[c.name].mean)
        }
        if len(means) >= 2:
            name = max(means, key=lambda k: means[k])
            others = sum(v for k, v in means.items() if k != name)
            c = d.term(name)
            if c is not None and means[name] > 0 and means[name] >= DOMINANCE_RATIO * others:
                factor = min(max(others / means[name], DOMINANCE_MIN_FACTOR), 0.5)
                old = c.weight
                c.weight = _r(c.weight * factor)
                locked.add(name)
                notes.append(
                    f"- `{name}`: its magnitude (mean {stats.series[name].mean:.3g}) dwarfs the "
                    f"other components (sum of |mean| {others:.3g}), so I rescale its weight "
                    f"{old:g} -> {c.weight:g}."
                )
        for c in best.terms:
            if c.name not in locked and c.name in stats.series:
                s = stats.series[c.name]
                if fam.term(c.name).sense == "constant":
                    notes.append(
                        f"- `{c.name}`: a constant bonus per step by construction (mean "
                        f"{s.mean:.3g}); its effect shows in the episode length; kept."
                    )
                    continue
                notes.append(
                    f"- `{c.name}`: values from {s.min:.3g} to {s.max:.3g} (mean {s.mean:.3g}): "
                    "it varies and is in scale with the others; kept."
                )
        if not locked:
            p = next((c for c in d.terms if fam.term(c.name).primary), None)
            if p is not None:
                p.weight = _r(p.weight * 1.25)
                notes.append(
                    f"- No rule asks for a change; I strengthen the task-aligned `{p.name}` "
                    f"(weight -> {p.weight:g})."
                )
        if not d.terms:  # every term was dropped: start again
            return _Plan(
                best, notes + ["- Nothing is left of the design: I rewrite it."], set(), True
            )
        return _Plan(d, notes, locked, False)

    def _fix_flat(self, fam: Family, td: TermDef, c: TermChoice, s: Any, d: Design) -> str:
        w = c.weight if c.weight else 1.0
        u = min(max(abs(s.mean) / w, 0.0), 1.0) if math.isfinite(s.mean) else 0.0
        head = f"- `{c.name}`: nearly constant (from {s.min:.3g} to {s.max:.3g}), RL cannot optimise it"
        if c.transform in ("exp", "tanh") and c.temperature is not None:
            old = c.temperature
            c.temperature = _r(old * _flat_temperature_factor(c.transform, u))
            return f"{head}; I change its temperature {old:g} -> {c.temperature:g}."
        if c.transform == "inverse" and c.temperature is not None:
            try:
                spec = td.transform("exp")
            except KeyError:
                c.temperature = _r(c.temperature * 0.5)
                return f"{head}; I halve its temperature to {c.temperature:g}."
            dist = max(1.0 / max(u, 1e-6) - c.temperature, 1e-3) if u > 0 else spec.temperature
            c.transform = "exp"
            c.weight = _r(spec.weight)
            c.temperature = _r(max(float(dist) / math.log(2.0), 1e-3))
            return (
                f"{head}; I rewrite it as weight * exp(-x / temperature) with temperature "
                f"{c.temperature:g}."
            )
        if c.transform in _THRESHOLD_TRANSFORMS and c.temperature is not None:
            old = c.temperature
            loosen = u < 0.5
            up = loosen if c.transform == "below" else not loosen
            c.temperature = _r(old * (2.0 if up else 0.5))
            return f"{head}; I move its threshold {old:g} -> {c.temperature:g}."
        # linear
        if td.primary:
            alt = next((t for t in td.transforms if t.temperature is not None), None)
            if alt is not None:
                c.transform = alt.name
                c.temperature = _opt(alt.temperature)
                c.weight = _r(alt.weight)
                return f"{head}; I rewrite it with a {alt.name} transform (temperature {c.temperature:g})."
            c.weight = _r(c.weight * 2.0)
            return f"{head}; I double its scale to {c.weight:g}."
        d.terms.remove(c)
        return f"{head}; I drop it."

    # -- exploration ---------------------------------------------------------------------------
    def _explore(
        self,
        fam: Family,
        avail: list[TermDef],
        plan: _Plan,
        rng: np.random.Generator,
        k: int,
        seen: set[tuple[Any, ...]],
    ) -> tuple[Design, list[str]]:
        base = plan.design
        if base is None:
            raise ValueError("exploration needs a design")
        d, notes = base.copy(), []
        for _ in range(max(1, self.num_explore_tries)):
            d = base.copy()
            d.sample, d.origin = k, "explore"
            notes: list[str] = []
            sigma = 0.25 + 0.05 * k
            for c in d.terms:
                if c.name in plan.locked:
                    continue
                if rng.random() < 0.6:
                    c.weight = _r(c.weight * math.exp(rng.normal(0.0, sigma)))
                if c.temperature is not None and rng.random() < 0.5:
                    c.temperature = _r(c.temperature * math.exp(rng.normal(0.0, sigma)))
            present = set(d.names)
            groups = {fam.term(n).group for n in present} - {None}
            addable = [
                t
                for t in avail
                if t.name not in present and t.name not in plan.locked and t.group not in groups
            ]
            if addable and rng.random() < 0.4:
                t = addable[int(rng.integers(len(addable)))]
                tr = t.transforms[int(rng.integers(len(t.transforms)))]
                d.terms = _ordered(avail, d.terms + [_draw(t, tr, rng, 1.0)])
                notes.append(f"- Exploration: I add `{t.name}` ({t.doc}).")
            droppable = [
                c for c in d.terms if c.name not in plan.locked and not fam.term(c.name).primary
            ]
            if len(d.terms) >= 3 and droppable and rng.random() < 0.3:
                c = droppable[int(rng.integers(len(droppable)))]
                d.terms.remove(c)
                notes.append(f"- Exploration: I leave out `{c.name}`.")
            switchable = [
                c
                for c in d.terms
                if c.name not in plan.locked and len(fam.term(c.name).transforms) > 1
            ]
            if switchable and rng.random() < 0.25:
                c = switchable[int(rng.integers(len(switchable)))]
                td = fam.term(c.name)
                others = [t for t in td.transforms if t.name != c.transform]
                tr = others[int(rng.integers(len(others)))]
                c.transform, c.weight, c.temperature = tr.name, _r(tr.weight), _opt(tr.temperature)
                notes.append(f"- Exploration: `{c.name}` now uses a {tr.name} transform.")
            notes.append("- Exploration: the unlocked weights and temperatures are perturbed.")
            if d.signature() not in seen:
                break
        return d, notes

    # -- prose ---------------------------------------------------------------------------------
    def _prose(self, fam: Family, d: Design, ctx: DesignContext, head: list[str]) -> str:
        parts = []
        if ctx.feedback is not None or ctx.best_code is not None:
            if ctx.error_feedback is None:
                parts.append("Analysis of the policy feedback:")
        parts += head
        parts.append("")
        parts.append(
            f"The new reward ({d.origin} design, sample {d.sample + 1}) adds these components; "
            "each is a weighted, signed contribution and the total is their sum:"
        )
        parts += [_describe(fam.term(c.name), c) for c in d.terms]
        return "\n".join(parts)


# ------------------------------------------------------------------------------------------
# small helpers
# ------------------------------------------------------------------------------------------
def score_near_zero(score: Any) -> bool:
    """Rule 1: whether a task-score series stays within :data:`ZERO_SCORE_TOL` of zero.

    Args:
        score (SeriesStats): the task-score series.

    Returns:
        bool: ``True`` when every finite reported value (points, max, min) is near zero.
    """
    vals = [v for v in (*score.values, score.max, score.min) if math.isfinite(v)]
    return bool(vals) and all(abs(v) <= ZERO_SCORE_TOL for v in vals)


def is_flat(s: Any) -> bool:
    """Rule 2: whether a term's values are near identical throughout training.

    Args:
        s (SeriesStats): the term's series.

    Returns:
        bool: ``max - min <= FLAT_RTOL * max(|max|, |min|) + FLAT_ATOL``.
    """
    if not (math.isfinite(s.max) and math.isfinite(s.min)):
        return False
    return s.max - s.min <= FLAT_RTOL * max(abs(s.max), abs(s.min)) + FLAT_ATOL


def _flat_temperature_factor(transform: str, level: float) -> float:
    """Temperature factor putting a flat exp/tanh term back mid-range (0.5 of its weight)."""
    u = min(max(level, 1e-6), 1.0 - 1e-6)
    if transform == "exp":  # w * exp(-x / T) = u * w  ->  x = -T ln u; want exp(-x / T') = 0.5
        factor = -math.log(u) / math.log(2.0)
    else:  # w * tanh(x / T) = u * w  ->  x = T atanh(u); want tanh(x / T') = 0.5
        factor = math.atanh(u) / math.atanh(0.5)
    factor = min(max(factor, 0.1), 10.0)
    if 0.8 <= factor <= 1.25:  # already mid-range yet flat: sharpen it
        factor = 0.5
    return factor


def _opt(x: float | None) -> float | None:
    return None if x is None else _r(x)


def _draw(t: TermDef, tr: TransformSpec, rng: np.random.Generator, scale: float) -> TermChoice:
    lo, hi = tr.weight_range
    w = min(max(tr.weight * math.exp(rng.uniform(-0.9, 0.9)), lo), hi) * scale
    temp = None
    if tr.temperature is not None:
        tlo, thi = tr.temperature_range or (tr.temperature, tr.temperature)
        temp = min(max(tr.temperature * math.exp(rng.uniform(-0.9, 0.9)), tlo), thi)
    return TermChoice(t.name, tr.name, _r(w), _opt(temp))


def _ordered(avail: list[TermDef], terms: list[TermChoice]) -> list[TermChoice]:
    order = {t.name: i for i, t in enumerate(avail)}
    return sorted(terms, key=lambda c: order.get(c.name, len(order)))
