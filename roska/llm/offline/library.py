"""The term libraries: one table of reward terms per task family, and the helper functions.

A term is *available* for a task when every input it reads is a tensor field of the task's
``reward_state_spec`` with the per-copy shape the term expects, so tasks that share
IsaacGymEnvs' names share a library. A task's family is the first of :data:`FAMILIES` whose
task-aligned terms are available: ``hand`` (shadow_hand, allegro_hand, shadow_hand_upside_down),
``franka_cabinet``, ``locomotion`` (ant, humanoid). A task none fits (your own) gets the
generic library built from its field table (:mod:`roska.llm.offline.generic`); which family a
task gets is :mod:`roska.llm.offline.families`' choice, above both.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from roska.llm.offline.transforms import TRANSFORMS, Transform


class OfflineDesignError(ValueError):
    """The offline designer has no term library for a task's reward-input state."""


@dataclasses.dataclass(frozen=True)
class TransformSpec:
    """A transform a term allows, with the term's default constants for it.

    Attributes:
        name: a key of :data:`~roska.llm.offline.transforms.TRANSFORMS`.
        weight: default weight.
        weight_range: range drawn weights are clipped to.
        temperature: default temperature (threshold for ``below``/``above``); ``None`` for
            ``linear``.
        temperature_range: range drawn temperatures are clipped to.
    """

    name: str
    weight: float
    weight_range: tuple[float, float]
    temperature: float | None = None
    temperature_range: tuple[float, float] | None = None

    @property
    def kind(self) -> Transform:
        """The transform's row of the transform table."""
        return TRANSFORMS[self.name]


#: per-copy shape requirements a term may state: ``{kind: shape -> bool}``
SHAPES: Mapping[str, Callable[[tuple[int, ...]], bool]] = MappingProxyType(
    {
        "vec3": lambda s: s == (3,),
        "quat": lambda s: s == (4,),
        "points3": lambda s: len(s) >= 1 and math.prod(s) % 3 == 0,
        "scalar_or_vector": lambda s: len(s) <= 1,
    }
)


@dataclasses.dataclass(frozen=True)
class TermDef:
    """A reward term: one row of a family's table.

    Attributes:
        name: the term's name (its key in the reward's term dict).
        doc: one line describing it (code comment and prose).
        inputs: the reward-input fields it reads.
        sense: ``gain`` (more is better), ``alignment`` (a cosine, 1 is best), ``distance`` or
            ``cost`` (less is better, >= 0), ``constant`` (a per-step bonus).
        transforms: allowed transforms, the first is the default.
        raw: code lines assigning ``<name>_raw`` (a float32 ``[N]`` tensor); ``{field}``
            placeholders name the inputs listed in ``last_of``.
        helpers: helper functions (keys of :data:`HELPERS`) the raw code calls.
        group: terms of one group are mutually exclusive (``"task"``: the task-aligned term).
        p_include: weight of the term when drawing the terms of a new design.
        shapes: ``(field, kind)`` pairs: per-copy shape requirements (kinds of :data:`SHAPES`).
        last_of: inputs that may be ``[N]`` or ``[N, M]``; a ``{field}`` placeholder becomes
            ``field`` or ``field[:, -1]`` accordingly.
    """

    name: str
    doc: str
    inputs: tuple[str, ...]
    sense: str
    transforms: tuple[TransformSpec, ...]
    raw: tuple[str, ...]
    helpers: tuple[str, ...] = ()
    group: str | None = None
    p_include: float = 0.4
    shapes: tuple[tuple[str, str], ...] = ()
    last_of: tuple[str, ...] = ()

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
        """Whether every input is a tensor field of ``spec`` of the required shape.

        Args:
            spec (Mapping[str, FieldSpec]): the task's reward-input spec.

        Returns:
            bool: availability.
        """
        for name in self.inputs:
            f = spec.get(name)
            if f is None or getattr(f, "kind", "tensor") != "tensor":
                return False
        return all(SHAPES[kind](_shape(spec, name)) for name, kind in self.shapes)

    def raw_lines(self, spec: Mapping[str, Any]) -> list[str]:
        """The raw code lines for ``spec`` (placeholders of ``last_of`` filled in).

        Args:
            spec (Mapping[str, FieldSpec]): the task's reward-input spec.

        Returns:
            list[str]: the lines, unindented.
        """
        views = {n: n if _shape(spec, n) == () else f"{n}[:, -1]" for n in self.last_of}
        return [line.format_map(views) if views else line for line in self.raw]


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


