"""Natively batched MuJoCo tasks: one ``MjModel``, ``N`` simulations stepped by ``mujoco.batch``.

A :class:`BatchedTask` is the core every adapter (Gymnasium vector env, single rendering env,
torchrl env) stands on. It speaks torch on the CPU and never resets on its own: the adapters decide
when (Gymnasium: same-step auto-reset; torchrl: the collector's partial ``_reset``).

Each step yields, besides the observation,

* the **reward-input state** (:attr:`BatchedTask.reward_state`): named batched tensors with the
  names and layouts of IsaacGymEnvs' attributes for the task, the only inputs a reward function
  may take (their specs are :attr:`BatchedTask.reward_state_spec`);
* the **task score** (the paper's fitness ``F``, Table 4), per copy and step, on the scale of
  the paper's MTS: its mean over all copies and steps of an epoch is that epoch's score. For
  most tasks it is a per-step quantity (:meth:`BatchedTask._task_score`); tasks whose fitness
  is judged per episode (drawer opened, goals reached) report a statistic of the episodes
  finished so far instead (:meth:`BatchedTask._episode_score`), updated on the step an
  episode ends, before the adapter resets the copy;
* the **human reward**: a port of IsaacGymEnvs' hand-designed reward, ``(total, {name: term})``.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar, TypeVar

import mujoco
import mujoco.batch
import numpy as np
import torch

RewardFn = Callable[..., tuple[torch.Tensor, dict[str, torch.Tensor]]]


@dataclasses.dataclass(frozen=True)
class FieldSpec:
    """Layout of one reward-input field.

    Attributes:
        shape: per-copy shape; the batched tensor is ``[N, *shape]`` (``()`` means ``[N]``).
            Ignored when ``kind == "float"``.
        batched: ``False`` for per-task constants without a batch dimension (joint limits).
        dtype: the tensor's dtype (float32, or int64 for counters such as ``progress_buf``).
        kind: ``"tensor"`` (a float32 torch tensor) or ``"float"`` (a Python float, e.g. ``dt``).
        doc: one line for the environment source text.
    """

    shape: tuple[int, ...]
    kind: str = "tensor"
    doc: str = ""
    batched: bool = True
    dtype: torch.dtype = torch.float32

    def full_shape(self, num_envs: int) -> tuple[int, ...]:
        """Shape of the tensor for ``num_envs`` copies (``()`` for a float field)."""
        if self.kind == "float":
            return ()
        return (num_envs, *self.shape) if self.batched else tuple(self.shape)

    def annotation(self) -> str:
        """The TorchScript type a reward function's parameter must carry for this field."""
        return "float" if self.kind == "float" else "torch.Tensor"


Size = int | str


@dataclasses.dataclass(frozen=True)
class Field:
    """One row of a task's reward-input field table (declared once per task, as data).

    The spec (:attr:`BatchedTask.reward_state_spec`), the buffers' allocation, the reward state
    and the attribute list of the source text are all derived from a task's table. Sizes that
    depend on the model are named (``"D"``: the DOFs) and resolved per instance.

    Attributes:
        name: the attribute's name (``self.<name>``, IsaacGymEnvs' name).
        shape: per-copy shape, ints or size names (``()`` means ``[N]``).
        doc: one line for the source text; ``{name}`` fields are filled from the sizes.
        batched: ``False`` for per-task constants without a batch dimension (joint limits).
        dtype: the tensor's dtype.
        kind: ``"tensor"`` or ``"float"`` (a Python float, e.g. ``dt``).
    """

    name: str
    shape: tuple[Size, ...] = ()
    doc: str = ""
    batched: bool = True
    dtype: torch.dtype = torch.float32
    kind: str = "tensor"

    def spec(self, sizes: Mapping[str, int]) -> FieldSpec:
        """The :class:`FieldSpec` of this row with its named sizes resolved."""
        shape = tuple(int(sizes[d]) if isinstance(d, str) else int(d) for d in self.shape)
        return FieldSpec(
            shape=shape,
            kind=self.kind,
            doc=self.doc.format(**sizes),
            batched=self.batched,
            dtype=self.dtype,
        )


