"""Ant and Humanoid: run forward (towards a far target) as fast as possible.

Both follow IsaacGymEnvs' ``Ant``/``Humanoid`` tasks (observation layout, potentials, reset,
human reward). Each task has two robots (:attr:`LocomotionTask.models`, chosen with the
``model`` parameter):

* ``"isaac"`` (default): roska's own IsaacGym-like MJCF (``envs_assets/isaac_ant.xml``,
  ``envs_assets/isaac_humanoid.xml``), written from the facts of IsaacGymEnvs' ``nv_ant.xml`` and
  ``nv_humanoid.xml``; stepped at about IsaacGym's 1/60 s per env step. Table 4's sizes: ant
  60/8, humanoid 108/21.
* ``"gymnasium"``: Gymnasium's ``ant.xml``/``humanoid.xml`` from the installed package (ant
  60/8, humanoid 92/17: Gymnasium's humanoid has no ankles), stepped as Gymnasium does.

Each foot gets a force/torque sensor pair (added with ``mujoco.MjSpec``), IsaacGym's
``vec_sensor_tensor``.
"""

from __future__ import annotations

import dataclasses
import functools
import textwrap
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import mujoco
import numpy as np
import torch

from roska.envs.assets import gymnasium_asset, roska_asset
from roska.envs.base import (
    BatchedTask,
    Field,
    actuated_dof_maps,
    field_lines,
    with_overrides,
)
from roska.envs.torch_utils import quat_rotate_many

__all__ = [
    "AntTask",
    "HumanoidTask",
    "LOCOMOTION_FIELDS",
    "LocomotionModel",
    "LocomotionParams",
    "LocomotionTask",
    "gymnasium_asset",
]


# -- robots -----------------------------------------------------------------------------------
def named_bodies(*names: str) -> Callable[[mujoco.MjSpec], list[str]]:
    """A ``feet`` rule: these bodies, in this order."""

    def feet(spec: mujoco.MjSpec) -> list[str]:
        return list(names)

    return feet


def leaf_bodies(spec: mujoco.MjSpec) -> list[str]:
    """A ``feet`` rule: the leaves of the kinematic tree in tree order, named ``foot_<i>`` if
    unnamed (Gymnasium's ant leaves its foot bodies unnamed)."""
    parents = {b.parent.name for b in spec.bodies if b.parent is not None}
    leaves = [b for b in spec.bodies if b.name not in parents and b.name != "world"]
    for i, b in enumerate(leaves):
        if not b.name:
            b.name = f"foot_{i}"
    return [b.name for b in leaves]


@dataclasses.dataclass(frozen=True)
class LocomotionModel:
    """One robot a locomotion task can run on.

    Attributes:
        asset: returns the MJCF file's path.
        feet: picks the bodies that get a force/torque sensor, in the sensors' order.
        frame_skip: physics steps per env step (the default of the ``frame_skip`` argument).
        summary: the robot in a few words, for the source text.
    """

    asset: Callable[[], str]
    feet: Callable[[mujoco.MjSpec], list[str]]
    frame_skip: int
    summary: str


@dataclasses.dataclass(frozen=True)
class LocomotionParams:
    """A locomotion task's parameters (constructor keyword arguments; IsaacGymEnvs' names).

    Attributes:
        model: the robot, a key of the task's :attr:`LocomotionTask.models`.
        termination_height: the episode ends when the torso is lower (m).
        reset_noise_scale: half-width of the uniform noise on joint angles at reset (rad);
            joint velocities are uniform in +-0.1 rad/s.
        heading_weight, up_weight, actions_cost_scale, energy_cost_scale,
        joints_at_limit_cost_scale, death_cost, alive_reward_scale: human-reward weights.
        dof_vel_scale, contact_force_scale, angular_velocity_scale: observation scales.
    """

    model: str = "isaac"
    termination_height: float = 0.31
    reset_noise_scale: float = 0.2
    heading_weight: float = 0.5
    up_weight: float = 0.1
    actions_cost_scale: float = 0.005
    energy_cost_scale: float = 0.05
    joints_at_limit_cost_scale: float = 0.1
    death_cost: float = -2.0
    alive_reward_scale: float = 0.5
    dof_vel_scale: float = 0.2
    contact_force_scale: float = 0.1
    angular_velocity_scale: float = 1.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.type in ("float", float):  # YAML may give ints: store floats
                object.__setattr__(self, f.name, float(getattr(self, f.name)))
        if self.reset_noise_scale < 0:
            raise ValueError(f"reset_noise_scale must be >= 0, got {self.reset_noise_scale}")


