"""Bring your own task: a 2-D point mass that should reach a target, in ~100 lines.

A task is a :class:`roska.envs.BatchedTask` subclass that

* builds its ``MjModel`` (here from ``point_mass.xml`` beside this file);
* declares its reward-input fields once, as a table of :class:`roska.envs.Field` rows: the
  spec the reward checks use, the buffers, ``reward_state`` and the source text's attribute list
  all come from it (and the offline designer builds its generic term library from it);
* writes the fields in ``_compute``, and gives an observation, a task score (the fitness: here
  minus the distance to the target, per step), a termination test and a human reward;
* describes itself to the reward designer in ``source_text()``.

Importing this module registers it as ``point_mass`` (``task.module`` of its config makes
``python -m roska.main`` and every training worker import it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import mujoco
import numpy as np
import torch

from roska.envs import BatchedTask, Field, register_task
from roska.envs.base import field_lines

ASSET = Path(__file__).resolve().with_name("point_mass.xml")

FIELDS: tuple[Field, ...] = (
    Field("position", (2,), "the mass's (x, y) position on the table, m"),
    Field("velocity", (2,), "its (x, y) velocity, m/s"),
    Field("target", (2,), "the target's (x, y) position, m (the same for every copy)"),
    Field("actions", (2,), "this step's actions in [-1, 1] (force = 2 N x action, per axis)"),
    Field("progress_buf", (), "steps since the episode began", dtype=torch.int64),
    Field("dt", (), "seconds per env step", kind="float"),
)

SOURCE = '''\
# point_mass: a 0.5 kg mass sliding on a table (x, y in [-1, 1] m, damping 1 N s/m), pushed by
# two motors of 2 N; it should reach the red target at {target} and stay there.
# {N} copies are simulated at once; an episode lasts {T} steps of self.dt = {dt} s and never
# ends early. Attributes a reward function may take as arguments (N = number of copies):
{fields}

def compute_observations(self):
    self.obs_buf = torch.cat((self.position, self.velocity, self.target - self.position), dim=-1)
'''


class PointMassTask(BatchedTask):
    """Reach the target: observation 6 (position, velocity, target - position), action 2.

    Args:
        num_envs, seed, frame_skip, max_episode_steps, nthread: see :class:`BatchedTask`.
        start_range: copies start uniformly in ``[-start_range, start_range]^2``, at rest.
    """

    name: ClassVar[str] = "point_mass"
    description: ClassVar[str] = "To move the point mass to the target and stay there"
    fields: ClassVar[tuple[Field, ...]] = FIELDS

    def __init__(
        self,
        num_envs: int = 16,
        seed: int | None = 0,
        frame_skip: int = 2,
        max_episode_steps: int = 200,
        nthread: int = 2,
        start_range: float = 0.8,
    ) -> None:
        self.start_range = float(start_range)
        super().__init__(num_envs, seed, frame_skip, max_episode_steps, nthread)
        xy = self.model.site("target").pos[:2]
        self.target = torch.tensor(xy, dtype=torch.float32).repeat(self.num_envs, 1)
        self._init_fields()  # reward_state_spec from FIELDS; zero buffers for the others
        self.reset()

    def build_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(str(ASSET))

    @property
    def observation_dim(self) -> int:
        return 6

    @property
    def action_dim(self) -> int:
        return 2

    def _reset_state(self, ids: np.ndarray, rngs: Sequence[np.random.Generator]) -> None:
        for i, rng in zip(ids, rngs, strict=True):
            self._qpos[i, :] = rng.uniform(-self.start_range, self.start_range, 2)
            self._qvel[i, :] = 0.0
        self._ctrl[ids] = 0.0

    def _apply_actions(self, actions: torch.Tensor) -> None:
        self.actions = actions
        self._ctrl[:] = actions.numpy().astype(np.float64)

    def _compute(self, ids: torch.Tensor | None) -> None:
        self.position = torch.from_numpy(self._qpos[:, 0:2]).float()
        self.velocity = torch.from_numpy(self._qvel[:, 0:2]).float()
        if ids is not None:  # a reset copy has taken no action yet
            self.actions = self.actions.clone()
            self.actions[ids] = 0.0

    def _observation(self) -> torch.Tensor:
        return torch.cat((self.position, self.velocity, self.target - self.position), dim=-1)

    def _task_score(self) -> torch.Tensor:
        return -torch.norm(self.target - self.position, p=2, dim=-1)

    def _terminated(self) -> torch.Tensor:
        return torch.zeros(self.num_envs, dtype=torch.bool)

    def human_reward(
        self, state: Mapping[str, Any] | None = None
    ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        s = self.reward_state if state is None else state
        distance = torch.norm(s["target"] - s["position"], p=2, dim=-1)
        terms = {
            "distance": -distance,
            "action_cost": -0.01 * (s["actions"] ** 2).sum(dim=-1),
        }
        return terms["distance"] + terms["action_cost"], terms

    def source_text(self) -> str:
        x, y = self.target[0].tolist()
        return SOURCE.format(
            target=f"({x:g}, {y:g})",
            N="N",
            T=self.max_episode_steps,
            dt=f"{self.dt:g}",
            fields=field_lines(self.reward_state_spec),
        )


register_task("point_mass", PointMassTask)