def _need(kind: str, *names: str) -> tuple[tuple[str, str], ...]:
    return tuple((n, kind) for n in names)


T = TransformSpec

# -- shared terms ----------------------------------------------------------------------------
ACTION_COST = TermDef(
    name="action_cost",
    doc="mean squared action: smooth, economical control",
    inputs=("actions",),
    sense="cost",
    transforms=(T("linear", 0.02, (0.002, 0.1)), T("exp", 0.2, (0.05, 0.5), 0.5, (0.2, 2.0))),
    raw=("action_cost_raw = (actions * actions).mean(dim=-1)",),
    p_include=0.6,
)
JOINT_VELOCITY = TermDef(
    name="joint_velocity",
    doc="mean squared joint velocity: no needless flailing",
    inputs=("dof_vel",),
    sense="cost",
    transforms=(T("linear", 0.002, (0.0005, 0.01)), T("exp", 0.1, (0.02, 0.3), 20.0, (5.0, 80.0))),
    raw=("joint_velocity_raw = (dof_vel * dof_vel).mean(dim=-1)",),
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
            raw=("progress_raw = (potentials - prev_potentials).float()",),
            group="task",
        ),
        TermDef(
            name="forward_velocity",
            doc="torso velocity along the horizontal direction to the target, m/s",
            inputs=("velocity", "torso_position", "targets"),
            sense="gain",
            transforms=(T("linear", 1.0, (0.5, 2.0)), T("tanh", 2.0, (1.0, 4.0), 3.0, (1.0, 6.0))),
            raw=(
                "forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]",
                "forward_velocity_dir = forward_velocity_dir / torch.norm("
                "forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)",
                "forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)",
            ),
            group="task",
            shapes=_need("vec3", "velocity", "torso_position", "targets"),
        ),
        TermDef(
            name="heading",
            doc="alignment of the torso's forward axis with the direction to the target",
            inputs=("heading_proj",),
            sense="alignment",
            transforms=(T("linear", 0.5, (0.1, 1.0)), T("exp", 0.5, (0.1, 1.0), 0.3, (0.1, 1.0))),
            raw=("heading_raw = heading_proj",),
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
            raw=("upright_raw = up_proj",),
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
            raw=("height_raw = torso_position[:, 2]",),
            shapes=_need("vec3", "torso_position"),
            p_include=0.3,
        ),
        TermDef(
            name="alive",
            doc="a bonus for every step the robot keeps going",
            inputs=("torso_position",),
            sense="constant",
            transforms=(T("linear", 0.5, (0.1, 1.0)),),
            raw=("alive_raw = torch.ones_like(torso_position[:, 0])",),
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
            raw=("energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)",),
            p_include=0.6,
        ),
        ACTION_COST,
        TermDef(
            name="joint_limit",
            doc="fraction of joints within 2% of a limit",
            inputs=("dof_pos", "dof_limits_lower", "dof_limits_upper"),
            sense="cost",
            transforms=(T("linear", 0.2, (0.05, 1.0)),),
            raw=(
                "joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)",
                "joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0",
                "joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)",
            ),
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
            raw=("spin_raw = torch.norm(ang_velocity, p=2, dim=-1)",),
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
            raw=("rotation_distance_raw = rotation_angle(object_rot, goal_rot)",),
            helpers=("rotation_angle",),
            group="task",
            shapes=_need("quat", "object_rot", "goal_rot"),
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
            raw=("position_distance_raw = torch.norm(object_pos - goal_pos, p=2, dim=-1)",),
            p_include=0.7,
            shapes=_need("vec3", "object_pos", "goal_pos"),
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
            raw=(
                "fingertip_distance_tips = fingertip_pos.reshape([fingertip_pos.shape[0], -1, 3])",
                "fingertip_distance_raw = torch.norm("
                "fingertip_distance_tips - object_pos.unsqueeze(1), p=2, dim=-1).mean(dim=-1)",
            ),
            p_include=0.5,
            shapes=_need("vec3", "object_pos") + _need("points3", "fingertip_pos"),
        ),
        ACTION_COST,
        TermDef(
            name="object_speed",
            doc="linear speed of the object, m/s (keeps it from being thrown)",
            inputs=("object_linvel",),
            sense="cost",
            transforms=(T("linear", 0.5, (0.1, 2.0)), T("exp", 0.2, (0.05, 0.5), 0.2, (0.05, 1.0))),
            raw=("object_speed_raw = torch.norm(object_linvel, p=2, dim=-1)",),
            p_include=0.3,
        ),
        JOINT_VELOCITY,
        TermDef(
            name="success",
            doc="bonus while the orientation is within the threshold of the goal",
            inputs=("object_rot", "goal_rot"),
            sense="distance",
            transforms=(T("below", 5.0, (1.0, 20.0), 0.1, (0.05, 0.4)),),
            raw=("success_raw = rotation_angle(object_rot, goal_rot)",),
            helpers=("rotation_angle",),
            p_include=0.6,
            shapes=_need("quat", "object_rot", "goal_rot"),
        ),
    ),
)