# -- reward-input fields (sizes: D DOFs, F feet, S = 6 F sensor values, O observation) ---------
LOCOMOTION_FIELDS: tuple[Field, ...] = (
    Field("root_states", (13,), "torso pos (0:3), quat xyzw (3:7), lin vel (7:10), ang vel (10:13), world frame"),
    Field("torso_position", (3,), "= root_states[:, 0:3]"),
    Field("torso_rotation", (4,), "= root_states[:, 3:7]"),
    Field("velocity", (3,), "= root_states[:, 7:10], m/s"),
    Field("ang_velocity", (3,), "= root_states[:, 10:13], rad/s"),
    Field("targets", (3,), "walk target (1000, 0, 0)"),
    Field(
        "potentials", (), "-||(targets - torso_position) * (1, 1, 0)|| / dt, this step", dtype=torch.float64
    ),
    Field("prev_potentials", (), "the same, previous step", dtype=torch.float64),
    Field("up_vec", (3,), "torso's up axis in the world frame"),
    Field("heading_vec", (3,), "torso's forward axis in the world frame"),
    Field("up_proj", (), "up_vec[:, 2]"),
    Field("heading_proj", (), "cosine between heading_vec and the direction to the target"),
    Field("vel_loc", (3,), "torso linear velocity in the torso frame"),
    Field("angvel_loc", (3,), "torso angular velocity in the torso frame"),
    Field("dof_pos", ("D",), "joint angles, rad"),
    Field("dof_vel", ("D",), "joint velocities, rad/s"),
    Field("dof_force", ("D",), "actuator torques applied at the joints, N m"),
    Field("dof_limits_lower", ("D",), "joint lower limits, rad", batched=False),
    Field("dof_limits_upper", ("D",), "joint upper limits, rad", batched=False),
    Field("motor_efforts", ("D",), "maximum torque of each joint's motor, N m", batched=False),
    Field("sensor_force_torques", ("S",), "force (3) and torque (3) at each of the {F} feet, foot frame"),
    Field("actions", ("D",), "this step's actions in [-1, 1] (torque = action * motor_efforts)"),
    Field("progress_buf", (), "steps since the episode began", dtype=torch.int64),
    Field("obs_buf", ("O",), "the observation below"),
    Field("dt", (), "seconds per env step", kind="float"),
)

