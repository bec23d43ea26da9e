"""In-hand cube reorientation: ShadowHand, ShadowHandUpsideDown and AllegroHand.

Ports of IsaacGymEnvs' ``ShadowHand`` and ``AllegroHand`` tasks (and Eureka's palm-down
variant) to natively batched MuJoCo. A cube lies in the hand; a random goal orientation is drawn,
shown as a translucent ghost cube beside the hand (a mocap body without collisions). Each time the
cube's orientation comes within ``success_tolerance`` of the goal, the success counter of the copy
increments and a new goal is drawn before the next physics step (IsaacGym's ``reset_goal_buf``).
The episode ends when the cube falls (farther than ``fall_dist`` from the goal position, which
sits where the cube rests in the hand; IsaacGym's criterion) or at the time limit.

**Task score** (IsaacGymEnvs' and Eureka's ``consecutive_successes``): an exponential running
average, over the batch, of the success counts of finished episodes. On each step on which
``k > 0`` episodes end (fall, time limit or unstable simulation), with ``S`` the sum of those
episodes' final success counts (an unstable copy's counts 0),
``consecutive_successes = av_factor * S / k + (1 - av_factor) * consecutive_successes``
(``av_factor`` 0.1; 0 after a reset of all copies); on other steps it is unchanged. Every copy
reports this one value, so an epoch's mean task score is the running average's mean over the
epoch's steps. The per-episode counter ``successes`` (goals reached so far) is the per-step
quantity, :meth:`HandTask._task_score`.

Models:

* ``shadow_hand``: gymnasium-robotics' Shadow Dexterous Hand (``hand/manipulate_block.xml``,
  loaded from the installed package), palm up, with its 5 cm block; raised by 0.35 m so that a
  dropped cube falls clear of the hand before it reaches the floor.
* ``shadow_hand_upside_down``: the same model turned palm down with ``mujoco.MjSpec``; the cube
  starts in a grasp found by a short settle at construction (see
  :class:`ShadowHandUpsideDownTask`).
* ``allegro_hand``: roska's own 16-DoF Allegro-like hand of primitive geoms
  (``envs_assets/allegro_hand.xml``), palm up, with a 6 cm cube.

Actions in ``[-1, 1]`` are absolute position targets of the actuated joints (IsaacGym's default
``useRelativeControl: False``): ``-1`` the lower joint limit, ``+1`` the upper, ``0`` the middle
of the range (the start grasp for the palm-down task), smoothed by ``act_moving_average``
(IsaacGym's ``actionsMovingAverage``, 1.0 = no smoothing). ``use_relative_control=True`` gives
IsaacGym's relative mode, ``target += dof_speed_scale * dt * action``.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import mujoco
import numpy as np
import torch

from roska.envs.assets import robotics_asset, roska_asset
from roska.envs.base import BatchedTask, FieldSpec, actuated_dof_maps
from roska.envs.torch_utils import quat_axis_angle_distance, quat_rotate_many


def look_at_xyaxes(pos: Sequence[float], target: Sequence[float]) -> list[float]:
    """MJCF ``xyaxes`` of a camera at ``pos`` looking at ``target`` with world z up."""
    f = np.asarray(target, float) - np.asarray(pos, float)
    f /= np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(-f, right)
    return [*right.tolist(), *up.tolist()]


def add_camera(spec: mujoco.MjSpec, name: str, pos: Sequence[float], target: Sequence[float]) -> None:
    """Add a fixed world camera ``name`` at ``pos`` looking at ``target``."""
    cam = spec.worldbody.add_camera(name=name, pos=list(pos))
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = look_at_xyaxes(pos, target)
    cam.fovy = 45.0


# -- numpy rotation helpers (resets draw from numpy generators, one per copy) ----------------
def _np_quat_mul_xyzw(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    x1, y1, z1, w1 = a
    x2, y2, z2, w2 = b
    return np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )


def randomize_rotation(u0: float, u1: float) -> np.ndarray:
    """IsaacGymEnvs' ``randomize_rotation``: ``R_x(u0 pi) R_y(u1 pi)`` as an xyzw quaternion."""
    a, b = 0.5 * np.pi * u0, 0.5 * np.pi * u1
    qx = np.array([np.sin(a), 0.0, 0.0, np.cos(a)])
    qy = np.array([0.0, np.sin(b), 0.0, np.cos(b)])
    return _np_quat_mul_xyzw(qx, qy)


def cube_symmetries() -> np.ndarray:
    """The 24 rotations mapping a cube onto itself, as xyzw quaternions ``[24, 4]``."""
    quats = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            mat = np.zeros((3, 3))
            for row, (col, s) in enumerate(zip(perm, signs, strict=True)):
                mat[row, col] = s
            if np.linalg.det(mat) > 0:
                q = np.zeros(4)
                mujoco.mju_mat2Quat(q, mat.reshape(-1))
                quats.append(np.array([q[1], q[2], q[3], q[0]]))
    return np.stack(quats)