# -- franka cabinet --------------------------------------------------------------------------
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
            raw=("drawer_opening_raw = {cabinet_dof_pos}",),
            group="task",
            shapes=_need("scalar_or_vector", "cabinet_dof_pos"),
            last_of=("cabinet_dof_pos",),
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
            raw=(
                "handle_distance_raw = torch.norm(franka_grasp_pos - drawer_grasp_pos, p=2, dim=-1)",
            ),
            p_include=0.8,
            shapes=_need("vec3", "franka_grasp_pos", "drawer_grasp_pos"),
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
            raw=(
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
            p_include=0.6,
            shapes=_need("quat", "franka_grasp_rot", "drawer_grasp_rot"),
        ),
        TermDef(
            name="fingers_around_handle",
            doc="1 when the left finger is above and the right finger below the handle",
            inputs=("franka_lfinger_pos", "franka_rfinger_pos", "drawer_grasp_pos"),
            sense="gain",
            transforms=(T("linear", 0.25, (0.1, 1.0)),),
            raw=(
                "fingers_around_handle_raw = ((franka_lfinger_pos[:, 2] > drawer_grasp_pos[:, 2])"
                " & (franka_rfinger_pos[:, 2] < drawer_grasp_pos[:, 2])).float()",
            ),
            p_include=0.5,
            shapes=_need("vec3", "franka_lfinger_pos", "franka_rfinger_pos", "drawer_grasp_pos"),
        ),
        TermDef(
            name="open_bonus",
            doc="bonus while the drawer is open beyond the threshold, m",
            inputs=("cabinet_dof_pos",),
            sense="gain",
            transforms=(T("above", 1.0, (0.5, 3.0), 0.2, (0.05, 0.35)),),
            raw=("open_bonus_raw = {cabinet_dof_pos}",),
            p_include=0.4,
            shapes=_need("scalar_or_vector", "cabinet_dof_pos"),
            last_of=("cabinet_dof_pos",),
        ),
        ACTION_COST,
        JOINT_VELOCITY,
    ),
)

#: the families, in detection order
FAMILIES: tuple[Family, ...] = (HAND, FRANKA_CABINET, LOCOMOTION)

#: helper functions the raw code may call, by name (TorchScript-compatible source)
HELPERS: Mapping[str, str] = MappingProxyType(
    {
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
)
#: helpers a helper calls
HELPER_DEPS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {"rotation_angle": ("quat_conjugate", "quat_mul")}
)