LOCOMOTION_SOURCE = '''\
# {task}: {summary}.
# A {nbody}-body MuJoCo model with {D} actuated hinge joints, {N} copies simulated at once.
# Quaternions are (x, y, z, w) as in IsaacGym. Frames: world z is up; the robot should move
# towards self.targets, which lies far ahead along +x. One env step lasts self.dt seconds.
# Joint (DOF) order of dof_pos, dof_vel, dof_force, the limits, motor_efforts and actions:
{dof_names}
# Feet, in the order of sensor_force_torques: {feet}
# Attributes a reward function may take as arguments (N = number of copies, D = {D} DOFs):
{fields}

def compute_observations(self):
    to_target = self.targets - self.torso_position
    to_target[:, 2] = 0.0
    self.prev_potentials = self.potentials.clone()
    self.potentials = -torch.norm(to_target, p=2, dim=-1) / self.dt
    self.up_vec = quat_rotate(self.torso_rotation, [0, 0, 1])
    self.heading_vec = quat_rotate(self.torso_rotation, [1, 0, 0])
    self.up_proj = self.up_vec[:, 2]
    self.heading_proj = (self.heading_vec * normalize(to_target)).sum(-1)
    self.vel_loc = quat_rotate_inverse(self.torso_rotation, self.velocity)
    self.angvel_loc = quat_rotate_inverse(self.torso_rotation, self.ang_velocity)
    roll, pitch, yaw = get_euler_xyz(self.torso_rotation)
    angle_to_target = atan2(to_target[:, 1], to_target[:, 0]) - yaw
    dof_pos_scaled = 2 * (self.dof_pos - self.dof_limits_lower) / (self.dof_limits_upper - self.dof_limits_lower) - 1
    self.obs_buf = torch.cat((self.torso_position[:, 2:3], self.vel_loc,
                              self.angvel_loc * {ang_scale}, wrap(yaw), wrap(roll), wrap(angle_to_target),
                              self.up_proj, self.heading_proj, dof_pos_scaled,
                              self.dof_vel * {dof_vel_scale},{force_obs}
                              self.sensor_force_torques * {contact_scale}, self.actions), dim=-1)
    # An episode ends when torso_position[:, 2] < {term_h} (a fall) or after {T} steps.
'''