HAND_SOURCE = '''\
# {task}: in-hand reorientation of a {cube} cm cube with a {D}-joint hand ({A} actuated), {N} copies.
# Quaternions are (x, y, z, w) as in IsaacGym. World frame: z is up{palm}. All positions,
# orientations and velocities below are in the world frame. One env step lasts self.dt seconds.
# A new random goal orientation is drawn whenever the cube reaches the current one (rotation
# distance {cmp} {tol} rad); the episode ends when the cube falls (farther than {fall} m from
# self.goal_pos) or after {T} steps. The rotation distance (rad) between the cube and the goal:
#   quat_diff = quat_mul(self.object_rot, quat_conjugate(self.goal_rot))
#   rot_dist = 2.0 * torch.asin(torch.clamp(torch.norm(quat_diff[:, 0:3], p=2, dim=-1), max=1.0))
# with quat_mul(a, b) the Hamilton product of xyzw quaternions and quat_conjugate(q) = (-x, -y, -z, w)
# (define such helpers in the reward code: a reward may import only torch, math and typing).
# Attributes a reward function may take as arguments (N = number of copies):
#   self.object_pose        # [N, 7]  cube position (0:3) and orientation quat xyzw (3:7)
#   self.object_pos         # [N, 3]  = object_pose[:, 0:3], m
#   self.object_rot         # [N, 4]  = object_pose[:, 3:7]
#   self.object_linvel      # [N, 3]  cube linear velocity, m/s
#   self.object_angvel      # [N, 3]  cube angular velocity, rad/s
#   self.goal_pose          # [N, 7]  goal position (0:3) and goal orientation quat xyzw (3:7)
#   self.goal_pos           # [N, 3]  = goal_pose[:, 0:3]: where the cube rests in the hand (fixed)
#   self.goal_rot           # [N, 4]  = goal_pose[:, 3:7]: the orientation the cube must reach
#   self.fingertip_state    # [N, {F}, 13]  per fingertip ({tips}): pos 3, quat xyzw 4, lin vel 3, ang vel 3
#   self.fingertip_pos      # [N, {F}, 3]  = fingertip_state[:, :, 0:3]
#   self.dof_pos            # [N, {D}]  hand joint angles, rad ({dof_names})
#   self.dof_vel            # [N, {D}]  hand joint velocities, rad/s
#   self.dof_force          # [N, {D}]  actuator torque at each joint, N m
#   self.dof_limits_lower   # [{D}]  joint lower limits
#   self.dof_limits_upper   # [{D}]  joint upper limits{sensor_line}
#   self.actions            # [N, {A}]  this step's actions in [-1, 1] (position targets of the actuated joints)
#   self.successes          # [N]  goals reached so far in this episode, float
#   self.reset_goal_buf     # [N]  1 where the goal was reached this step (a new goal follows), int64
#   self.progress_buf       # [N]  steps since the episode began, int64
#   self.dt                 # float  seconds per env step

def compute_observations(self):
    quat_diff = quat_mul(self.object_rot, quat_conjugate(self.goal_rot))
    self.obs_buf = torch.cat((
        unscale(self.dof_pos, self.dof_limits_lower, self.dof_limits_upper),
        {vel_scale} * self.dof_vel,
        {ft_scale} * self.dof_force,
        self.object_pose, self.object_linvel, {vel_scale} * self.object_angvel,
        self.goal_pose, quat_diff,{fingertip_obs}
        self.actions), dim=-1)  # [N, {O}]
'''


