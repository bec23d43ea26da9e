"""Ant and Humanoid: run forward (towards a far target) as fast as possible.

Both follow IsaacGymEnvs' ``Ant``/``Humanoid`` tasks (observation layout, potentials, human reward)
on Gymnasium's MJCF models, loaded from the installed ``gymnasium`` package. Each foot gets a
force/torque sensor pair (added with ``mujoco.MjSpec``), IsaacGym's ``vec_sensor_tensor``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium
import mujoco
import numpy as np
import torch

from roska.envs.base import BatchedTask, FieldSpec, actuated_dof_maps
from roska.envs.torch_utils import (
    euler_xyz,
    normalize_angle,
    quat_rotate,
    quat_rotate_inverse,
    unscale,
    wxyz_to_xyzw,
)


def gymnasium_asset(filename: str) -> str:
    """Path of an MJCF file shipped in the installed ``gymnasium`` package."""
    path = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", filename)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: install gymnasium[mujoco] >= 1.4")
    return path


LOCOMOTION_SOURCE = '''\
# {task}: a {nbody}-body MuJoCo model with {D} actuated hinge joints, {N} copies simulated at once.
# Quaternions are (x, y, z, w) as in IsaacGym. Frames: world z is up; the robot should move
# towards self.targets, which lies far ahead along +x. One env step lasts self.dt seconds.
# Attributes a reward function may take as arguments (N = number of copies, D = {D} DOFs):
#   self.root_states        # [N, 13] torso pos (0:3), quat xyzw (3:7), lin vel (7:10), ang vel (10:13), world frame
#   self.torso_position     # [N, 3]  = root_states[:, 0:3]
#   self.torso_rotation     # [N, 4]  = root_states[:, 3:7]
#   self.velocity           # [N, 3]  = root_states[:, 7:10], m/s
#   self.ang_velocity       # [N, 3]  = root_states[:, 10:13], rad/s
#   self.targets            # [N, 3]  walk target (1000, 0, 0)
#   self.potentials         # [N]     -||(targets - torso_position) * (1, 1, 0)|| / dt, this step (float64)
#   self.prev_potentials    # [N]     the same, previous step (float64)
#   self.up_vec             # [N, 3]  torso's up axis in the world frame
#   self.heading_vec        # [N, 3]  torso's forward axis in the world frame
#   self.up_proj            # [N]     up_vec[:, 2]
#   self.heading_proj       # [N]     cosine between heading_vec and the direction to the target
#   self.vel_loc            # [N, 3]  torso linear velocity in the torso frame
#   self.angvel_loc         # [N, 3]  torso angular velocity in the torso frame
#   self.dof_pos            # [N, {D}]  joint angles, rad
#   self.dof_vel            # [N, {D}]  joint velocities, rad/s
#   self.dof_force          # [N, {D}]  actuator torques applied at the joints
#   self.dof_limits_lower   # [{D}]     joint lower limits
#   self.dof_limits_upper   # [{D}]     joint upper limits
#   self.motor_efforts      # [{D}]     maximum torque of each joint's motor
#   self.sensor_force_torques  # [N, {S}]  force (3) and torque (3) at each of the {F} feet
#   self.actions            # [N, {D}]  this step's actions in [-1, 1] (torque = action * motor_efforts)
#   self.progress_buf       # [N]     steps since the episode began (int64)
#   self.obs_buf            # [N, {O}]  the observation below
#   self.dt                 # float   seconds per env step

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
        num_envs, seed, frame_skip, max_episode_steps, nthread: see :class:`BatchedTask`.
        termination_height: the episode ends when the torso is lower (IsaacGym's value).
        reset_noise_scale: half-width of the uniform noise on joint angles at reset (joint
            velocities are uniform in +-0.1), as IsaacGym's reset.
        heading_weight, up_weight, actions_cost_scale, energy_cost_scale,
        joints_at_limit_cost_scale, death_cost, alive_reward_scale: human-reward weights.
        dof_vel_scale, contact_force_scale, angular_velocity_scale: observation scales.
    """

    xml_file: str = ""
    feet: Sequence[str] = ()
    include_dof_force_obs: bool = False

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 5,
        max_episode_steps: int = 1000,
        nthread: int = 2,
        *,
        termination_height: float = 0.31,
        reset_noise_scale: float = 0.2,
        heading_weight: float = 0.5,
        up_weight: float = 0.1,
        actions_cost_scale: float = 0.005,
        energy_cost_scale: float = 0.05,
        joints_at_limit_cost_scale: float = 0.1,
        death_cost: float = -2.0,
        alive_reward_scale: float = 0.5,
        dof_vel_scale: float = 0.2,
        contact_force_scale: float = 0.1,
        angular_velocity_scale: float = 1.0,
    ) -> None:
        self.termination_height = float(termination_height)
        self.reset_noise_scale = float(reset_noise_scale)
        self.heading_weight = float(heading_weight)
        self.up_weight = float(up_weight)
        self.actions_cost_scale = float(actions_cost_scale)
        self.energy_cost_scale = float(energy_cost_scale)
        self.joints_at_limit_cost_scale = float(joints_at_limit_cost_scale)
        self.death_cost = float(death_cost)
        self.alive_reward_scale = float(alive_reward_scale)
        self.dof_vel_scale = float(dof_vel_scale)
        self.contact_force_scale = float(contact_force_scale)
        self.angular_velocity_scale = float(angular_velocity_scale)
        super().__init__(num_envs, seed, frame_skip, max_episode_steps, nthread)
        m = self.model
        self._qadr, self._dadr, self._act_of_dof = actuated_dof_maps(m)
        self.D = len(self._qadr)
        self._qadr_t = torch.from_numpy(self._qadr)
        self._dadr_t = torch.from_numpy(self._dadr)
        joints = m.actuator_trnid[self._act_of_dof, 0]
        self.dof_limits_lower = torch.tensor(m.jnt_range[joints, 0], dtype=torch.float32)
        self.dof_limits_upper = torch.tensor(m.jnt_range[joints, 1], dtype=torch.float32)
        cr = m.actuator_ctrlrange[self._act_of_dof]
        self._ctrl_mid = ((cr[:, 0] + cr[:, 1]) / 2).astype(np.float64)
        self._ctrl_half = ((cr[:, 1] - cr[:, 0]) / 2).astype(np.float64)
        self.motor_efforts = torch.tensor(
            m.actuator_gear[self._act_of_dof, 0] * self._ctrl_half, dtype=torch.float32
        )
        self._ctrl_buf = np.zeros((self.num_envs, m.nu), dtype=np.float64)
        self._qfrc = self.batch.bind("qfrc_actuator")
        self._sensordata = self.batch.bind("sensordata")
        self.num_feet = len(self.feet)
        N = self.num_envs
        self.targets = torch.tensor([1000.0, 0.0, 0.0]).repeat(N, 1)
        z = torch.zeros
        self.root_states = z(N, 13)
        # float64: at 1000 m from the target, float32 potentials (distance / dt) would quantise
        # the per-step progress to ~0.008 m/s on the humanoid.
        self.potentials = z(N, dtype=torch.float64)
        self.prev_potentials = z(N, dtype=torch.float64)
        self.up_vec = z(N, 3)
        self.heading_vec = z(N, 3)
        self.up_proj = z(N)
        self.heading_proj = z(N)
        self.vel_loc = z(N, 3)
        self.angvel_loc = z(N, 3)
        self.dof_pos = z(N, self.D)
        self.dof_vel = z(N, self.D)
        self.dof_force = z(N, self.D)
        self.sensor_force_torques = z(N, 6 * self.num_feet)
        self.actions = z(N, self.D)
        self.obs_buf = z(N, self.observation_dim)
        self.reward_state_spec = self._make_spec()
        self.reset()

    # -- model -------------------------------------------------------------------------------
    def build_model(self) -> mujoco.MjModel:
        spec = mujoco.MjSpec.from_file(gymnasium_asset(self.xml_file))
        for i, body_name in enumerate(self._feet_bodies(spec)):
            site = spec.body(body_name).add_site(name=f"roska_foot_{i}", size=[0.01, 0.01, 0.01])
            site.group = 5  # invisible in renders
            spec.add_sensor(
                name=f"roska_foot_force_{i}",
                type=mujoco.mjtSensor.mjSENS_FORCE,
                objtype=mujoco.mjtObj.mjOBJ_SITE,
                objname=site.name,
            )
            spec.add_sensor(
                name=f"roska_foot_torque_{i}",
                type=mujoco.mjtSensor.mjSENS_TORQUE,
                objtype=mujoco.mjtObj.mjOBJ_SITE,
                objname=site.name,
            )
        return spec.compile()

    def _feet_bodies(self, spec: mujoco.MjSpec) -> list[str]:
        return list(self.feet)

    @property
    def action_dim(self) -> int:
        return self.D

    @property
    def observation_dim(self) -> int:
        force = self.D if self.include_dof_force_obs else 0
        return 12 + 3 * self.D + force + 6 * len(self.feet)

    def _make_spec(self) -> dict[str, FieldSpec]:
        D, S = self.D, 6 * self.num_feet
        f = FieldSpec
        return {
            "root_states": f((13,), doc="pos 3, quat xyzw 4, lin vel 3, ang vel 3"),
            "torso_position": f((3,)),
            "torso_rotation": f((4,)),
            "velocity": f((3,)),
            "ang_velocity": f((3,)),
            "targets": f((3,)),
            "potentials": f((), dtype=torch.float64),
            "prev_potentials": f((), dtype=torch.float64),
            "up_vec": f((3,)),
            "heading_vec": f((3,)),
            "up_proj": f(()),
            "heading_proj": f(()),
            "vel_loc": f((3,)),
            "angvel_loc": f((3,)),
            "dof_pos": f((D,)),
            "dof_vel": f((D,)),
            "dof_force": f((D,)),
            "dof_limits_lower": f((D,), batched=False),
            "dof_limits_upper": f((D,), batched=False),
            "motor_efforts": f((D,), batched=False),
            "sensor_force_torques": f((S,)),
            "actions": f((D,)),
            "progress_buf": f((), dtype=torch.int64),
            "obs_buf": f((self.observation_dim,)),
            "dt": f((), kind="float"),
        }

    @property
    def reward_state(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self.reward_state_spec}

    def source_text(self) -> str:
        task = self
        force_obs = (
            f"\n                              self.dof_force * {task.contact_force_scale},"
            if self.include_dof_force_obs
            else ""
        )
        return LOCOMOTION_SOURCE.format(
            task=self.name,
            nbody=task.model.nbody - 1,
            D=task.D,
            N="N",
            F=task.num_feet,
            S=6 * task.num_feet,
            O=task.observation_dim,
            ang_scale=task.angular_velocity_scale,
            dof_vel_scale=task.dof_vel_scale,
            contact_scale=task.contact_force_scale,
            force_obs=force_obs,
            term_h=task.termination_height,
            T=task.max_episode_steps,
        )

    # -- dynamics ----------------------------------------------------------------------------
    def _reset_state(self, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        # IsaacGym's reset: joint angles uniform within +-noise of the default pose (clipped to
        # the limits), joint velocities uniform within +-0.1; the root starts at its default.
        lo = self.dof_limits_lower.numpy()
        hi = self.dof_limits_upper.numpy()
        q0 = self.model.qpos0[self._qadr]
        for i, rng in zip(ids, rngs, strict=True):
            s = self.reset_noise_scale
            self._qpos[i, self._qadr] = np.clip(q0 + rng.uniform(-s, s, self.D), lo, hi)
            self._qvel[i, self._dadr] = rng.uniform(-0.1, 0.1, self.D)
        self._ctrl[ids] = 0.0

    def _apply_actions(self, actions: torch.Tensor) -> None:
        self.actions = actions
        a = actions.numpy().astype(np.float64)
        self._ctrl_buf[:, self._act_of_dof] = self._ctrl_mid + self._ctrl_half * a
        self._ctrl[:] = self._ctrl_buf

    def _compute(self, ids: torch.Tensor | None) -> None:
        qpos = torch.from_numpy(self._qpos).float()
        qvel = torch.from_numpy(self._qvel).float()
        quat = wxyz_to_xyzw(qpos[:, 3:7])
        # MuJoCo's free joint gives the angular velocity in the body frame; IsaacGym's root
        # state holds it in the world frame.
        ang_world = quat_rotate(quat, qvel[:, 3:6])
        root = torch.cat([qpos[:, 0:3], quat, qvel[:, 0:3], ang_world], dim=-1)
        dof_force = torch.from_numpy(self._qfrc[:, self._dadr]).float()
        sensors = torch.tensor(self._sensordata[:, : 6 * self.num_feet], dtype=torch.float32)
        # Everything is recomputed from the raw MuJoCo arrays (copies not being reset are
        # unchanged since their last step, so they get the same values); only the potentials and
        # the actions carry history.
        self.root_states = root
        self.dof_pos = qpos[:, self._qadr_t]
        self.dof_vel = qvel[:, self._dadr_t]
        self.dof_force = dof_force
        self.sensor_force_torques = sensors
        if ids is not None:
            self.actions = self.actions.clone()
            self.actions[ids] = 0.0
        r = self.root_states
        self.torso_position = r[:, 0:3]
        self.torso_rotation = r[:, 3:7]
        self.velocity = r[:, 7:10]
        self.ang_velocity = r[:, 10:13]
        to_target64 = self.targets.double() - torch.from_numpy(self._qpos[:, 0:3])
        to_target64[:, 2] = 0.0
        to_target = to_target64.float()
        potentials = -torch.norm(to_target64, p=2, dim=-1) / self.dt
        if ids is None:
            self.prev_potentials = self.potentials
            self.potentials = potentials
        else:  # a reset copy starts with no progress: prev == current
            self.potentials = self.potentials.clone()
            self.potentials[ids] = potentials[ids]
            self.prev_potentials = self.prev_potentials.clone()
            self.prev_potentials[ids] = potentials[ids]
        n = r.shape[0]
        self.up_vec = quat_rotate(self.torso_rotation, _basis(n, 2))
        self.heading_vec = quat_rotate(self.torso_rotation, _basis(n, 0))
        self.up_proj = self.up_vec[:, 2]
        target_dirs = to_target / to_target.norm(dim=-1, keepdim=True).clamp_min(1e-9)
        self.heading_proj = (self.heading_vec * target_dirs).sum(-1)
        self.vel_loc = quat_rotate_inverse(self.torso_rotation, self.velocity)
        self.angvel_loc = quat_rotate_inverse(self.torso_rotation, self.ang_velocity)
        roll, _, yaw = euler_xyz(self.torso_rotation)
        angle_to_target = torch.atan2(to_target[:, 1], to_target[:, 0]) - yaw
        dof_pos_scaled = unscale(self.dof_pos, self.dof_limits_lower, self.dof_limits_upper)
        parts = [
            self.torso_position[:, 2:3],
            self.vel_loc,
            self.angvel_loc * self.angular_velocity_scale,
            normalize_angle(yaw).unsqueeze(-1),
            normalize_angle(roll).unsqueeze(-1),
            normalize_angle(angle_to_target).unsqueeze(-1),
            self.up_proj.unsqueeze(-1),
            self.heading_proj.unsqueeze(-1),
            dof_pos_scaled,
            self.dof_vel * self.dof_vel_scale,
        ]
        if self.include_dof_force_obs:
            parts.append(self.dof_force * self.contact_force_scale)
        parts += [self.sensor_force_torques * self.contact_force_scale, self.actions]
        self.obs_buf = torch.cat(parts, dim=-1)

    def _observation(self) -> torch.Tensor:
        return self.obs_buf

    def _task_score(self) -> torch.Tensor:
        # The paper's F = cur_dist - prev_dist travelled towards the target, per second:
        # (prev_distance - distance) / dt == potentials - prev_potentials (Eureka's fitness).
        return (self.potentials - self.prev_potentials).float()

    def _terminated(self) -> torch.Tensor:
        return self.torso_position[:, 2] < self.termination_height


def _basis(n: int, axis: int) -> torch.Tensor:
    v = torch.zeros(n, 3)
    v[:, axis] = 1.0
    return v


def _state(task: LocomotionTask, state: Mapping[str, Any] | None) -> Mapping[str, Any]:
    return task.reward_state if state is None else state


def _heading_up(
    s: Mapping[str, Any], heading_weight: float, up_weight: float
) -> tuple[torch.Tensor, torch.Tensor]:
    heading_proj = s["heading_proj"]
    heading = torch.where(
        heading_proj > 0.8,
        torch.full_like(heading_proj, heading_weight),
        heading_weight * heading_proj / 0.8,
    )
    up = torch.where(
        s["up_proj"] > 0.93, torch.full_like(heading_proj, up_weight), torch.zeros_like(heading_proj)
    )
    return heading, up


class AntTask(LocomotionTask):
    """Four-legged ant (Gymnasium's ``ant.xml``): 8 DOFs, observation 60 (Table 4: 60)."""

    name = "ant"
    description = "To make the ant run forward as fast as possible"
    xml_file = "ant.xml"
    feet = ()

    def _feet_bodies(self, spec: mujoco.MjSpec) -> list[str]:
        # The ant's four foot bodies are unnamed in Gymnasium's XML: name them, leaves of the tree.
        parents = {b.parent.name for b in spec.bodies if b.parent is not None}
        leaves = [b for b in spec.bodies if b.name not in parents and b.name != "world"]
        for i, b in enumerate(leaves):
            if not b.name:
                b.name = f"foot_{i}"
        self.feet = [b.name for b in leaves]
        return list(self.feet)

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """IsaacGymEnvs' ``compute_ant_reward``, term by term.

        Terms are signed contributions: ``total = sum(terms)``, except for a fallen copy
        (torso below ``termination_height``), whose total is ``death_cost``.
        """
        s = _state(self, state)
        heading, up = _heading_up(s, self.heading_weight, self.up_weight)
        actions = s["actions"]
        dof_pos_scaled = unscale(s["dof_pos"], s["dof_limits_lower"], s["dof_limits_upper"])
        terms = {
            "progress_reward": (s["potentials"] - s["prev_potentials"]).float(),
            "alive_reward": torch.full_like(heading, self.alive_reward_scale),
            "up_reward": up,
            "heading_reward": heading,
            "actions_cost": -self.actions_cost_scale * (actions**2).sum(-1),
            "electricity_cost": -self.energy_cost_scale
            * (actions * s["dof_vel"] * self.dof_vel_scale).abs().sum(-1),
            "dof_at_limit_cost": -self.joints_at_limit_cost_scale
            * (dof_pos_scaled > 0.99).float().sum(-1),
        }
        total = torch.stack(list(terms.values())).sum(0)
        fallen = s["torso_position"][:, 2] < self.termination_height
        total = torch.where(fallen, torch.full_like(total, self.death_cost), total)
        return total, terms


class HumanoidTask(LocomotionTask):
    """Gymnasium's ``humanoid.xml``: 17 DOFs (IsaacGym's has 21), so observation 92, not 108."""

    name = "humanoid"
    description = "To make the humanoid run as fast as possible"
    xml_file = "humanoid.xml"
    feet = ("right_foot", "left_foot")
    include_dof_force_obs = True

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 5,
        max_episode_steps: int = 1000,
        nthread: int = 2,
        *,
        termination_height: float = 0.8,
        reset_noise_scale: float = 0.2,
        heading_weight: float = 0.5,
        up_weight: float = 0.1,
        actions_cost_scale: float = 0.01,
        energy_cost_scale: float = 0.05,
        joints_at_limit_cost_scale: float = 0.25,
        death_cost: float = -1.0,
        alive_reward_scale: float = 2.0,
        dof_vel_scale: float = 0.1,
        contact_force_scale: float = 0.01,
        angular_velocity_scale: float = 0.25,
    ) -> None:
        super().__init__(
            num_envs,
            seed,
            frame_skip,
            max_episode_steps,
            nthread,
            termination_height=termination_height,
            reset_noise_scale=reset_noise_scale,
            heading_weight=heading_weight,
            up_weight=up_weight,
            actions_cost_scale=actions_cost_scale,
            energy_cost_scale=energy_cost_scale,
            joints_at_limit_cost_scale=joints_at_limit_cost_scale,
            death_cost=death_cost,
            alive_reward_scale=alive_reward_scale,
            dof_vel_scale=dof_vel_scale,
            contact_force_scale=contact_force_scale,
            angular_velocity_scale=angular_velocity_scale,
        )

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """IsaacGymEnvs' ``compute_humanoid_reward``, term by term.

        Joint-limit and electricity costs are weighted by each motor's share of the largest
        motor effort, as there. ``total = sum(terms)``, or ``death_cost`` for a fallen copy.
        """
        s = _state(self, state)
        heading, up = _heading_up(s, self.heading_weight, self.up_weight)
        actions = s["actions"]
        efforts = s["motor_efforts"]
        ratio = efforts / efforts.max()
        dof_pos_scaled = unscale(s["dof_pos"], s["dof_limits_lower"], s["dof_limits_upper"])
        scaled_cost = self.joints_at_limit_cost_scale * (dof_pos_scaled.abs() - 0.98) / 0.02
        at_limit = (dof_pos_scaled.abs() > 0.98).float()
        terms = {
            "progress_reward": (s["potentials"] - s["prev_potentials"]).float(),
            "alive_reward": torch.full_like(heading, self.alive_reward_scale),
            "up_reward": up,
            "heading_reward": heading,
            "actions_cost": -self.actions_cost_scale * (actions**2).sum(-1),
            "electricity_cost": -self.energy_cost_scale
            * ((actions * s["dof_vel"] * self.dof_vel_scale).abs() * ratio).sum(-1),
            "dof_at_limit_cost": -(at_limit * scaled_cost * ratio).sum(-1),
        }
        total = torch.stack(list(terms.values())).sum(0)
        fallen = s["torso_position"][:, 2] < self.termination_height
        total = torch.where(fallen, torch.full_like(total, self.death_cost), total)
        return total, terms