class LocomotionTask(BatchedTask):
    """Shared machinery of Ant and Humanoid (IsaacGymEnvs' ``compute_*_observations``).

    Args:
        num_envs, seed, max_episode_steps, nthread: see :class:`BatchedTask`.
        frame_skip: physics steps per env step; ``None``: the robot's own (``models``).
        **params: overrides of the task's :attr:`defaults` (:class:`LocomotionParams`), e.g.
            ``model="gymnasium"``; an unknown name is a ``TypeError`` that names it.
    """

    #: the robots this task runs on, by ``model`` name
    models: ClassVar[Mapping[str, LocomotionModel]] = {}
    #: the task's parameters when not overridden (IsaacGymEnvs' ``cfg/task/*.yaml`` values)
    defaults: ClassVar[LocomotionParams] = LocomotionParams()
    fields: ClassVar[tuple[Field, ...]] = LOCOMOTION_FIELDS
    #: the humanoid's observation includes the joint torques
    include_dof_force_obs: ClassVar[bool] = False
    #: ``[N]`` float64, ``-distance to the target / dt`` this step and the previous one
    potentials: torch.Tensor
    prev_potentials: torch.Tensor

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int | None = None,
        max_episode_steps: int = 1000,
        nthread: int = 2,
        **params: Any,
    ) -> None:
        self.params = with_overrides(self.name, self.defaults, params)
        if self.params.model not in self.models:
            raise ValueError(
                f"{self.name}: model must be one of {sorted(self.models)}, got {self.params.model!r}"
            )
        self.robot = self.models[self.params.model]
        if frame_skip is None:
            frame_skip = self.robot.frame_skip
        super().__init__(num_envs, seed, frame_skip, max_episode_steps, nthread)
        m = self.model
        self._qadr, self._dadr, self._act_of_dof = actuated_dof_maps(m)
        self.D = len(self._qadr)
        self._qadr_t = torch.from_numpy(self._qadr)
        self._dadr_t = torch.from_numpy(self._dadr)
        joints = m.actuator_trnid[self._act_of_dof, 0]
        self.dof_names = [m.joint(int(j)).name for j in joints]
        self.dof_limits_lower = torch.tensor(m.jnt_range[joints, 0], dtype=torch.float32)
        self.dof_limits_upper = torch.tensor(m.jnt_range[joints, 1], dtype=torch.float32)
        cr = m.actuator_ctrlrange[self._act_of_dof]
        self._ctrl_mid = ((cr[:, 0] + cr[:, 1]) / 2).astype(np.float64)
        self._ctrl_half = ((cr[:, 1] - cr[:, 0]) / 2).astype(np.float64)
        self.motor_efforts = torch.tensor(
            m.actuator_gear[self._act_of_dof, 0] * self._ctrl_half, dtype=torch.float32
        )
        self._init_reset_pose()
        self._ctrl_buf = np.zeros((self.num_envs, m.nu), dtype=np.float64)
        self._qfrc = self.batch.bind("qfrc_actuator")
        self._sensordata = self.batch.bind("sensordata")
        self.num_feet = len(self.feet)
        self.targets = torch.tensor([1000.0, 0.0, 0.0]).repeat(self.num_envs, 1)
        # potentials are float64: at 1000 m from the target, float32 potentials (distance / dt)
        # would quantise the per-step progress to ~0.008 m/s on the humanoid.
        self._init_fields()
        self.reset()

    @property
    def termination_height(self) -> float:
        """The torso height below which an episode ends (m)."""
        return self.params.termination_height

    # -- model -------------------------------------------------------------------------------
    def build_model(self) -> mujoco.MjModel:
        spec = mujoco.MjSpec.from_file(self.robot.asset())
        self.feet = self.robot.feet(spec)
        for i, body_name in enumerate(self.feet):
            site = spec.body(body_name).add_site(name=f"roska_foot_{i}", size=[0.01, 0.01, 0.01])
            site.group = 5  # invisible in renders
            for kind, sensor in (("force", mujoco.mjtSensor.mjSENS_FORCE), ("torque", mujoco.mjtSensor.mjSENS_TORQUE)):
                spec.add_sensor(
                    name=f"roska_foot_{kind}_{i}",
                    type=sensor,
                    objtype=mujoco.mjtObj.mjOBJ_SITE,
                    objname=site.name,
                )
        return spec.compile()

    @property
    def action_dim(self) -> int:
        return self.D

    @property
    def observation_dim(self) -> int:
        force = self.D if self.include_dof_force_obs else 0
        return 12 + 3 * self.D + force + 6 * len(self.feet)

    def field_sizes(self) -> dict[str, int]:
        return {"D": self.D, "F": self.num_feet, "S": 6 * self.num_feet, "O": self.observation_dim}

    def source_text(self) -> str:
        p = self.params
        force_obs = (
            f"\n                              self.dof_force * {p.contact_force_scale},"
            if self.include_dof_force_obs
            else ""
        )
        return LOCOMOTION_SOURCE.format(
            task=self.name,
            summary=self.robot.summary,
            nbody=self.model.nbody - 1,
            D=self.D,
            N="N",
            dof_names=textwrap.fill(
                " ".join(self.dof_names), width=96, initial_indent="#   ", subsequent_indent="#   "
            ),
            feet=" ".join(self.feet),
            fields=field_lines(self.reward_state_spec),
            ang_scale=p.angular_velocity_scale,
            dof_vel_scale=p.dof_vel_scale,
            contact_scale=p.contact_force_scale,
            force_obs=force_obs,
            term_h=p.termination_height,
            T=self.max_episode_steps,
        )

    # -- dynamics ----------------------------------------------------------------------------
    def _init_reset_pose(self) -> None:
        # IsaacGym's reset: the default pose clamped into the joint limits, uniform noise of
        # +-reset_noise_scale, clamped again. A default at a limit (the ant's ankles: 0 lies
        # outside 30..100 deg) would then sit pinned at that limit in half of the copies, so the
        # default is clamped at least the noise half-width inside; a joint whose range is under
        # twice that width gets its midpoint and the noise narrowed to its half-range.
        lo = self.dof_limits_lower.numpy().astype(np.float64)
        hi = self.dof_limits_upper.numpy().astype(np.float64)
        half = np.minimum(self.params.reset_noise_scale, (hi - lo) / 2)
        self._reset_half = half
        self._reset_center = np.clip(self.model.qpos0[self._qadr], lo + half, hi - half)
        self._reset_lo, self._reset_hi = lo, hi

    def _reset_state(self, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        # The root starts at the model's pose; joint velocities are uniform in +-0.1 (IsaacGym).
        for i, rng in zip(ids, rngs, strict=True):
            q = self._reset_center + rng.uniform(-self._reset_half, self._reset_half)
            self._qpos[i, self._qadr] = np.clip(q, self._reset_lo, self._reset_hi)
            self._qvel[i, self._dadr] = rng.uniform(-0.1, 0.1, self.D)
        self._ctrl[ids] = 0.0

    def _apply_actions(self, actions: torch.Tensor) -> None:
        self.actions = actions
        a = actions.numpy().astype(np.float64)
        self._ctrl_buf[:, self._act_of_dof] = self._ctrl_mid + self._ctrl_half * a
        self._ctrl[:] = self._ctrl_buf

    def _compute(self, ids: torch.Tensor | None) -> None:
        # The arithmetic of IsaacGymEnvs' compute_*_observations (the source text), operation for
        # operation, so every value is the same bit for bit. The exactly rounded ones (+, -, *,
        # /, copies, casts) run in numpy, which costs a fraction of a torch call at these sizes;
        # the others (cross products, sums, norms, atan2, sin, cos, %) stay torch's, on tensors
        # of the same layouts. Every field is a new tensor each step (callers keep them).
        p = self.params
        n = self.num_envs
        qpos, qvel = self._qpos, self._qvel
        root = np.empty((n, 13), np.float32)
        root[:, 0:3] = qpos[:, 0:3]
        root[:, 3:6] = qpos[:, 4:7]  # MuJoCo's (w, x, y, z) as (x, y, z, w)
        root[:, 6] = qpos[:, 3]
        root[:, 7:10] = qvel[:, 0:3]
        quat = root[:, 3:7]
        # MuJoCo's free joint gives the angular velocity in the body frame; IsaacGym's root
        # state holds it in the world frame. The up and forward axes are rotated with it.
        vecs = np.empty((3, n, 3), np.float32)
        vecs[0] = qvel[:, 3:6]
        vecs[1:] = _AXES
        rotated = quat_rotate_many(quat, vecs)
        root[:, 10:13] = rotated[0]
        local = quat_rotate_many(quat, np.stack((root[:, 7:10], root[:, 10:13])), inverse=True)
        # Everything is recomputed from the raw MuJoCo arrays (copies not being reset are
        # unchanged since their last step, so they get the same values); only the potentials and
        # the actions carry history.
        r = self.root_states = torch.from_numpy(root)
        self.torso_position = r[:, 0:3]
        self.torso_rotation = r[:, 3:7]
        self.velocity = r[:, 7:10]
        self.ang_velocity = r[:, 10:13]
        dof_pos = qpos[:, self._qadr].astype(np.float32, order="C")
        dof_vel = qvel[:, self._dadr].astype(np.float32, order="C")
        self.dof_pos = torch.from_numpy(dof_pos)
        self.dof_vel = torch.from_numpy(dof_vel)
        # (torch's cast of numpy's fancy index, whose layout (column-major) it keeps, as before)
        self.dof_force = torch.from_numpy(self._qfrc[:, self._dadr]).float()
        dof_force = self.dof_force.numpy()
        sensors = self._sensordata[:, : 6 * self.num_feet].astype(np.float32, order="C")
        self.sensor_force_torques = torch.from_numpy(sensors)
        if ids is not None:
            self.actions = self.actions.clone()
            self.actions[ids] = 0.0
        to_target64 = self.targets.numpy().astype(np.float64) - qpos[:, 0:3]
        to_target64[:, 2] = 0.0
        to_target = to_target64.astype(np.float32)
        to_target_t = torch.from_numpy(to_target)
        distance = torch.linalg.vector_norm(torch.from_numpy(to_target64), 2, -1).numpy()
        potentials = torch.from_numpy(-distance / self.dt)
        if ids is None:
            self.prev_potentials = self.potentials
            self.potentials = potentials
        else:  # a reset copy starts with no progress: prev == current
            self.potentials = self.potentials.clone()
            self.potentials[ids] = potentials[ids]
            self.prev_potentials = self.prev_potentials.clone()
            self.prev_potentials[ids] = potentials[ids]
        rotated_t = torch.from_numpy(rotated)
        self.up_vec = rotated_t[1]
        self.heading_vec = rotated_t[2]
        self.up_proj = self.up_vec[:, 2]
        target_norm = torch.linalg.vector_norm(to_target_t, 2, -1, keepdim=True).numpy()
        target_dirs = to_target / np.maximum(target_norm, 1e-9)
        self.heading_proj = torch.from_numpy(rotated[2] * target_dirs).sum(-1)
        local_t = torch.from_numpy(local)
        self.vel_loc = local_t[0]
        self.angvel_loc = local_t[1]
        roll, yaw = _roll_yaw(quat)
        angle_to_target = torch.atan2(to_target_t[:, 1], to_target_t[:, 0]).numpy() - yaw.numpy()
        lower, upper = self.dof_limits_lower.numpy(), self.dof_limits_upper.numpy()
        obs = np.empty((n, self.observation_dim), np.float32)
        obs[:, 0] = root[:, 2]
        obs[:, 1:4] = local[0]
        np.multiply(local[1], np.float32(p.angular_velocity_scale), out=obs[:, 4:7])
        obs[:, 7] = _wrap(yaw)
        obs[:, 8] = _wrap(roll)
        obs[:, 9] = _wrap(torch.from_numpy(angle_to_target))
        obs[:, 10] = rotated[1, :, 2]
        obs[:, 11] = self.heading_proj.numpy()
        D = self.D
        np.divide(2.0 * dof_pos - upper - lower, upper - lower, out=obs[:, 12 : 12 + D])
        np.multiply(dof_vel, np.float32(p.dof_vel_scale), out=obs[:, 12 + D : 12 + 2 * D])
        k = 12 + 2 * D
        if self.include_dof_force_obs:
            np.multiply(dof_force, np.float32(p.contact_force_scale), out=obs[:, k : k + D])
            k += D
        S = sensors.shape[1]
        np.multiply(sensors, np.float32(p.contact_force_scale), out=obs[:, k : k + S])
        obs[:, k + S :] = self.actions.numpy()
        self.obs_buf = torch.from_numpy(obs)

    def _observation(self) -> torch.Tensor:
        return self.obs_buf

    def _task_score(self) -> torch.Tensor:
        # The paper's F = cur_dist - prev_dist travelled towards the target, per second:
        # (prev_distance - distance) / dt == potentials - prev_potentials (Eureka's fitness).
        return torch.from_numpy(
            (self.potentials.numpy() - self.prev_potentials.numpy()).astype(np.float32)
        )

    def _terminated(self) -> torch.Tensor:
        return torch.from_numpy(self.torso_position.numpy()[:, 2] < self.params.termination_height)


#: the torso's up (z) and forward (x) axes in its own frame, rotated to the world each step
_AXES = np.array([[[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]]], np.float32)
_AXES.flags.writeable = False


def _roll_yaw(q: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """Roll and yaw ``[N]`` of :func:`~roska.envs.torch_utils.euler_xyz` for xyzw ``q [N, 4]``
    (float32): the same operations (pitch, which the observation does not use, is left out)."""
    qx, qy, qz, qw = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    sq = q * q
    x2, y2, z2, w2 = sq[:, 0], sq[:, 1], sq[:, 2], sq[:, 3]
    roll = torch.atan2(
        torch.from_numpy(2.0 * (qw * qx + qy * qz)), torch.from_numpy(w2 - x2 - y2 + z2)
    )
    yaw = torch.atan2(
        torch.from_numpy(2.0 * (qw * qz + qx * qy)), torch.from_numpy(w2 + x2 - y2 - z2)
    )
    two_pi = 2.0 * torch.pi
    return roll % two_pi, yaw % two_pi


def _wrap(x: torch.Tensor) -> np.ndarray:
    """:func:`~roska.envs.torch_utils.normalize_angle` (wraps to ``(-pi, pi]``), eager."""
    return torch.atan2(torch.sin(x), torch.cos(x)).numpy()


def _state(task: LocomotionTask, state: Mapping[str, Any] | None) -> Mapping[str, Any]:
    """``state`` (default: the task's), each tensor readable by numpy: the human reward is
    computed in numpy, so a tensor that requires grad or lives on another device is read as a
    detached CPU copy (the reward carries no gradient)."""
    if state is None:
        return task.reward_state
    return {k: v.detach().cpu() if isinstance(v, torch.Tensor)
            and (v.requires_grad or not v.is_cpu) else v for k, v in state.items()}


def _heading_up(
    s: Mapping[str, Any], heading_weight: float, up_weight: float
) -> tuple[np.ndarray, np.ndarray]:
    heading_proj = s["heading_proj"].numpy()
    one = heading_proj.dtype.type
    heading = np.where(
        heading_proj > 0.8, one(heading_weight), heading_weight * heading_proj / 0.8
    )
    up = np.where(s["up_proj"].numpy() > 0.93, one(up_weight), one(0.0))
    return heading, up


def _row_sum(x: np.ndarray) -> np.ndarray:
    """``x.sum(-1)`` as torch sums (its own order of additions), for ``x [N, D]``."""
    return torch.from_numpy(x).sum(-1).numpy()


def _locomotion_reward(
    s: Mapping[str, Any], p: LocomotionParams, costs: Mapping[str, np.ndarray]
) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """The terms both rewards share, then ``costs``; the total, or ``death_cost`` if fallen.

    In numpy where the operations are exactly rounded (the same values as torch's), the sums
    in torch: the values of the torch code this replaced, bit for bit.
    """
    heading, up = _heading_up(s, p.heading_weight, p.up_weight)
    actions = s["actions"].numpy()
    parts = {
        "progress_reward": (s["potentials"].numpy() - s["prev_potentials"].numpy()).astype(
            np.float32
        ),
        "alive_reward": np.full_like(heading, p.alive_reward_scale),
        "up_reward": up,
        "heading_reward": heading,
        "actions_cost": -p.actions_cost_scale * _row_sum(actions * actions),
        **costs,
    }
    total = torch.from_numpy(np.stack(list(parts.values()))).sum(0).numpy()
    fallen = s["torso_position"].numpy()[:, 2] < p.termination_height
    total = np.where(fallen, total.dtype.type(p.death_cost), total)
    return torch.from_numpy(total), {k: torch.from_numpy(v) for k, v in parts.items()}


class AntTask(LocomotionTask):
    """Four-legged ant: 8 DOFs, observation 60 (Table 4: 60, 8) on either robot.

    ``model="isaac"``: ``envs_assets/isaac_ant.xml`` (gear 15, 3 x 0.00555 s per env step);
    ``model="gymnasium"``: Gymnasium's ``ant.xml`` (gear 150, 5 x 0.01 s).
    """

    name = "ant"
    description = "To make the ant run forward as fast as possible"
    models = {
        "isaac": LocomotionModel(
            asset=functools.partial(roska_asset, "isaac_ant.xml"),
            feet=named_bodies("foot_1", "foot_2", "foot_3", "foot_4"),
            frame_skip=3,
            summary="an IsaacGym-like ant (a torso sphere, four two-segment legs, motors of 15 N m)",
        ),
        "gymnasium": LocomotionModel(
            asset=functools.partial(gymnasium_asset, "ant.xml"),
            feet=leaf_bodies,
            frame_skip=5,
            summary="Gymnasium's ant (a torso sphere, four two-segment legs, motors of 150 N m)",
        ),
    }
    defaults = LocomotionParams()

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """IsaacGymEnvs' ``compute_ant_reward``, term by term.

        Terms are signed contributions: ``total = sum(terms)``, except for a fallen copy
        (torso below ``termination_height``), whose total is ``death_cost``. As there, only
        joints near their upper limit (scaled position > 0.99) count as at a limit.
        """
        p = self.params
        s = _state(self, state)
        actions, dof_vel = s["actions"].numpy(), s["dof_vel"].numpy()
        lower, upper = s["dof_limits_lower"].numpy(), s["dof_limits_upper"].numpy()
        dof_pos_scaled = (2.0 * s["dof_pos"].numpy() - upper - lower) / (upper - lower)
        at_limit = (dof_pos_scaled > 0.99).astype(np.float32)
        return _locomotion_reward(
            s,
            p,
            {
                "electricity_cost": -p.energy_cost_scale
                * _row_sum(np.abs(actions * dof_vel * p.dof_vel_scale)),
                "dof_at_limit_cost": -p.joints_at_limit_cost_scale * _row_sum(at_limit),
            },
        )


class HumanoidTask(LocomotionTask):
    """Humanoid: 21 DOFs and observation 108 (Table 4) on the IsaacGym-like robot (default),
    17 and 92 on Gymnasium's (no ankles).

    ``model="isaac"``: ``envs_assets/isaac_humanoid.xml`` (3 x 0.00555 s per env step);
    ``model="gymnasium"``: Gymnasium's ``humanoid.xml`` (5 x 0.003 s).
    """

    name = "humanoid"
    description = "To make the humanoid run as fast as possible"
    models = {
        "isaac": LocomotionModel(
            asset=functools.partial(roska_asset, "isaac_humanoid.xml"),
            feet=named_bodies("right_foot", "left_foot"),
            frame_skip=3,
            summary="an IsaacGym-like humanoid (capsule limbs, two-capsule feet on 2-DOF ankles)",
        ),
        "gymnasium": LocomotionModel(
            asset=functools.partial(gymnasium_asset, "humanoid.xml"),
            feet=named_bodies("right_foot", "left_foot"),
            frame_skip=5,
            summary="Gymnasium's humanoid (capsule limbs, sphere feet without ankle joints)",
        ),
    }
    defaults = LocomotionParams(
        termination_height=0.8,
        actions_cost_scale=0.01,
        joints_at_limit_cost_scale=0.25,
        death_cost=-1.0,
        alive_reward_scale=2.0,
        dof_vel_scale=0.1,
        contact_force_scale=0.01,
        angular_velocity_scale=0.25,
    )
    include_dof_force_obs = True

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """IsaacGymEnvs' ``compute_humanoid_reward``, term by term.

        Joint-limit and electricity costs are weighted by each motor's share of the largest
        motor effort, as there. ``total = sum(terms)``, or ``death_cost`` for a fallen copy.
        """
        p = self.params
        s = _state(self, state)
        actions, dof_vel = s["actions"].numpy(), s["dof_vel"].numpy()
        efforts = s["motor_efforts"].numpy()
        ratio = efforts / efforts.max()
        lower, upper = s["dof_limits_lower"].numpy(), s["dof_limits_upper"].numpy()
        dof_pos_scaled = (2.0 * s["dof_pos"].numpy() - upper - lower) / (upper - lower)
        scaled_cost = p.joints_at_limit_cost_scale * (np.abs(dof_pos_scaled) - 0.98) / 0.02
        at_limit = (np.abs(dof_pos_scaled) > 0.98).astype(np.float32)
        return _locomotion_reward(
            s,
            p,
            {
                "electricity_cost": -p.energy_cost_scale
                * _row_sum(np.abs(actions * dof_vel * p.dof_vel_scale) * ratio),
                "dof_at_limit_cost": -_row_sum(at_limit * scaled_cost * ratio),
            },
        )
