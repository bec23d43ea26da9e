"""FrankaCabinet: a Franka Panda arm pulls open the top drawer of a cabinet.

A port of IsaacGymEnvs' ``FrankaCabinet`` to natively batched MuJoCo. The arm is
gymnasium-robotics' Franka (``kitchen_franka/franka_assets``: meshes, kinematic chain and
position actuators, loaded from the installed package, none of its env classes); the cabinet is
roska's own (``envs_assets/cabinet.xml``: two drawers above two doors, attached with
``mujoco.MjSpec``). As in IsaacGym, the Franka stands at ``(1, 0, 0)`` facing ``-x``, its links
feel no gravity (gravity compensation), and the episode ends when the top drawer is open by more
than 0.39 m or after 500 steps.

**Task score** (after Eureka's success-rate fitness for FrankaCabinet, its
``consecutive_successes``): each copy reports the success of its most recently finished
episode (1 if the episode ended with the top drawer open by more than 0.39 m, else 0), set on
the step the episode ends and held until its next episode ends; 0 before the copy's first
episode ends. An episode that ends at the time limit or in an unstable simulation is a failure.
An epoch's mean task score is thus, averaged over the epoch's steps, the fraction of copies
whose last finished episode succeeded: a policy that opens the drawer in every episode tends to
1, one that never does reads 0. The per-step indicator ``1[drawer_top > 0.39]`` (true on one
step per successful episode, the step that ends it) is :meth:`FrankaCabinetTask._task_score`.

Actions in ``[-1, 1]`` are IsaacGym's relative joint targets:
``target += speed_scale * dt * action * action_scale`` (speed scale 1 for the arm joints, 0.1 for
the two fingers; ``action_scale`` 7.5), clamped to the joint limits.

Body positions (grasp frame, fingers) are MuJoCo's ``xpos``/``site_xpos`` after the step, which,
as in Gymnasium's MuJoCo envs, describe the state at the start of the step's last physics substep
(2 ms earlier); joint states are current.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import mujoco
import numpy as np
import torch

from roska.envs.base import BatchedTask, FieldSpec, actuated_dof_maps
from roska.envs.hands import add_camera, robotics_asset, roska_asset
from roska.envs.torch_utils import quat_rotate


def franka_dir() -> str:
    """gymnasium-robotics' Franka assets folder (``kitchen_franka/franka_assets``)."""
    return robotics_asset("kitchen_franka", "franka_assets")


#: The start pose (joints 1-7 in gymnasium-robotics' joint conventions, then the two fingers,
#: open). Found by inverse kinematics: the grasp frame 0.36 m in front of the top drawer's handle
#: and 8 cm above it, pointing at the cabinet (-x) with the fingers one above the other,
#: IsaacGym's start situation (its default angles are for the URDF's joint conventions).
FRANKA_DEFAULT_DOF_POS = (0.4119, -1.0281, -0.2973, -2.3734, -1.0641, 1.2886, -0.7855, 0.035, 0.035)

#: the grasp point between the finger pads, on link 7 (IsaacGym's franka_local_grasp_pose)
GRASP_SITE_POS = (0.0, 0.0, 0.2264)
#: the hand's frame on link 7 (45 degrees about z): z = approach axis, y = finger (opening) axis
HAND_QUAT = (0.92388, 0.0, 0.0, -0.382683)