class HandTask(BatchedTask):
    """Shared machinery of the in-hand reorientation tasks (IsaacGymEnvs' ShadowHand/AllegroHand).

    Subclasses provide :meth:`build_model` (a model with a free-jointed body ``object``, a mocap
    body ``goal`` and the camera ``render_camera``) and the class attributes below.

    Args:
        num_envs, seed, frame_skip, max_episode_steps, nthread: see :class:`BatchedTask`.
        dist_reward_scale: weight of the cube's distance to ``goal_pos`` (IsaacGym ``-10``).
        rot_reward_scale: weight of ``1 / (|rot_dist| + rot_eps)`` (``1``).
        rot_eps: ``0.1``.
        action_penalty_scale: weight of ``sum(actions**2)`` (``-0.0002``).
        success_tolerance: rotation distance (rad) counted as reaching the goal (``0.1``).
        reach_goal_bonus: reward on the step the goal is reached (``250``).
        fall_dist: the cube has fallen when farther than this from ``goal_pos`` (``0.24`` m).
        fall_penalty: reward added when it has fallen (``0``).
        reset_position_noise: half-width of the uniform noise on the cube's start position.
        reset_dof_pos_noise: IsaacGym's ``resetDofPosRandomInterval``: joints start at
            ``default + noise * U(lower - default, upper - default)``.
        reset_dof_vel_noise: half-width of the uniform noise on the start joint velocities.
        use_relative_control: IsaacGym's relative targets instead of absolute ones.
        dof_speed_scale: rad/s per unit action in relative mode (``20``).
        act_moving_average: ``target = a * new + (1 - a) * previous`` (``1``: no smoothing).
        vel_obs_scale: scale of velocities in the observation (``0.2``).
        force_torque_obs_scale: scale of forces and torques in the observation (``10``).
        av_factor: weight of the newest finished episodes in the running average
            ``consecutive_successes`` (IsaacGym's ``averFactor``, ``0.1``), in ``(0, 1]``.

    Attributes:
        consecutive_successes: the task score, a Python float: the running average of the
            final success counts of finished episodes (see the module docstring).
    """

    #: bodies whose state is ``fingertip_state`` (IsaacGym's fingertip handles), in order
    fingertips: ClassVar[tuple[str, ...]] = ()
    #: the observation includes fingertip states and force-torque sensors (IsaacGym's ShadowHand)
    fingertip_obs: ClassVar[bool] = False
    #: a goal counts as reached (``successes``) where ``rot_dist < tol`` (True, Table 4's
    #: ShadowHand and AllegroHand) or ``rot_dist <= tol`` (False, Table 4's ShadowHand-U)
    episode_fitness: ClassVar[str] = "last"
    strict_success: ClassVar[bool] = True
    #: where the ghost goal cube is drawn, relative to ``goal_pos`` (world frame)
    goal_displacement: ClassVar[tuple[float, float, float]] = (0.0, 0.0, 0.12)
    #: the model camera :class:`~roska.envs.gym_api.SingleTaskEnv` renders from
    render_camera: ClassVar[str] = "roska_view"
    cube_size_cm: ClassVar[float] = 5.0
    palm_words: ClassVar[str] = ", the palm faces up"
    #: where the cube is placed at reset (before noise), and IsaacGym's goal_pos (world frame)
    object_start: ClassVar[tuple[float, float, float]] = (0.0, 0.0, 0.0)
    goal_position: ClassVar[tuple[float, float, float]] = (0.0, 0.0, 0.0)

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 8,
        max_episode_steps: int = 600,
        nthread: int = 2,
        *,
        dist_reward_scale: float = -10.0,
        rot_reward_scale: float = 1.0,
        rot_eps: float = 0.1,
        action_penalty_scale: float = -0.0002,
        success_tolerance: float = 0.1,
        reach_goal_bonus: float = 250.0,
        fall_dist: float = 0.24,
        fall_penalty: float = 0.0,
        reset_position_noise: float = 0.01,
        reset_dof_pos_noise: float = 0.2,
        reset_dof_vel_noise: float = 0.0,
        use_relative_control: bool = False,
        dof_speed_scale: float = 20.0,
        act_moving_average: float = 1.0,
        vel_obs_scale: float = 0.2,
        force_torque_obs_scale: float = 10.0,
        av_factor: float = 0.1,
    ) -> None:
        self.dist_reward_scale = float(dist_reward_scale)
        self.rot_reward_scale = float(rot_reward_scale)
        self.rot_eps = float(rot_eps)
        self.action_penalty_scale = float(action_penalty_scale)
        self.success_tolerance = float(success_tolerance)
        self.reach_goal_bonus = float(reach_goal_bonus)
        self.fall_dist = float(fall_dist)
        self.fall_penalty = float(fall_penalty)
        self.reset_position_noise = float(reset_position_noise)
        self.reset_dof_pos_noise = float(reset_dof_pos_noise)
        self.reset_dof_vel_noise = float(reset_dof_vel_noise)
        self.use_relative_control = bool(use_relative_control)
        self.dof_speed_scale = float(dof_speed_scale)
        if not 0.0 < act_moving_average <= 1.0:
            raise ValueError(f"act_moving_average must lie in (0, 1], got {act_moving_average}")
        self.act_moving_average = float(act_moving_average)
        self.vel_obs_scale = float(vel_obs_scale)
        self.force_torque_obs_scale = float(force_torque_obs_scale)
        if not 0.0 < av_factor <= 1.0:
            raise ValueError(f"av_factor must lie in (0, 1], got {av_factor}")
        self.av_factor = float(av_factor)
        self.consecutive_successes = 0.0
        super().__init__(num_envs, seed, frame_skip, max_episode_steps, nthread)
        self._init_layout()
        self.reward_state_spec = self._make_spec()
        self.reset()

    # -- model layout ------------------------------------------------------------------------
    def _init_layout(self) -> None:
        m = self.model
        obj_joint = m.body_jntadr[m.body("object").id]
        if int(m.jnt_type[obj_joint]) != int(mujoco.mjtJoint.mjJNT_FREE):
            raise ValueError(f"{self.name}: body 'object' needs a free joint")
        self._obj_qadr = int(m.jnt_qposadr[obj_joint])
        self._obj_dadr = int(m.jnt_dofadr[obj_joint])
        goal = m.body("goal")
        if m.body_mocapid[goal.id] < 0:
            raise ValueError(f"{self.name}: body 'goal' must be a mocap body")
        self._goal_mocap = int(m.body_mocapid[goal.id])
        # hand DOFs: every hinge/slide joint, in joint order (IsaacGym's DOF order); mujoco's
        # enums no longer compare equal to numpy ints (mujoco >= 3.12), hence int()
        kinds = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        hand = [j for j in range(m.njnt) if int(m.jnt_type[j]) in kinds]
        self.D = len(hand)
        self.dof_names = [m.joint(j).name for j in hand]
        self._hand_qadr = torch.tensor(m.jnt_qposadr[hand], dtype=torch.long)
        self._hand_dadr = torch.tensor(m.jnt_dofadr[hand], dtype=torch.long)
        self._hand_qadr_np = self._hand_qadr.numpy()
        self._hand_dadr_np = self._hand_dadr.numpy()
        self.dof_limits_lower = torch.tensor(m.jnt_range[hand, 0], dtype=torch.float32)
        self.dof_limits_upper = torch.tensor(m.jnt_range[hand, 1], dtype=torch.float32)
        act_qadr, _, self._act_of_dof = actuated_dof_maps(m)
        self.A = len(act_qadr)
        qadr_to_dof = {int(q): i for i, q in enumerate(self._hand_qadr_np)}
        self.actuated_dof_indices = torch.tensor(
            [qadr_to_dof[int(q)] for q in act_qadr], dtype=torch.long
        )
        self._act_lower = self.dof_limits_lower[self.actuated_dof_indices].double()
        self._act_upper = self.dof_limits_upper[self.actuated_dof_indices].double()
        # fingertip sensors (added by _add_sensors), a contiguous block of sensordata
        self.F = len(self.fingertips)
        self._ft_adr = int(m.sensor("roska_ft0_pos").adr[0])
        self._fs_adr = int(m.sensor("roska_ft0_force").adr[0]) if self.fingertip_obs else -1
        self._qfrc = self.batch.bind("qfrc_actuator")
        self._sensordata = self.batch.bind("sensordata")
        self._mocap_pos = self.batch.bind("mocap_pos")
        self._mocap_quat = self.batch.bind("mocap_quat")
        self._displacement = torch.tensor(self.goal_displacement, dtype=torch.float32)
        self._init_start_state()

        N = self.num_envs
        z = torch.zeros
        self.object_pose = z(N, 7)
        self.goal_pose = torch.cat(
            [self._goal_start_pos.expand(N, 3), torch.tensor([0.0, 0.0, 0.0, 1.0]).expand(N, 4)], -1
        )
        self.fingertip_state = z(N, self.F, 13)
        self.dof_pos = z(N, self.D)
        self.dof_vel = z(N, self.D)
        self.dof_force = z(N, self.D)
        self.vec_sensor_tensor = z(N, 6 * self.F)
        self.actions = z(N, self.A)
        self.successes = z(N)
        self.reset_goal_buf = z(N, dtype=torch.long)
        self.obs_buf = z(N, self.observation_dim)
        self._goal_dist = z(N)
        self._prev_targets = torch.zeros(N, self.A, dtype=torch.float64)
        self._split_poses()

    def _init_start_state(self) -> None:
        """Start pose of hand and cube; subclasses with their own start grasp override this.

        Sets ``_default_dof_pos [D]`` (joint angles before noise), ``_start_targets [A]`` (or
        ``None``: the start joint angles), ``_action_zero [A]`` (the target of action 0),
        ``_object_start_pos [3]``, ``_object_start_rot`` (``None``: random) and
        ``_goal_start_pos [3]``.
        """
        lo, hi = self.dof_limits_lower.double(), self.dof_limits_upper.double()
        self._default_dof_pos = torch.zeros(self.D, dtype=torch.float64).clamp(lo, hi)
        self._start_targets: torch.Tensor | None = None
        self._action_zero = (self._act_lower + self._act_upper) / 2
        self._object_start_pos = torch.tensor(self.object_start, dtype=torch.float64)
        self._object_start_rot: torch.Tensor | None = None
        self._goal_start_pos = torch.tensor(self.goal_position, dtype=torch.float32)

    @classmethod
    def _add_sensors(cls, spec: mujoco.MjSpec) -> None:
        """Fingertip frame sensors (pos, quat, lin/ang vel) and, with fingertip_obs, F/T sensors."""
        S = mujoco.mjtSensor
        for i, body in enumerate(cls.fingertips):
            for kind, typ in (
                ("pos", S.mjSENS_FRAMEPOS),
                ("quat", S.mjSENS_FRAMEQUAT),
                ("linvel", S.mjSENS_FRAMELINVEL),
                ("angvel", S.mjSENS_FRAMEANGVEL),
            ):
                spec.add_sensor(
                    name=f"roska_ft{i}_{kind}", type=typ, objtype=mujoco.mjtObj.mjOBJ_BODY, objname=body
                )
        if cls.fingertip_obs:
            for i, body in enumerate(cls.fingertips):
                site = spec.body(body).add_site(name=f"roska_ft{i}_site", size=[0.003] * 3)
                site.group = 5
                for kind, typ in (("force", S.mjSENS_FORCE), ("torque", S.mjSENS_TORQUE)):
                    spec.add_sensor(
                        name=f"roska_ft{i}_{kind}", type=typ, objtype=mujoco.mjtObj.mjOBJ_SITE,
                        objname=site.name,
                    )

    @property
    def action_dim(self) -> int:
        return self.A

    @property
    def observation_dim(self) -> int:
        extra = 19 * self.F if self.fingertip_obs else 0
        return 3 * self.D + 13 + 11 + extra + self.A

    def _make_spec(self) -> dict[str, FieldSpec]:
        D, F, A = self.D, self.F, self.A
        f = FieldSpec
        spec = {
            "object_pose": f((7,), doc="pos 3, quat xyzw 4"),
            "object_pos": f((3,)),
            "object_rot": f((4,)),
            "object_linvel": f((3,)),
            "object_angvel": f((3,)),
            "goal_pose": f((7,)),
            "goal_pos": f((3,)),
            "goal_rot": f((4,)),
            "fingertip_state": f((F, 13)),
            "fingertip_pos": f((F, 3)),
            "dof_pos": f((D,)),
            "dof_vel": f((D,)),
            "dof_force": f((D,)),
            "dof_limits_lower": f((D,), batched=False),
            "dof_limits_upper": f((D,), batched=False),
        }
        if self.fingertip_obs:
            spec["vec_sensor_tensor"] = f((6 * F,))
        spec.update(
            {
                "actions": f((A,)),
                "successes": f(()),
                "reset_goal_buf": f((), dtype=torch.int64),
                "progress_buf": f((), dtype=torch.int64),
                "dt": f((), kind="float"),
            }
        )
        return spec

    @property
    def reward_state(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self.reward_state_spec}

    def source_text(self) -> str:
        sensor_line = (
            f"\n#   self.vec_sensor_tensor  # [N, {6 * self.F}]  force (3) and torque (3) at each fingertip's"
            " joint, in the fingertip frame"
            if self.fingertip_obs
            else ""
        )
        fingertip_obs = (
            f"\n        self.fingertip_state.reshape(-1, {13 * self.F}),"
            f" {self.force_torque_obs_scale} * self.vec_sensor_tensor,"
            if self.fingertip_obs
            else ""
        )
        short = [n.split(":")[-1] for n in self.dof_names]
        return HAND_SOURCE.format(
            task=self.name,
            cube=f"{self.cube_size_cm:g}",
            D=self.D,
            A=self.A,
            N="N",
            F=self.F,
            palm=self.palm_words,
            tol=self.success_tolerance,
            cmp="<" if self.strict_success else "<=",
            fall=self.fall_dist,
            T=self.max_episode_steps,
            tips=", ".join(n.split(":")[-1] for n in self.fingertips),
            dof_names=" ".join(short),
            sensor_line=sensor_line,
            vel_scale=self.vel_obs_scale,
            ft_scale=self.force_torque_obs_scale,
            fingertip_obs=fingertip_obs,
            O=self.observation_dim,
        )

    # -- dynamics ----------------------------------------------------------------------------
    def _sample_object_rot(self, u: np.ndarray) -> np.ndarray:
        """Start orientation (xyzw) of the cube from uniforms ``u [2]`` in ``[-1, 1]``."""
        return randomize_rotation(u[0], u[1])

    def _reset_state(self, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        D = self.D
        lo = self.dof_limits_lower.double().numpy()
        hi = self.dof_limits_upper.double().numpy()
        default = self._default_dof_pos.numpy()
        obj_pos0 = self._object_start_pos.numpy()
        goal_rots = np.empty((len(ids), 4))
        for k, (i, rng) in enumerate(zip(ids, rngs, strict=True)):
            # one fixed layout of draws per copy: object pos 3, object rot 2, goal rot 2,
            # joint angles D, joint velocities D (IsaacGym's reset_idx order)
            u = rng.uniform(-1.0, 1.0, 7 + 2 * D)
            rand_delta = (lo - default) + (hi - lo) * 0.5 * (u[7 : 7 + D] + 1.0)
            pos = default + self.reset_dof_pos_noise * rand_delta
            self._qpos[i, self._hand_qadr_np] = pos
            self._qvel[i, self._hand_dadr_np] = self.reset_dof_vel_noise * u[7 + D :]
            o = self._obj_qadr
            self._qpos[i, o : o + 3] = obj_pos0 + self.reset_position_noise * u[0:3]
            rot = self._sample_object_rot(u[3:5])
            self._qpos[i, o + 3 : o + 7] = [rot[3], rot[0], rot[1], rot[2]]
            self._qvel[i, self._obj_dadr : self._obj_dadr + 6] = 0.0
            goal_rots[k] = randomize_rotation(u[5], u[6])
            if self._start_targets is None:
                targets = torch.from_numpy(pos[self.actuated_dof_indices.numpy()])
            else:
                targets = self._start_targets
            self._prev_targets[i] = targets
        self._ctrl[np.ix_(ids, self._act_of_dof)] = self._prev_targets[torch.from_numpy(ids)].numpy()
        self._set_goal_rot(ids, torch.from_numpy(goal_rots).float())
        # a new episode: no goal reached yet (new tensors: earlier ones may be held elsewhere)
        rows = torch.from_numpy(ids)
        self.successes = self.successes.clone()
        self.successes[rows] = 0.0
        self.reset_goal_buf = self.reset_goal_buf.clone()
        self.reset_goal_buf[rows] = 0

    def _set_goal_rot(self, ids: np.ndarray, rots: torch.Tensor) -> None:
        """New goal orientations ``rots [len(ids), 4]`` (xyzw) for copies ``ids``; moves the ghost."""
        goal_pose = self.goal_pose.clone()
        goal_pose[torch.from_numpy(ids), 3:7] = rots
        self.goal_pose = goal_pose
        self._split_poses()
        ghost = (self._goal_start_pos + self._displacement).double().numpy()
        self._mocap_pos[ids, self._goal_mocap] = ghost
        r = rots.double().numpy()
        self._mocap_quat[ids, self._goal_mocap] = np.stack([r[:, 3], r[:, 0], r[:, 1], r[:, 2]], -1)

    def _split_poses(self) -> None:
        self.goal_pos = self.goal_pose[:, 0:3]
        self.goal_rot = self.goal_pose[:, 3:7]
        self.object_pos = self.object_pose[:, 0:3]
        self.object_rot = self.object_pose[:, 3:7]
        self.fingertip_pos = self.fingertip_state[:, :, 0:3]

    def _targets(self, actions: torch.Tensor) -> torch.Tensor:
        """Position targets ``[N, A]`` (float64) of the actuated joints for ``actions [N, A]``."""
        lo, hi = self._act_lower, self._act_upper
        a = actions.double()
        if self.use_relative_control:
            targets = self._prev_targets + self.dof_speed_scale * self.dt * a
        else:
            # piecewise linear: -1 -> lower, 0 -> _action_zero, +1 -> upper (for a zero at the
            # middle of the range this is IsaacGym's scale(actions, lower, upper))
            zero = self._action_zero
            targets = torch.where(a >= 0, zero + a * (hi - zero), zero + a * (zero - lo))
            ma = self.act_moving_average
            targets = ma * targets + (1.0 - ma) * self._prev_targets
        return torch.minimum(torch.maximum(targets, lo), hi)

    def _apply_actions(self, actions: torch.Tensor) -> None:
        # Goals reached on the previous step are replaced before the physics runs, as in
        # IsaacGym's pre_physics_step: the reward of that step still saw the goal it reached.
        hit = np.flatnonzero(self.reset_goal_buf.numpy())
        if hit.size:
            rots = np.stack([randomize_rotation(*self._rngs[i].uniform(-1.0, 1.0, 2)) for i in hit])
            self._set_goal_rot(hit, torch.from_numpy(rots).float())
            self.reset_goal_buf = torch.zeros_like(self.reset_goal_buf)
        self.actions = actions
        targets = self._targets(actions)
        self._prev_targets = targets
        self._ctrl[:, self._act_of_dof] = targets.numpy()

    def _compute(self, ids: torch.Tensor | None) -> None:
        # The arithmetic of IsaacGymEnvs' compute_full_state (the source text), operation for
        # operation, so every value is the same bit for bit: the exactly rounded operations (+, -,
        # *, /, copies, casts) in numpy, which costs a fraction of a torch call at these sizes,
        # the others (cross products, sums, norms, asin) torch's, on tensors of the same layouts.
        # Every field is a new tensor each step (callers keep them).
        N, F, D = self.num_envs, self.F, self.D
        qpos_raw = self._qpos
        # (torch's cast, whose layout the views below keep, as before)
        qvel_t = torch.from_numpy(self._qvel).float()
        qvel = qvel_t.numpy()
        o, v = self._obj_qadr, self._obj_dadr
        pose = np.empty((N, 7), np.float32)
        pose[:, 0:3] = qpos_raw[:, o : o + 3]
        pose[:, 3:6] = qpos_raw[:, o + 4 : o + 7]  # MuJoCo's (w, x, y, z) as (x, y, z, w)
        pose[:, 6] = qpos_raw[:, o + 3]
        obj_rot = pose[:, 3:7]
        self.object_pose = torch.from_numpy(pose)
        self.object_linvel = qvel_t[:, v : v + 3]
        # MuJoCo's free joint holds the angular velocity in the body frame; IsaacGym's root
        # state holds it in the world frame.
        angvel = quat_rotate_many(obj_rot, np.ascontiguousarray(qvel[None, :, v + 3 : v + 6]))[0]
        self.object_angvel = torch.from_numpy(angvel)
        # sensordata and qfrc_actuator are read-only outputs of the batch: copy the slices
        a = self._ft_adr
        ft = self._sensordata[:, a : a + 13 * F].reshape(N, F, 13)
        tips = np.empty((N, F, 13), np.float32)
        tips[..., 0:3] = ft[..., 0:3]
        tips[..., 3:6] = ft[..., 4:7]
        tips[..., 6] = ft[..., 3]
        tips[..., 7:13] = ft[..., 7:13]
        self.fingertip_state = torch.from_numpy(tips)
        if self.fingertip_obs:
            b = self._fs_adr
            sensors = np.array(self._sensordata[:, b : b + 6 * F], np.float32)
            self.vec_sensor_tensor = torch.from_numpy(sensors)
        dof_pos = qpos_raw[:, self._hand_qadr_np].astype(np.float32, order="C")
        self.dof_pos = torch.from_numpy(dof_pos)
        self.dof_vel = qvel_t[:, self._hand_dadr]
        dof_vel = self.dof_vel.numpy()
        # (numpy's fancy index leaves this one column-major, as it always was)
        dof_force = self._qfrc[:, self._hand_dadr_np].astype(np.float32)
        self.dof_force = torch.from_numpy(dof_force)
        self._split_poses()
        goal = self.goal_pose.numpy()
        to_goal = torch.from_numpy(pose[:, 0:3] - goal[:, 0:3])
        self._goal_dist = torch.linalg.vector_norm(to_goal, 2, -1)
        diff = _quat_mul_conj(obj_rot, goal[:, 3:7])
        if ids is None:
            # quat_axis_angle_distance(object_rot, goal_rot), from the same quat_diff
            sin_half = torch.linalg.vector_norm(torch.from_numpy(diff)[:, 0:3], 2.0, -1).numpy()
            half = torch.asin(torch.from_numpy(np.minimum(sin_half, 1.0))).numpy()
            rot_dist = torch.from_numpy(2.0 * half)
            tol = self.success_tolerance
            hit = rot_dist < tol if self.strict_success else rot_dist <= tol
            self.reset_goal_buf = hit.long()
            self.successes = self.successes + hit.float()
        else:  # after a reset of copies ids (their counters were cleared by _reset_state)
            self.actions = self.actions.clone()
            self.actions[ids] = 0.0
        lower, upper = self.dof_limits_lower.numpy(), self.dof_limits_upper.numpy()
        vel_scale = np.float32(self.vel_obs_scale)
        ft_scale = np.float32(self.force_torque_obs_scale)
        obs = np.empty((N, self.observation_dim), np.float32)
        np.divide(2.0 * dof_pos - upper - lower, upper - lower, out=obs[:, 0:D])
        np.multiply(dof_vel, vel_scale, out=obs[:, D : 2 * D])
        np.multiply(dof_force, ft_scale, out=obs[:, 2 * D : 3 * D])
        k = 3 * D
        obs[:, k : k + 7] = pose
        obs[:, k + 7 : k + 10] = qvel[:, v : v + 3]
        np.multiply(angvel, vel_scale, out=obs[:, k + 10 : k + 13])
        obs[:, k + 13 : k + 20] = goal
        obs[:, k + 20 : k + 24] = diff
        k += 24
        if self.fingertip_obs:
            obs[:, k : k + 13 * F] = tips.reshape(N, 13 * F)
            np.multiply(sensors, ft_scale, out=obs[:, k + 13 * F : k + 19 * F])
            k += 19 * F
        obs[:, k:] = self.actions.numpy()
        self.obs_buf = torch.from_numpy(obs)

    def _observation(self) -> torch.Tensor:
        return self.obs_buf

    def _task_score(self) -> torch.Tensor:
        """Per-step quantity ``[N]``: ``successes``, the goals reached so far in the episode."""
        return self.successes

    def _episode_score(self, step_score: torch.Tensor, done: torch.Tensor) -> torch.Tensor:
        """Update ``consecutive_successes`` with the episodes ending now; report it ``[N]``.

        ``step_score`` holds the ending episodes' final success counts (this step's goal
        included; 0 for an unstable copy, set by :meth:`step`).
        """
        num_resets = int(done.sum())
        if num_resets > 0:
            finished = float(step_score[done].double().sum())
            a = self.av_factor
            self.consecutive_successes = (
                a * finished / num_resets + (1.0 - a) * self.consecutive_successes
            )
        return torch.full((self.num_envs,), self.consecutive_successes, dtype=torch.float32)

    def _reset_episode_scores(self) -> None:
        self.consecutive_successes = 0.0

    def _terminated(self) -> torch.Tensor:
        return self._goal_dist >= self.fall_dist

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """IsaacGymEnvs' ``compute_hand_reward`` (ShadowHand and AllegroHand), term by term.

        ``goal_dist = |object_pos - goal_pos|``, ``rot_dist`` the rotation angle between
        ``object_rot`` and ``goal_rot``. Terms are signed contributions and
        ``total = sum(terms)``:

        * ``dist_rew = goal_dist * dist_reward_scale``
        * ``rot_rew = 1 / (|rot_dist| + rot_eps) * rot_reward_scale``
        * ``action_penalty = sum(actions**2) * action_penalty_scale``
        * ``reach_goal_bonus = reach_goal_bonus`` where ``|rot_dist| <= success_tolerance``
        * ``fall_penalty = fall_penalty`` where ``goal_dist >= fall_dist``

        Args:
            state: reward-input state (default: the current one).

        Returns:
            ``(total [N], {term: [N]})``.
        """
        s = self.reward_state if state is None else state
        goal_dist = torch.norm(s["object_pos"] - s["goal_pos"], p=2, dim=-1)
        rot_dist = quat_axis_angle_distance(s["object_rot"], s["goal_rot"])
        zero = torch.zeros_like(goal_dist)
        terms = {
            "dist_rew": goal_dist * self.dist_reward_scale,
            "rot_rew": 1.0 / (torch.abs(rot_dist) + self.rot_eps) * self.rot_reward_scale,
            "action_penalty": torch.sum(s["actions"] ** 2, dim=-1) * self.action_penalty_scale,
            "reach_goal_bonus": torch.where(
                torch.abs(rot_dist) <= self.success_tolerance, zero + self.reach_goal_bonus, zero
            ),
            "fall_penalty": torch.where(goal_dist >= self.fall_dist, zero + self.fall_penalty, zero),
        }
        total = torch.stack(list(terms.values())).sum(0)
        return total, terms


def _quat_mul_conj(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``quat_mul(a, quat_conjugate(b))`` ``[N, 4]`` (float32, C-contiguous) of xyzw ``a, b
    [N, 4]``: the operations of :func:`~roska.envs.torch_utils.quat_mul`, in numpy (all exactly
    rounded, so the same bits)."""
    x1, y1, z1, w1 = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
    x2, y2, z2, w2 = -b[:, 0], -b[:, 1], -b[:, 2], b[:, 3]
    out = np.empty(a.shape, np.float32)
    out[:, 0] = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    out[:, 1] = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    out[:, 2] = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    out[:, 3] = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    return out


# -- Shadow hand ---------------------------------------------------------------------------------
SHADOW_FINGERTIPS = (
    "robot0:ffdistal",
    "robot0:mfdistal",
    "robot0:rfdistal",
    "robot0:lfdistal",
    "robot0:thdistal",
)
#: gymnasium-robotics' hand mount is at z = 0.15 m; roska raises the hand, cube and goal by this
SHADOW_LIFT = 0.35


def shadow_hand_spec(palm_down: bool = False) -> mujoco.MjSpec:
    """gymnasium-robotics' Shadow hand with its block, raised by :data:`SHADOW_LIFT`.

    The block's goal twin (``target``, a free body there) becomes the mocap body ``goal``.

    Args:
        palm_down: turn the hand 180 degrees about its forearm (world y) axis.
    """
    spec = mujoco.MjSpec.from_file(robotics_asset("hand", "manipulate_block.xml"))
    spec.modelname = "roska_shadow_hand"
    mount = spec.body("robot0:hand mount")
    mount.pos = [mount.pos[0], mount.pos[1], mount.pos[2] + SHADOW_LIFT]
    if palm_down:
        if mount.alt.type != mujoco.mjtOrientation.mjORIENTATION_EULER:
            raise RuntimeError("the Shadow hand mount is expected to be oriented by Euler angles")
        q_old = np.zeros(4)
        mujoco.mju_euler2Quat(q_old, np.asarray(mount.alt.euler, float), "xyz")
        q_new = np.zeros(4)
        mujoco.mju_mulQuat(q_new, np.array([0.0, 0.0, 1.0, 0.0]), q_old)  # 180 deg about world y
        # The XML orients the mount by Euler angles, which override quat unless switched off.
        mount.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
        mount.quat = q_new
    for name in ("object", "target"):
        b = spec.body(name)
        b.pos = [b.pos[0], b.pos[1], b.pos[2] + SHADOW_LIFT]
    target = spec.body("target")
    spec.delete(spec.joint("target:joint"))
    target.name = "goal"
    target.mocap = True
    return spec


class ShadowHandTask(HandTask):
    """Shadow Dexterous Hand, palm up: 24 joints, 20 actuators; observation 211 (Table 4: 211).

    The observation is IsaacGym's ``full_state`` layout: joint angles (scaled), velocities and
    actuator torques (24 each), cube pose and velocities (13), goal pose and relative rotation
    (11), the five fingertips' states (65) and force-torque sensors (30), actions (20).
    """

    name = "shadow_hand"
    description = "To make the shadow hand spin the object to a target orientation"
    fingertips = SHADOW_FINGERTIPS
    fingertip_obs = True
    strict_success = True
    goal_displacement = (0.0, -0.06, 0.14)
    cube_size_cm = 5.0
    #: where the block is dropped at reset (3 cm above where it rests on the palm)
    object_start = (1.0, 0.87, 0.2 + SHADOW_LIFT)
    #: IsaacGym's goal_pos: where the block rests on the palm (measured by a drop)
    goal_position = (1.0, 0.87, 0.167 + SHADOW_LIFT)
    camera_pos: ClassVar[tuple[float, float, float]] = (1.32, 0.5, 0.78)
    camera_target: ClassVar[tuple[float, float, float]] = (1.0, 0.9, 0.55)

    def build_model(self) -> mujoco.MjModel:
        spec = self._build_spec()
        return spec.compile()

    def _build_spec(self, palm_down: bool = False) -> mujoco.MjSpec:
        spec = shadow_hand_spec(palm_down=palm_down)
        self._add_sensors(spec)
        add_camera(spec, self.render_camera, self.camera_pos, self.camera_target)
        return spec


#: the palm-down grasp: actuator targets found by a small cross-entropy search that maximised how
#: long a settled cube stays in the hand under constant targets (it holds > 10 s, also under 5 %
#: action noise). Order: WRJ1 WRJ0 FFJ3 FFJ2 FFJ1 MFJ3 MFJ2 MFJ1 RFJ3 RFJ2 RFJ1 LFJ4 LFJ3 LFJ2
#: LFJ1 THJ4 THJ3 THJ2 THJ1 THJ0 (gymnasium-robotics' actuator order).
UPSIDE_DOWN_GRASP_TARGETS = (
    0.14, -0.016, -0.245, 1.571, 1.01, 0.0, 1.571, 1.01, 0.245, 1.571, 1.01,
    0.516, 0.245, 1.571, 1.01, 0.943, 0.999, 0.209, -0.226, -0.152,
)  # fmt: skip
#: where the cube is placed under the palm before the fingers close on it
UPSIDE_DOWN_CUBE_START = (1.009, 0.90, 0.473)


class ShadowHandUpsideDownTask(ShadowHandTask):
    """Shadow hand with the palm facing down, holding the cube against gravity (Table 4: 211, 20).

    The model is ``shadow_hand``'s turned 180 degrees about the forearm with ``mujoco.MjSpec``.
    **Start grasp**: at construction, a short settle finds it once: the cube is placed under the
    palm with gravity compensated, the fingers close on it for 0.8 s under
    :data:`UPSIDE_DOWN_GRASP_TARGETS`, then gravity acts for 2 s; the settled joint angles and
    cube pose are every episode's start. Each reset turns the cube by one of the 24 rotations
    that map a cube onto itself (same contacts, different face up), draws a random goal, and
    (by default) adds no joint noise, which could break the grasp. Action 0 maps to the grasp
    targets (``hold_grasp_at_zero_action``), so a zero action holds the cube; ``-1``/``+1``
    still reach the joint limits.

    Args:
        hold_grasp_at_zero_action: ``False`` maps action 0 to the middle of each joint's range,
            as IsaacGym's ``scale`` does (the hand then opens and drops the cube).
        **kwargs: see :class:`HandTask`.
    """

    name = "shadow_hand_upside_down"
    description = (
        "To make the shadow hand, whose palm faces down, spin the object to a target orientation"
    )
    strict_success = False
    palm_words = ", the palm faces down (the hand holds the cube from above)"
    goal_displacement = (0.0, -0.19, 0.0)
    camera_pos = (1.36, 0.6, 0.33)
    camera_target = (1.0, 0.86, 0.47)

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 8,
        max_episode_steps: int = 600,
        nthread: int = 2,
        *,
        reset_position_noise: float = 0.0,
        reset_dof_pos_noise: float = 0.0,
        hold_grasp_at_zero_action: bool = True,
        **kwargs: Any,
    ) -> None:
        self.hold_grasp_at_zero_action = bool(hold_grasp_at_zero_action)
        super().__init__(
            num_envs,
            seed,
            frame_skip,
            max_episode_steps,
            nthread,
            reset_position_noise=reset_position_noise,
            reset_dof_pos_noise=reset_dof_pos_noise,
            **kwargs,
        )

    def build_model(self) -> mujoco.MjModel:
        spec = self._build_spec(palm_down=True)
        spec.body("object").gravcomp = 1.0  # compiled in, so that it can be switched off below
        model = spec.compile()
        self._grasp_qpos = self._settle(model)
        model.body_gravcomp[model.body("object").id] = 0.0
        return model

    @staticmethod
    def _settle(model: mujoco.MjModel) -> np.ndarray:
        """Close the fingers on a floating cube, then let gravity act; returns the final qpos."""
        obj = model.body("object").id
        data = mujoco.MjData(model)
        adr = model.jnt_qposadr[model.body_jntadr[obj]]
        data.qpos[adr : adr + 3] = UPSIDE_DOWN_CUBE_START
        data.qpos[adr + 3 : adr + 7] = [1.0, 0.0, 0.0, 0.0]
        data.ctrl[:] = UPSIDE_DOWN_GRASP_TARGETS
        mujoco.mj_forward(model, data)
        model.body_gravcomp[obj] = 1.0
        for _ in range(400):
            mujoco.mj_step(model, data)
        model.body_gravcomp[obj] = 0.0
        for _ in range(1000):
            mujoco.mj_step(model, data)
        if data.qpos[adr + 2] < UPSIDE_DOWN_CUBE_START[2] - 0.03:
            raise RuntimeError("shadow_hand_upside_down: the start grasp did not hold the cube")
        return data.qpos.copy()

    def _init_start_state(self) -> None:
        super()._init_start_state()
        q = self._grasp_qpos
        self._default_dof_pos = torch.from_numpy(q[self._hand_qadr_np].copy())
        # actions[:, i] drives actuator _act_of_dof[i]
        grasp = torch.tensor(UPSIDE_DOWN_GRASP_TARGETS, dtype=torch.float64)
        self._start_targets = grasp[torch.from_numpy(self._act_of_dof)]
        if self.hold_grasp_at_zero_action:
            self._action_zero = self._start_targets.clone()
        o = self._obj_qadr
        self._object_start_pos = torch.from_numpy(q[o : o + 3].copy())
        w, x, y, z = q[o + 3 : o + 7]
        self._object_start_rot = torch.tensor([x, y, z, w], dtype=torch.float64)
        self._goal_start_pos = self._object_start_pos.float()
        self._symmetries = cube_symmetries()

    def _sample_object_rot(self, u: np.ndarray) -> np.ndarray:
        # the settled orientation turned by one of the cube's 24 symmetries (in its own frame)
        k = min(int((u[0] + 1.0) * 12.0), 23)
        settled = self._object_start_rot
        assert settled is not None  # set by _init_start_state
        return _np_quat_mul_xyzw(settled.numpy(), self._symmetries[k])


# -- Allegro hand --------------------------------------------------------------------------------
class AllegroHandTask(HandTask):
    """roska's Allegro-like hand (``envs_assets/allegro_hand.xml``): 16 joints, all actuated.

    Observation 88 as IsaacGym's AllegroHand ``full_state`` (Table 4: 88): joint angles
    (scaled), velocities and actuator torques (16 each), cube pose and velocities (13), goal pose
    and relative rotation (11), actions (16); no fingertip states (IsaacGym's has none either),
    though ``fingertip_state`` is in the reward-input state. Control at 31.25 Hz (frame skip 16
    of 2 ms; IsaacGym: 30 Hz).
    """

    name = "allegro_hand"
    description = "To make the hand spin the object to a target orientation"
    fingertips = ("allegro:index_tip", "allegro:middle_tip", "allegro:ring_tip", "allegro:thumb_tip")
    fingertip_obs = False
    strict_success = True
    goal_displacement = (0.16, 0.0, 0.06)
    cube_size_cm = 6.0
    object_start = (0.0, 0.045, 0.561)
    #: where the cube rests on the palm
    goal_position = (0.0, 0.045, 0.541)

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 16,
        max_episode_steps: int = 600,
        nthread: int = 2,
        **kwargs: Any,
    ) -> None:
        super().__init__(num_envs, seed, frame_skip, max_episode_steps, nthread, **kwargs)

    def build_model(self) -> mujoco.MjModel:
        spec = mujoco.MjSpec.from_file(roska_asset("allegro_hand.xml"))
        self._add_sensors(spec)
        add_camera(spec, self.render_camera, (-0.3, -0.3, 0.8), (0.0, -0.02, 0.53))
        return spec.compile()