def field_specs(fields: Sequence[Field], sizes: Mapping[str, int]) -> dict[str, FieldSpec]:
    """``{name: FieldSpec}`` of a field table (names must be unique)."""
    specs = {f.name: f.spec(sizes) for f in fields}
    if len(specs) != len(fields):
        raise ValueError("duplicate field names in a reward-input table")
    return specs


def shape_text(spec: FieldSpec) -> str:
    """The shape as the source text writes it: ``[N, 3]``, ``[N]``, ``[8]`` or ``float``."""
    if spec.kind == "float":
        return "float"
    dims = (["N"] if spec.batched else []) + [str(d) for d in spec.shape]
    return "[" + ", ".join(dims) + "]"


def field_lines(specs: Mapping[str, FieldSpec], indent: str = "#   ") -> str:
    """The source text's attribute list: ``#   self.<name>  # [N, ...]  doc``, one per field.

    A dtype other than float32 is named after the doc (``(float64)``, ``(int64)``).
    """
    width = max(len(n) for n in specs) + len("self.") + 2
    lines = []
    for name, spec in specs.items():
        doc = spec.doc
        if spec.kind == "tensor" and spec.dtype != torch.float32:
            doc = f"{doc} ({str(spec.dtype).removeprefix('torch.')})".strip()
        lines.append(f"{indent}{'self.' + name:<{width}}# {shape_text(spec):<9} {doc}".rstrip())
    return "\n".join(lines)


def allocate_fields(obj: object, specs: Mapping[str, FieldSpec], num_envs: int) -> None:
    """Give ``obj`` a zero tensor for every tensor field it does not have yet."""
    for name, spec in specs.items():
        if spec.kind == "tensor" and not hasattr(obj, name):
            setattr(obj, name, torch.zeros(spec.full_shape(num_envs), dtype=spec.dtype))


P = TypeVar("P")


def with_overrides(task: str, defaults: P, overrides: Mapping[str, Any]) -> P:
    """``defaults`` (a frozen dataclass of task parameters) with ``overrides`` applied.

    Raises:
        TypeError: naming the overrides that are no parameter of the task, and the known ones.
    """
    known = [f.name for f in dataclasses.fields(defaults)]  # type: ignore[arg-type]
    unknown = sorted(set(overrides) - set(known))
    if unknown:
        raise TypeError(
            f"{task}: unknown task parameter(s) {', '.join(map(repr, unknown))}; "
            f"known: {', '.join(known)} (and num_envs, seed, frame_skip, max_episode_steps, nthread)"
        )
    return dataclasses.replace(defaults, **overrides)  # type: ignore[type-var]


@dataclasses.dataclass
class StepOutput:
    """What one batched step returns (all tensors float32 or bool, on the CPU).

    Attributes:
        observation: ``[N, obs_dim]``.
        task_score: ``[N]`` the task score (fitness) reported on this step.
        terminated: ``[N]`` bool, the episode ended (fall, object dropped, unstable sim).
        truncated: ``[N]`` bool, the time limit was reached.
        human_reward: ``[N]`` the human-designed reward.
        human_terms: ``{name: [N]}`` its terms.
        unstable: ``[N]`` bool, the simulation diverged (a MuJoCo warning, a non-finite
            position or a velocity above :attr:`BatchedTask.max_qvel`): the copy was reset
            before anything read it, its scores and reward are 0, and it counts as terminated.
        step_score: ``[N]`` the per-step score of this step's state (:meth:`_task_score`):
            the same as ``task_score`` for tasks scored per step; for tasks scored per episode,
            the per-step signal (drawer open, goals reached so far) the sparse baseline
            trains on.
    """

    observation: torch.Tensor
    task_score: torch.Tensor
    terminated: torch.Tensor
    truncated: torch.Tensor
    human_reward: torch.Tensor
    human_terms: dict[str, torch.Tensor]
    unstable: torch.Tensor
    step_score: torch.Tensor