FRANKA_SOURCE = '''\
# {task}: a 7-joint Franka Panda arm with a 2-finger gripper ({D} DOFs) in front of a cabinet
# with two drawers and two doors, {N} copies. Quaternions are (x, y, z, w) as in IsaacGym.
# World frame: z is up; the cabinet's front faces +x, the Franka stands at x = 1 facing -x, so
# the top drawer opens towards the robot along +x. The goal is to pull the top drawer open.
# cabinet_dof_pos[:, 3] is the top drawer's opening in metres (0 closed, 0.4 fully open); the
# episode ends when it exceeds 0.39 or after {T} steps. One env step lasts self.dt s.
# Attributes a reward function may take as arguments (N = number of copies):
#   self.franka_grasp_pos      # [N, 3]  point between the gripper's finger pads, m
#   self.franka_grasp_rot      # [N, 4]  orientation of the gripper frame, quat xyzw
#   self.drawer_grasp_pos      # [N, 3]  middle of the top drawer's handle (a horizontal bar along y), m
#   self.drawer_grasp_rot      # [N, 4]  orientation of the top drawer, quat xyzw
#   self.franka_lfinger_pos    # [N, 3]  left finger (base) position, m
#   self.franka_rfinger_pos    # [N, 3]  right finger (base) position, m
#   self.franka_lfinger_rot    # [N, 4]  left finger orientation, quat xyzw
#   self.franka_rfinger_rot    # [N, 4]  right finger orientation, quat xyzw
#   self.gripper_forward_axis  # [N, 3]  (0, 0, 1): the gripper's approach axis, in the gripper frame
#   self.gripper_up_axis       # [N, 3]  (0, 1, 0): the axis from right to left finger, in the gripper frame
#   self.drawer_inward_axis    # [N, 3]  (-1, 0, 0): into the cabinet, in the drawer frame
#   self.drawer_up_axis        # [N, 3]  (0, 0, 1): up, in the drawer frame
#   self.cabinet_dof_pos       # [N, 4]  door_left, door_right (rad), drawer_bottom, drawer_top (m)
#   self.cabinet_dof_vel       # [N, 4]  their velocities
#   self.dof_pos               # [N, {D}]  Franka joint positions: 7 arm joints (rad), 2 fingers (m, 0 closed, 0.04 open)
#   self.dof_vel               # [N, {D}]  Franka joint velocities
#   self.dof_limits_lower      # [{D}]  Franka joint lower limits
#   self.dof_limits_upper      # [{D}]  Franka joint upper limits
#   self.actions               # [N, {D}]  this step's actions in [-1, 1] (relative joint targets)
#   self.progress_buf          # [N]  steps since the episode began, int64
#   self.dt                    # float  seconds per env step
# An axis v [N, 3] of a frame with orientation q [N, 4] points in the world frame along
# quat_rotate(q, v), e.g. quat_rotate(self.franka_grasp_rot, self.gripper_forward_axis), with
#   def quat_rotate(q, v):  # q xyzw (define it in the reward code: only torch, math, typing import)
#       w, u = q[:, 3:4], q[:, 0:3]
#       return v * (2.0 * w * w - 1.0) + torch.cross(u, v, dim=-1) * w * 2.0 + u * (u * v).sum(-1, keepdim=True) * 2.0

def compute_observations(self):
    dof_pos_scaled = unscale(self.dof_pos, self.dof_limits_lower, self.dof_limits_upper)
    to_target = self.drawer_grasp_pos - self.franka_grasp_pos
    self.obs_buf = torch.cat((dof_pos_scaled, self.dof_vel * {dof_vel_scale}, to_target,
                              self.cabinet_dof_pos[:, 3:4], self.cabinet_dof_vel[:, 3:4]), dim=-1)  # [N, 23]
'''


def _xyzw(wxyz: np.ndarray) -> torch.Tensor:
    """MuJoCo's ``(w, x, y, z)`` quaternions ``[N, 4]`` (float64) as float32 ``(x, y, z, w)``."""
    out = np.empty(wxyz.shape, np.float32)
    out[:, 0:3] = wxyz[:, 1:4]
    out[:, 3] = wxyz[:, 0]
    return torch.from_numpy(out)