class BatchedTask:
    """Base class of roska's batched tasks.

    Subclasses set the class attributes, build their ``MjModel`` in :meth:`build_model`, and
    implement :meth:`_reset_state`, :meth:`_compute` and :meth:`human_reward`. Constructor keyword
    arguments are the task's configuration (as in Gymnasium's MuJoCo envs).

    Args:
        num_envs: number of simulated copies ``N``.
        seed: base seed; copy ``i`` draws its reset noise from its own generator spawned from it.
        frame_skip: physics substeps per env step.
        max_episode_steps: time limit, reported as truncation.
        nthread: threads of the ``mujoco.batch.Batch`` (0: all cores).
    """

    name: ClassVar[str] = ""
    #: the task in plain words (Table 4's task description)
    description: ClassVar[str] = ""
    #: an episode's fitness in a held-out evaluation: ``"mean"`` of its per-step scores (tasks
    #: scored per step) or its ``"last"`` step's score (tasks scored per episode: success at the
    #: end, goals reached)
    episode_fitness: ClassVar[str] = "mean"
    #: the reward-input field table, for tasks that declare theirs as data (:class:`Field`);
    #: :meth:`_init_fields` derives the spec and allocates the buffers from it
    fields: ClassVar[tuple[Field, ...]] = ()
    #: a copy any of whose velocities (``|qvel|``, rad/s or m/s) exceeds this after a step has
    #: diverged, whether or not MuJoCo warned: MuJoCo flags only accelerations above 1e10, and
    #: in between a copy can fly off at thousands of m/s, its one-step "progress" swamping an
    #: epoch's mean task score (seen on ant: -1e6 m/s in one step). The fastest DOF measured on
    #: any of the six tasks under bang-bang random actions or a trained policy with noise is
    #: 82 rad/s (humanoid); 400 leaves a factor of ~5.
    max_qvel: ClassVar[float] = 400.0
    #: attribute names of :attr:`reward_state` and their layouts (filled per instance)
    reward_state_spec: dict[str, FieldSpec]
    #: attributes :meth:`state_dict` leaves out (this batch's own MuJoCo warning counts)
    _unsaved: ClassVar[frozenset[str]] = frozenset({"_warn_count"})

    def __init__(
        self,
        num_envs: int = 64,
        seed: int | None = 0,
        frame_skip: int = 5,
        max_episode_steps: int = 1000,
        nthread: int = 2,
    ) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be >= 1, got {frame_skip}")
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
        self.num_envs = int(num_envs)
        self.frame_skip = int(frame_skip)
        self.max_episode_steps = int(max_episode_steps)
        self.model = self.build_model()
        self.dt = float(self.model.opt.timestep * self.frame_skip)
        self.batch = mujoco.batch.Batch(self.model, nsim=self.num_envs, nthread=nthread)
        self._qpos = self.batch.bind("qpos")
        self._qvel = self.batch.bind("qvel")
        self._ctrl = self.batch.bind("ctrl")
        # MuJoCo resets a diverged simulation itself (to qpos0, without reset noise) and counts a
        # BADQPOS/BADQVEL/BADQACC warning: a rising count is how a divergence shows.
        self._bad_warnings = [
            int(mujoco.mjtWarning.mjWARN_BADQPOS),
            int(mujoco.mjtWarning.mjWARN_BADQVEL),
            int(mujoco.mjtWarning.mjWARN_BADQACC),
        ]
        lo, hi = min(self._bad_warnings), max(self._bad_warnings) + 1
        consecutive = sorted(self._bad_warnings) == list(range(lo, hi))
        # a slice (a view) where the three are adjacent, as they are in MuJoCo's enum
        self._bad_warning_cols: slice | list[int] = (
            slice(lo, hi) if consecutive else self._bad_warnings
        )
        self._warn_count = self._bad_warning_count()
        self.progress_buf = torch.zeros(self.num_envs, dtype=torch.long)
        self.nthread = nthread
        self.seed(seed)

    # -- to be provided by subclasses ------------------------------------------------------
    def build_model(self) -> mujoco.MjModel:
        raise NotImplementedError

    @property
    def observation_dim(self) -> int:
        raise NotImplementedError

    @property
    def action_dim(self) -> int:
        raise NotImplementedError

    def _reset_state(self, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        """Write initial ``qpos``/``qvel`` (and task buffers) of copies ``ids`` after a reset."""
        raise NotImplementedError

    def _apply_actions(self, actions: torch.Tensor) -> None:
        raise NotImplementedError

    def _compute(self, ids: torch.Tensor | None) -> None:
        """Refresh the reward-input state (all copies, or only ``ids`` after a reset)."""
        raise NotImplementedError

    def _observation(self) -> torch.Tensor:
        raise NotImplementedError

    def _task_score(self) -> torch.Tensor:
        """The per-step score ``[N]`` of the current state (0 is substituted where unstable)."""
        raise NotImplementedError

    def _episode_score(self, step_score: torch.Tensor, done: torch.Tensor) -> torch.Tensor:
        """The task score ``[N]`` to report, from this step's per-step score and episode ends.

        Called once per step, after :meth:`_task_score`, with ``done [N]`` (bool: terminated,
        unstable or truncated on this step) while the finished episodes' state is still in
        place (the adapters reset those copies afterwards). Tasks scored per episode keep their
        statistic here; the default reports the per-step score itself.
        """
        return step_score

    def _reset_episode_scores(self) -> None:
        """Clear the per-episode score statistic (called on a reset of all copies only)."""

    def _terminated(self) -> torch.Tensor:
        raise NotImplementedError

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        """The ported IsaacGymEnvs reward on ``state`` (default: the current reward state)."""
        raise NotImplementedError

    @property
    def reward_state(self) -> dict[str, Any]:
        """Current reward-input state: ``{name: tensor [N, ...] or float}`` (live, do not write).

        The attributes named by :attr:`reward_state_spec`, in its order.
        """
        return {name: getattr(self, name) for name in self.reward_state_spec}

    def source_text(self) -> str:
        """The environment source text given to the LLM (like Eureka's ``*_obs.py``).

        It names every reward-input attribute as ``self.<name>  # [N, ...]`` with its shape,
        and shows how the observation is computed; a test keeps it true to the code.
        """
        raise NotImplementedError

    def field_sizes(self) -> dict[str, int]:
        """Values of the size names that :attr:`fields` uses (e.g. ``{"D": 8}``)."""
        return {}

    def _init_fields(self) -> None:
        """Set :attr:`reward_state_spec` from :attr:`fields` and allocate the missing buffers."""
        self.reward_state_spec = field_specs(self.fields, self.field_sizes())
        allocate_fields(self, self.reward_state_spec, self.num_envs)

    def _bad_warning_count(self) -> np.ndarray:
        return np.asarray(self.batch.warning)[:, self._bad_warning_cols, 1].sum(axis=1)

    # -- public API ------------------------------------------------------------------------
    def seed(self, seed: int | None) -> None:
        """Reseed every copy's generator: copy ``i`` gets child ``i`` of ``SeedSequence(seed)``."""
        children = np.random.SeedSequence(seed).spawn(self.num_envs)
        self._rngs = [np.random.default_rng(c) for c in children]

    def reset(self, ids: torch.Tensor | np.ndarray | None = None, seed: int | None = None) -> torch.Tensor:
        """Reset copies ``ids`` (all when ``None``) and return the whole observation ``[N, obs]``.

        A reset of all copies (``ids=None``) starts the per-episode score statistic afresh; a
        reset of some copies (a mask or indices, as the adapters pass) keeps it.
        """
        if seed is not None:
            self.seed(seed)
        if ids is None:
            idx = np.arange(self.num_envs)
            self._reset_episode_scores()
        else:
            arr = ids.numpy() if isinstance(ids, torch.Tensor) else np.asarray(ids)
            idx = np.flatnonzero(arr) if arr.dtype == bool else np.unique(arr.astype(np.int64))
            if idx.size and (idx.min() < 0 or idx.max() >= self.num_envs):
                raise IndexError(f"{self.name}: reset ids must lie in [0, {self.num_envs})")
        if idx.size:
            self.batch.reset(idx, stage=mujoco.mjtStage.mjSTAGE_NONE)
            self._reset_state(idx, [self._rngs[i] for i in idx])
            self.batch.forward(idx)
            self.progress_buf[torch.from_numpy(idx)] = 0
            self._compute(torch.from_numpy(idx))
        return self._observation()

    def step(self, actions: torch.Tensor, human_reward: bool = True) -> StepOutput:
        """Advance every copy by one env step (``frame_skip`` substeps) under ``actions [N, A]``.

        Args:
            actions: ``[N, A]`` in ``[-1, 1]`` (clipped; NaN becomes 0).
            human_reward: compute the human reward (the torchrl face skips it: its reward
                transform computes whichever reward is trained on).
        """
        if actions.shape != (self.num_envs, self.action_dim):
            raise ValueError(
                f"{self.name}: actions must have shape {(self.num_envs, self.action_dim)}, "
                f"got {tuple(actions.shape)}"
            )
        actions = torch.nan_to_num(actions.detach().float(), nan=0.0).clamp_(-1.0, 1.0)
        self._apply_actions(actions)
        self.batch.step(nstep=self.frame_skip)
        progress = self.progress_buf.numpy()
        progress += 1  # in place, as always: the tensor handed out as progress_buf counts on
        warn = self._bad_warning_count()
        # NaN compares False, so a non-finite velocity fails the bound too
        unstable_np = (warn > self._warn_count) | ~(
            np.isfinite(self._qpos).all(axis=1)
            & (np.abs(self._qvel) <= self.max_qvel).all(axis=1)
        )
        self._warn_count = warn
        unstable = torch.from_numpy(unstable_np)
        any_unstable = bool(unstable_np.any())
        if any_unstable:
            # A diverged copy gets a fresh state before anything reads it, so no NaN reaches the
            # observation or a reward; the copy is reported terminated (and unstable).
            bad = np.flatnonzero(unstable_np)
            self.batch.reset(bad, stage=mujoco.mjtStage.mjSTAGE_NONE)
            self._reset_state(bad, [self._rngs[i] for i in bad])
            self.batch.forward(bad)
        self._compute(None)
        terminated = self._terminated() | unstable
        if human_reward:
            total, terms = self.human_reward()
            if any_unstable:
                total = torch.where(unstable, torch.zeros_like(total), total)
            else:  # the values torch.where would give, in a tensor of its own
                total = total.clone()
        else:
            total, terms = torch.zeros(self.num_envs), {}
        truncated = torch.from_numpy((progress >= self.max_episode_steps) & ~terminated.numpy())
        score = self._task_score()
        if any_unstable:
            step_score = torch.where(unstable, torch.zeros_like(score), score)
        else:
            step_score = score.clone()
        score = self._episode_score(step_score, terminated | truncated)
        return StepOutput(
            observation=self._observation(),
            task_score=score,
            step_score=step_score,
            terminated=terminated,
            truncated=truncated,
            human_reward=total,
            human_terms=terms,
            unstable=unstable,
        )

    # -- state -----------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Everything the task's future steps depend on, as plain data (``torch.save``-able).

        ``physics`` is every copy's full MuJoCo integration state ``[N, nstate]`` (positions,
        velocities, controls, the solver's warm start, mocap bodies, ...); ``rngs`` the state of
        each copy's reset generator; ``attrs`` every tensor, writable array, number and ``None``
        the task holds, and lists, tuples and string-keyed dicts of them (its reward-input
        fields, episode counters and statistics, constants), except views of the physics and
        MuJoCo's outputs, which follow from the physics on the next step; a task of your own
        keeps its history in such attributes. Tensors are saved together, so views among them
        stay views.

        A task loaded with :meth:`load_state_dict` into a fresh instance of the same
        configuration steps exactly as this one would have: the same observations, scores and
        resets, bit for bit.
        """
        physics = self.batch.state
        return {
            "task": type(self).__name__,
            "num_envs": self.num_envs,
            "physics": physics.copy(),
            "rngs": [g.bit_generator.state for g in self._rngs],
            # one deepcopy of all tensors: views of one another stay views of the copies
            "attrs": copy.deepcopy(self._saved_attrs()),
        }

    def _saved_attrs(self) -> dict[str, Any]:
        """The attributes :meth:`state_dict` saves (the live objects, not copies)."""
        physics = self.batch.state

        def plain(value: Any) -> bool:
            if isinstance(value, torch.Tensor) or value is None:
                return True
            if isinstance(value, np.ndarray):  # not a view of the physics, not an output
                return value.flags.writeable and not np.shares_memory(value, physics)
            if isinstance(value, (bool, int, float, str, np.integer, np.floating)):
                return True
            if isinstance(value, (list, tuple)):
                return all(plain(v) for v in value)
            if isinstance(value, dict):
                return all(isinstance(k, str) and plain(v) for k, v in value.items())
            return False

        return {n: v for n, v in vars(self).items() if n not in self._unsaved and plain(v)}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Continue from a :meth:`state_dict` of a task of the same class and configuration.

        Raises:
            ValueError: the state is of another task, number of copies or model (the names,
                types and shapes of what it holds differ from this task's); nothing is changed.
        """
        where = f"{self.name}: the saved task state"
        if state.get("task") != type(self).__name__ or state.get("num_envs") != self.num_envs:
            raise ValueError(
                f"{where} is of {state.get('task')!r} with {state.get('num_envs')} copies, "
                f"this task is {type(self).__name__!r} with {self.num_envs} copies"
            )
        physics = np.asarray(state["physics"])
        if physics.shape != self.batch.state.shape:
            raise ValueError(
                f"{where} has physics of shape {physics.shape}, this model's is "
                f"{self.batch.state.shape} (another robot or model parameters?)"
            )
        mine = self._saved_attrs()
        attrs = dict(state["attrs"])
        if sorted(attrs) != sorted(mine):
            diff = sorted(set(attrs) ^ set(mine))
            raise ValueError(f"{where} holds other attributes than this task ({', '.join(diff)})")
        for name, value in attrs.items():
            old = mine[name]
            same = type(value) is type(old) or (value is None or old is None)
            if isinstance(old, (torch.Tensor, np.ndarray)) and same:
                same = tuple(value.shape) == tuple(old.shape) and value.dtype == old.dtype
            if not same:
                raise ValueError(f"{where}: {name!r} does not fit this task's (shape or type)")
        self.batch.state[:] = physics
        for g, s in zip(self._rngs, state["rngs"], strict=True):
            g.bit_generator.state = s
        for name, value in copy.deepcopy(attrs).items():
            setattr(self, name, value)
        # MuJoCo's warning counters are this batch's own (a divergence shows as a rise)
        self._warn_count = self._bad_warning_count()

    def get_data(self, i: int = 0) -> mujoco.MjData:
        """A full ``MjData`` of copy ``i`` (with ``mj_forward`` run), e.g. for rendering."""
        data = self.batch.get_data(i)
        mujoco.mj_forward(self.model, data)
        return data

    def close(self) -> None:
        self.batch = None


def actuated_dof_maps(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hinge/slide joints driven by actuators, in joint order (IsaacGym's DOF order).

    Returns:
        ``(qpos_adr [D], dof_adr [D], actuator_of_dof [D])``: where each actuated DOF sits in
        ``qpos`` and ``qvel``, and which actuator drives it, so ``actions[:, i]`` drives DOF ``i``.
    """
    pairs = []
    for a in range(model.nu):
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError("only joint-transmission actuators are supported")
        pairs.append((int(model.actuator_trnid[a, 0]), a))
    pairs.sort()
    joints = np.array([j for j, _ in pairs])
    return (
        model.jnt_qposadr[joints].astype(np.int64),
        model.jnt_dofadr[joints].astype(np.int64),
        np.array([a for _, a in pairs], dtype=np.int64),
    )