class FrankaCabinetTask(BatchedTask):
    """Open the cabinet's top drawer with a Franka Panda: 9 DOFs, observation 23 (Table 4: 23, 9).

    Args:
        num_envs, seed, frame_skip, max_episode_steps, nthread: see :class:`BatchedTask`
            (defaults: 8 substeps of 2 ms, about IsaacGym's 1/60 s; 500 steps).
        action_scale: IsaacGym's ``actionScale`` (7.5).
        dof_vel_scale: scale of joint velocities in the observation (0.1).
        start_dof_noise: joints start at ``default + start_dof_noise * (U(0, 1) - 0.5)``,
            clamped to the limits (IsaacGym: 0.25).
        dist_reward_scale, rot_reward_scale, around_handle_reward_scale, open_reward_scale,
        finger_dist_reward_scale, action_penalty_scale: IsaacGym's reward weights
            (2.0, 0.5, 0.25, 7.5, 5.0, 0.01).
        dist_x_offset: IsaacGym's ``distX_offset`` (0.04 m).
        success_opening: the drawer opening (m) that ends the episode as a success (0.39).

    Attributes:
        last_episode_success: ``[N]`` float, the task score: 1 where the copy's most recently
            finished episode ended with the drawer open beyond ``success_opening``, 0 where it
            ended otherwise (time limit, unstable simulation) or has not ended yet.
    """

    name = "franka_cabinet"
    episode_fitness = "last"
    description = "To open the cabinet door"
    render_camera = "roska_view"

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 8,
        max_episode_steps: int = 500,
        nthread: int = 2,
        *,
        action_scale: float = 7.5,
        dof_vel_scale: float = 0.1,
        start_dof_noise: float = 0.25,
        dist_reward_scale: float = 2.0,
        rot_reward_scale: float = 0.5,
        around_handle_reward_scale: float = 0.25,
        open_reward_scale: float = 7.5,
        finger_dist_reward_scale: float = 5.0,
        action_penalty_scale: float = 0.01,
        dist_x_offset: float = 0.04,
        success_opening: float = 0.39,
    ) -> None:
        self.action_scale = float(action_scale)
        self.dof_vel_scale = float(dof_vel_scale)
        self.start_dof_noise = float(start_dof_noise)
        self.dist_reward_scale = float(dist_reward_scale)
        self.rot_reward_scale = float(rot_reward_scale)
        self.around_handle_reward_scale = float(around_handle_reward_scale)
        self.open_reward_scale = float(open_reward_scale)
        self.finger_dist_reward_scale = float(finger_dist_reward_scale)
        self.action_penalty_scale = float(action_penalty_scale)
        self.dist_x_offset = float(dist_x_offset)
        self.success_opening = float(success_opening)
        super().__init__(num_envs, seed, frame_skip, max_episode_steps, nthread)
        m = self.model
        self._qadr, self._dadr, self._act_of_dof = actuated_dof_maps(m)
        self.D = len(self._qadr)
        joints = m.actuator_trnid[self._act_of_dof, 0]
        self.dof_limits_lower = torch.tensor(m.jnt_range[joints, 0], dtype=torch.float32)
        self.dof_limits_upper = torch.tensor(m.jnt_range[joints, 1], dtype=torch.float32)
        self._lower64 = self.dof_limits_lower.double()
        self._upper64 = self.dof_limits_upper.double()
        self._speed_scales = torch.ones(self.D, dtype=torch.float64)
        self._speed_scales[7:] = 0.1
        self._default = torch.tensor(FRANKA_DEFAULT_DOF_POS, dtype=torch.float64)
        cab = [m.joint(f"cabinet/{n}").id for n in CABINET_JOINTS]
        self._cab_qadr = torch.tensor(m.jnt_qposadr[cab], dtype=torch.long)
        self._cab_dadr = torch.tensor(m.jnt_dofadr[cab], dtype=torch.long)
        self._qadr_t = torch.from_numpy(self._qadr)
        self._dadr_t = torch.from_numpy(self._dadr)
        self._grasp_site = m.site("roska_grasp").id
        self._drawer_site = m.site("cabinet/drawer_top:grasp").id
        self._drawer_body = m.body("cabinet/drawer_top").id
        self._lfinger = m.body("panda0_leftfinger").id
        self._rfinger = m.body("panda0_rightfinger").id
        self._site_xpos = self.batch.bind("site_xpos")
        self._site_xquat = self.batch.bind("site_xquat")
        self._xpos = self.batch.bind("xpos")
        self._xquat = self.batch.bind("xquat")

        N = self.num_envs
        z = torch.zeros
        self.gripper_forward_axis = torch.tensor([0.0, 0.0, 1.0]).repeat(N, 1)
        self.gripper_up_axis = torch.tensor([0.0, 1.0, 0.0]).repeat(N, 1)
        self.drawer_inward_axis = torch.tensor([-1.0, 0.0, 0.0]).repeat(N, 1)
        self.drawer_up_axis = torch.tensor([0.0, 0.0, 1.0]).repeat(N, 1)
        self.franka_grasp_pos = z(N, 3)
        self.franka_grasp_rot = z(N, 4)
        self.drawer_grasp_pos = z(N, 3)
        self.drawer_grasp_rot = z(N, 4)
        self.franka_lfinger_pos = z(N, 3)
        self.franka_rfinger_pos = z(N, 3)
        self.franka_lfinger_rot = z(N, 4)
        self.franka_rfinger_rot = z(N, 4)
        self.cabinet_dof_pos = z(N, 4)
        self.cabinet_dof_vel = z(N, 4)
        self.dof_pos = z(N, self.D)
        self.dof_vel = z(N, self.D)
        self.actions = z(N, self.D)
        self.obs_buf = z(N, self.observation_dim)
        self.last_episode_success = z(N)
        self._targets = self._default.repeat(N, 1)
        self.reward_state_spec = self._make_spec()
        self.reset()

    # -- model -------------------------------------------------------------------------------
    def build_model(self) -> mujoco.MjModel:
        fdir = franka_dir()
        for f in ("assets.xml", "actuator.xml", "chain.xml", "basic_scene.xml"):
            if not os.path.exists(os.path.join(fdir, f)):
                raise FileNotFoundError(f"{fdir}/{f} not found: install gymnasium-robotics >= 1.4")
        # gymnasium-robotics' Franka is a set of <mujocoinclude> fragments: include them from
        # their installed location (absolute paths), with the mesh folder made absolute too.
        xml = f"""<mujoco model="roska_franka_cabinet">
  <include file="{fdir}/basic_scene.xml"/>
  <include file="{fdir}/assets.xml"/>
  <include file="{fdir}/actuator.xml"/>
  <compiler angle="radian" meshdir="{fdir}/meshes" inertiafromgeom="auto"
            inertiagrouprange="3 5"/>
  <option timestep="0.002"/>
  <worldbody>
    <body name="franka_base" pos="1 0 0" quat="0 0 0 1">
      <include file="{fdir}/chain.xml"/>
    </body>
  </worldbody>
</mujoco>"""
        spec = mujoco.MjSpec.from_string(xml)
        for body in spec.bodies:
            if body.name.startswith("panda0_"):
                body.gravcomp = 1.0  # IsaacGym's Franka has gravity disabled
        link7 = spec.body("panda0_link7")
        link7.add_site(name="roska_grasp", pos=list(GRASP_SITE_POS), quat=list(HAND_QUAT),
                       size=[0.005] * 3, group=5)
        cabinet = mujoco.MjSpec.from_file(roska_asset("cabinet.xml"))
        spec.attach(cabinet, prefix="cabinet/", frame=spec.worldbody.add_frame(pos=[0, 0, 0]))
        add_camera(spec, self.render_camera, (2.08, -1.33, 1.25), (0.5, 0.0, 0.5))
        return spec.compile()

    @property
    def action_dim(self) -> int:
        return self.D

    @property
    def observation_dim(self) -> int:
        return 2 * self.D + 5

    def _make_spec(self) -> dict[str, FieldSpec]:
        D = self.D
        f = FieldSpec
        return {
            "franka_grasp_pos": f((3,)),
            "franka_grasp_rot": f((4,)),
            "drawer_grasp_pos": f((3,)),
            "drawer_grasp_rot": f((4,)),
            "franka_lfinger_pos": f((3,)),
            "franka_rfinger_pos": f((3,)),
            "franka_lfinger_rot": f((4,)),
            "franka_rfinger_rot": f((4,)),
            "gripper_forward_axis": f((3,)),
            "gripper_up_axis": f((3,)),
            "drawer_inward_axis": f((3,)),
            "drawer_up_axis": f((3,)),
            "cabinet_dof_pos": f((4,)),
            "cabinet_dof_vel": f((4,)),
            "dof_pos": f((D,)),
            "dof_vel": f((D,)),
            "dof_limits_lower": f((D,), batched=False),
            "dof_limits_upper": f((D,), batched=False),
            "actions": f((D,)),
            "progress_buf": f((), dtype=torch.int64),
            "dt": f((), kind="float"),
        }

    @property
    def reward_state(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self.reward_state_spec}

    def source_text(self) -> str:
        return FRANKA_SOURCE.format(
            task=self.name, D=self.D, N="N", T=self.max_episode_steps, dof_vel_scale=self.dof_vel_scale
        )

    # -- dynamics ----------------------------------------------------------------------------
    def _reset_state(self, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        # IsaacGym's reset_idx: joints at default + 0.25 * (U(0, 1) - 0.5), clamped, at rest,
        # targets there; the cabinet closed (the batch reset already zeroed its joints).
        lo, hi = self._lower64.numpy(), self._upper64.numpy()
        for i, rng in zip(ids, rngs, strict=True):
            u = rng.random(self.D)
            pos = np.clip(self._default.numpy() + self.start_dof_noise * (u - 0.5), lo, hi)
            self._qpos[i, self._qadr] = pos
            self._qvel[i, self._dadr] = 0.0
            self._targets[i] = torch.from_numpy(pos)
        self._ctrl[np.ix_(ids, self._act_of_dof)] = self._targets[torch.from_numpy(ids)].numpy()

    def _apply_actions(self, actions: torch.Tensor) -> None:
        # (in numpy: the same exactly rounded float64 operations as in torch, at less cost)
        self.actions = actions
        step = self._speed_scales.numpy() * self.dt * actions.numpy().astype(np.float64)
        step = step * self.action_scale
        targets = np.minimum(
            np.maximum(self._targets.numpy() + step, self._lower64.numpy()), self._upper64.numpy()
        )
        self._targets = torch.from_numpy(targets)
        self._ctrl[:, self._act_of_dof] = targets

    def _compute(self, ids: torch.Tensor | None) -> None:
        # copies and casts, and the observation's exactly rounded arithmetic, in numpy (the same
        # values as in torch, at less cost); every field is a new tensor each step
        qpos, qvel = self._qpos, self._qvel
        dof_pos = qpos[:, self._qadr].astype(np.float32, order="C")
        dof_vel = qvel[:, self._dadr].astype(np.float32, order="C")
        cabinet_pos = qpos[:, self._cab_qadr.numpy()].astype(np.float32, order="C")
        cabinet_vel = qvel[:, self._cab_dadr.numpy()].astype(np.float32, order="C")
        self.dof_pos = torch.from_numpy(dof_pos)
        self.dof_vel = torch.from_numpy(dof_vel)
        self.cabinet_dof_pos = torch.from_numpy(cabinet_pos)
        self.cabinet_dof_vel = torch.from_numpy(cabinet_vel)
        # site_xpos/xquat, xpos/xquat are read-only outputs of the batch: index (copies) first
        g, s = self._grasp_site, self._drawer_site
        grasp_pos = self._site_xpos[:, g].astype(np.float32, order="C")
        drawer_pos = self._site_xpos[:, s].astype(np.float32, order="C")
        self.franka_grasp_pos = torch.from_numpy(grasp_pos)
        self.franka_grasp_rot = _xyzw(self._site_xquat[:, g])
        self.drawer_grasp_pos = torch.from_numpy(drawer_pos)
        self.drawer_grasp_rot = _xyzw(self._xquat[:, self._drawer_body])
        self.franka_lfinger_pos = torch.from_numpy(
            self._xpos[:, self._lfinger].astype(np.float32, order="C")
        )
        self.franka_rfinger_pos = torch.from_numpy(
            self._xpos[:, self._rfinger].astype(np.float32, order="C")
        )
        self.franka_lfinger_rot = _xyzw(self._xquat[:, self._lfinger])
        self.franka_rfinger_rot = _xyzw(self._xquat[:, self._rfinger])
        if ids is not None:
            self.actions = self.actions.clone()
            self.actions[ids] = 0.0
        lower, upper = self.dof_limits_lower.numpy(), self.dof_limits_upper.numpy()
        D = self.D
        obs = np.empty((self.num_envs, self.observation_dim), np.float32)
        np.divide(2.0 * dof_pos - upper - lower, upper - lower, out=obs[:, 0:D])
        np.multiply(dof_vel, np.float32(self.dof_vel_scale), out=obs[:, D : 2 * D])
        np.subtract(drawer_pos, grasp_pos, out=obs[:, 2 * D : 2 * D + 3])
        obs[:, 2 * D + 3] = cabinet_pos[:, 3]
        obs[:, 2 * D + 4] = cabinet_vel[:, 3]
        self.obs_buf = torch.from_numpy(obs)

    def _observation(self) -> torch.Tensor:
        return self.obs_buf

    def _task_score(self) -> torch.Tensor:
        """Per-step success indicator ``[N]``: ``1[cabinet_dof_pos[:, 3] > success_opening]``."""
        return (self.cabinet_dof_pos[:, 3] > self.success_opening).float()

    def _episode_score(self, step_score: torch.Tensor, done: torch.Tensor) -> torch.Tensor:
        """Hold each copy's success of its last finished episode; see the module docstring.

        On the step an episode ends, ``step_score`` is its success: 1 only when it terminated by
        opening the drawer (a truncated episode has the drawer at most at ``success_opening``;
        an unstable copy's score was set to 0 by :meth:`step`).
        """
        self.last_episode_success = torch.where(done, step_score, self.last_episode_success)
        return self.last_episode_success.clone()

    def _reset_episode_scores(self) -> None:
        self.last_episode_success = torch.zeros(self.num_envs)

    def _terminated(self) -> torch.Tensor:
        return self.cabinet_dof_pos[:, 3] > self.success_opening

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """IsaacGymEnvs' ``compute_franka_reward``, term by term.

        With ``d = |franka_grasp_pos - drawer_grasp_pos|``, ``open = cabinet_dof_pos[:, 3]``,
        ``around = 0.5`` where the left finger is above the handle and the right one below it
        (else 0), the signed terms are:

        * ``dist_reward = dist_reward_scale * r**2 * (2 if d <= 0.02 else 1)``, ``r = 1/(1+d**2)``
        * ``rot_reward = rot_reward_scale * 0.5 * (sign(dot1) dot1**2 + sign(dot2) dot2**2)``,
          ``dot1`` the cosine between the gripper's forward and the drawer's inward axis,
          ``dot2`` between the gripper's up and the drawer's up axis
        * ``around_handle_reward = around_handle_reward_scale * around``
        * ``open_reward = open_reward_scale * (open * around + open)``
        * ``finger_dist_reward = finger_dist_reward_scale * ((0.04 - |lz - hz|) + (0.04 - |rz -
          hz|))`` where the fingers are around the handle (else 0)
        * ``action_penalty = -action_penalty_scale * sum(actions**2)``
        * ``open_bonus = 0.5 [open > 0.01] + around [open > 0.2] + 2 around [open > 0.39]``

        ``total = sum(terms)``, except where a finger has passed the handle by more than
        ``dist_x_offset`` towards the cabinet (IsaacGym's "bad style" check): there ``total = -1``.

        Args:
            state: reward-input state (default: the current one).

        Returns:
            ``(total [N], {term: [N]})``.
        """
        s = self.reward_state if state is None else state
        grasp, handle = s["franka_grasp_pos"], s["drawer_grasp_pos"]
        lfinger, rfinger = s["franka_lfinger_pos"], s["franka_rfinger_pos"]
        opening = s["cabinet_dof_pos"][:, 3]
        d = torch.norm(grasp - handle, p=2, dim=-1)
        dist_reward = (1.0 / (1.0 + d**2)) ** 2
        dist_reward = torch.where(d <= 0.02, dist_reward * 2, dist_reward)
        axis1 = quat_rotate(s["franka_grasp_rot"], s["gripper_forward_axis"])
        axis2 = quat_rotate(s["drawer_grasp_rot"], s["drawer_inward_axis"])
        axis3 = quat_rotate(s["franka_grasp_rot"], s["gripper_up_axis"])
        axis4 = quat_rotate(s["drawer_grasp_rot"], s["drawer_up_axis"])
        dot1 = (axis1 * axis2).sum(-1)
        dot2 = (axis3 * axis4).sum(-1)
        rot_reward = 0.5 * (torch.sign(dot1) * dot1**2 + torch.sign(dot2) * dot2**2)
        hz = handle[:, 2]
        around_ok = (lfinger[:, 2] > hz) & (rfinger[:, 2] < hz)
        zero = torch.zeros_like(d)
        around = torch.where(around_ok, zero + 0.5, zero)
        finger_dist = torch.where(
            around_ok, (0.04 - (lfinger[:, 2] - hz).abs()) + (0.04 - (rfinger[:, 2] - hz).abs()), zero
        )
        bonus = torch.where(opening > 0.01, zero + 0.5, zero)
        bonus = bonus + torch.where(opening > 0.2, around, zero)
        bonus = bonus + torch.where(opening > 0.39, 2.0 * around, zero)
        terms = {
            "dist_reward": self.dist_reward_scale * dist_reward,
            "rot_reward": self.rot_reward_scale * rot_reward,
            "around_handle_reward": self.around_handle_reward_scale * around,
            "open_reward": self.open_reward_scale * (opening * around + opening),
            "finger_dist_reward": self.finger_dist_reward_scale * finger_dist,
            "action_penalty": -self.action_penalty_scale * torch.sum(s["actions"] ** 2, dim=-1),
            "open_bonus": bonus,
        }
        total = torch.stack(list(terms.values())).sum(0)
        bad = (lfinger[:, 0] < handle[:, 0] - self.dist_x_offset) | (
            rfinger[:, 0] < handle[:, 0] - self.dist_x_offset
        )
        total = torch.where(bad, torch.full_like(total, -1.0), total)
        return total, terms


#: the cabinet's joints in IsaacGym's cabinet DOF order
CABINET_JOINTS = ("door_left_joint", "door_right_joint", "drawer_bottom_joint", "drawer_top_joint")

