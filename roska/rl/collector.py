"""Epochs of ``[N, T]`` steps from the env stack of :func:`roska.rl.env.make_env`.

:class:`RolloutCollector` produces what torchrl's ``Collector`` (``use_buffers=False``) produces
from the same env, actor and random state, entry for entry and bit for bit (a test holds it to
that): the same keys, shapes and dtypes, the same partial resets, step counts and trajectory
ids. It gets there without torchrl's per-step machinery (spec checks, ``step_mdp``, the reset
merge, one TensorDict per step stacked at the end), which cost more than the physics on a step
of 32 copies: each step calls the env's parts directly,

    actor.sample(observation) -> TaskEnv.step_entries(action) -> step_count + 1
      -> RewardTransform.step_inputs() (copies of the reward's inputs)
      -> RunningObsNorm.observe(obs)

keeps the step's tensors in per-key lists and stacks each key once per epoch; then the reward
of all the epoch's steps in one call, ``RewardTransform.rewards_of`` over ``N x T`` rows (no
step depends on a reward: the reward is the only thing not needed before the next step). The
transforms stay the env's: their state (the reward, the statistics) is the one the torchrl
face uses.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDict
from torch import Tensor
from torchrl.envs import Compose, StepCounter, TransformedEnv

from roska.rl.actor_critic import LOG_PROB_KEY, GaussianActor
from roska.rl.env import TaskEnv
from roska.rl.transforms import RewardTransform, RunningObsNorm

#: The ``next`` entries of a step, as :class:`~roska.rl.env.TaskEnv` and the transforms write them.
NEXT_KEYS = (
    "observation", "task_score", "step_score", "unstable", "reward", "done", "terminated",
    "truncated", "step_count", "reward_terms",
)  # fmt: skip
#: The entries carried from one step to the next (the next step's root entries, bar the action).
CARRIED = tuple(k for k in NEXT_KEYS if k != "reward")
#: The ``next`` entries known after the step itself (the reward's come at the epoch's end).
STEPPED = tuple(k for k in NEXT_KEYS if k not in ("reward", "reward_terms"))
TRAJ_IDS = ("collector", "traj_ids")


class RolloutCollector:
    """Collects epochs of ``num_envs x horizon`` steps with a stochastic actor.

    Like torchrl's collector it resets every copy once when built and then keeps episodes
    running across epochs: a copy whose step ended its episode (``done``) is reset before the
    next step, its step count restarts at 0 and it gets a new trajectory id.

    Args:
        env: an env built by :func:`~roska.rl.env.make_env` (``TaskEnv``, ``StepCounter``,
            ``RewardTransform`` and optionally ``RunningObsNorm``, in that order).
        actor: the policy (:meth:`~roska.rl.actor_critic.GaussianActor.sample` acts).
        horizon: steps per epoch ``T``.

    Raises:
        TypeError: ``env`` is not such a stack (a transform this collector would skip).
    """

    def __init__(self, env: TransformedEnv, actor: GaussianActor, horizon: int) -> None:
        stack = env.transform
        transforms = list(stack) if isinstance(stack, Compose) else [stack]
        kinds = [type(t) for t in transforms]
        if not isinstance(env.base_env, TaskEnv) or kinds not in (
            [StepCounter, RewardTransform],
            [StepCounter, RewardTransform, RunningObsNorm],
        ):
            raise TypeError(
                "RolloutCollector needs the env of make_env (TaskEnv + StepCounter + "
                f"RewardTransform [+ RunningObsNorm]), got {type(env.base_env).__name__} + "
                f"{[k.__name__ for k in kinds]}"
            )
        self.env = env
        self.actor = actor
        self.horizon = int(horizon)
        self._base: TaskEnv = env.base_env
        self._reward: RewardTransform = transforms[1]
        self._norm: RunningObsNorm | None = transforms[2] if len(kinds) == 3 else None
        self.num_envs = int(env.batch_size[0])
        self._next_traj = 0
        self._carrier: dict[str, Tensor] = {}
        with torch.no_grad():
            self._carrier = self._reset_all()

    # -- steps -------------------------------------------------------------------------------
    def _observe(self, obs: Tensor, reset: bool) -> Tensor:
        if self._norm is None:
            return obs
        return self._norm.normalize(obs) if reset else self._norm.observe(obs)

    def _reset_entries(self, mask: Tensor | None) -> dict[str, Tensor]:
        out = self._base.reset_entries(mask)
        out["observation"] = self._observe(out["observation"], reset=True)
        return out

    def _reset_all(self) -> dict[str, Tensor]:
        carrier = self._reset_entries(None)
        carrier["reward_terms"] = torch.zeros(self.num_envs, len(self._reward.term_names))
        carrier["step_count"] = torch.zeros(self.num_envs, 1, dtype=torch.int64)
        carrier["traj_ids"] = self._new_traj_ids(self.num_envs)
        return carrier

    def _new_traj_ids(self, n: int) -> Tensor:
        ids = torch.arange(self._next_traj, self._next_traj + n)
        self._next_traj += n
        return ids

    def _step(
        self, carrier: dict[str, Tensor]
    ) -> tuple[Tensor, Tensor, dict[str, Tensor], dict[str, Tensor]]:
        """One step from ``carrier``: ``(action [N, A], log_prob [N], next entries but the
        reward's, the reward's inputs)``."""
        action, log_prob = self.actor.sample(carrier["observation"])
        nxt = self._base.step_entries(action)
        nxt["step_count"] = carrier["step_count"] + 1
        inputs = self._reward.step_inputs()
        nxt["observation"] = self._observe(nxt["observation"], reset=False)
        return action, log_prob, nxt, inputs

    def _carry(self, nxt: dict[str, Tensor], traj_ids: Tensor) -> dict[str, Tensor]:
        """The carrier of the next step: ``nxt``'s entries, with finished copies reset (the
        reward's terms are carried at the epoch's end)."""
        carrier = {k: nxt[k] for k in STEPPED}
        done = nxt["done"].reshape(-1)
        if not bool(done.any()):
            carrier["traj_ids"] = traj_ids
            return carrier
        fresh = self._reset_entries(done)
        fresh["step_count"] = torch.zeros_like(nxt["step_count"])
        for k, v in fresh.items():
            mask = done.reshape(-1, *([1] * (v.dim() - 1)))
            carrier[k] = torch.where(mask, v, carrier[k])
        carrier["traj_ids"] = traj_ids.masked_scatter(done, self._new_traj_ids(int(done.sum())))
        return carrier

    @torch.no_grad()
    def rollout(self) -> TensorDict:
        """One epoch: a TensorDict ``[N, T]`` with the root entries the actions were drawn
        from, ``action [N, T, A]``, ``action_log_prob [N, T]``, ``("collector", "traj_ids")
        [N, T]`` and the steps' results under ``"next"``. After a swap to a reward with other
        terms, the first step's root ``reward_terms`` are zeros (torchrl stacks the old reward's
        lazily).

        Raises:
            RewardFailure: the reward failed (see
                :meth:`~roska.rl.transforms.RewardTransform.rewards_of`); the copies have moved
                on by the epoch's steps.
        """
        root: dict[str, list[Tensor]] = {k: [] for k in (*STEPPED, "action", LOG_PROB_KEY)}
        ids: list[Tensor] = []
        nexts: dict[str, list[Tensor]] = {k: [] for k in STEPPED}
        inputs: list[dict[str, Tensor]] = []
        carrier = self._carrier
        carried_terms = carrier["reward_terms"]
        if carried_terms.shape[-1] != len(self._reward.term_names):
            # the reward was swapped for one with other terms: the carried step's are a reset's
            carried_terms = torch.zeros(self.num_envs, len(self._reward.term_names))
        for _ in range(self.horizon):
            action, log_prob, nxt, step_inputs = self._step(carrier)
            for k in STEPPED:
                root[k].append(carrier[k])
            root["action"].append(action)
            root[LOG_PROB_KEY].append(log_prob)
            ids.append(carrier["traj_ids"])
            for k in STEPPED:
                nexts[k].append(nxt[k])
            inputs.append(step_inputs)
            carrier = self._carry(nxt, carrier["traj_ids"])
            carrier["action"], carrier[LOG_PROB_KEY] = action, log_prob
            carrier["reward_terms"] = carried_terms  # until the epoch's rewards are known
            self._carrier = carrier
        bs = torch.Size([self.num_envs, self.horizon])
        nxt_data = {k: torch.stack(v, dim=1) for k, v in nexts.items()}
        reward, terms = self._reward.rewards_of(
            inputs, nxt_data["task_score"], nxt_data["step_score"]
        )
        nxt_data["reward"], nxt_data["reward_terms"] = reward, terms
        done = nxt_data["done"]
        # a step's root terms are the step before's, a reset's (zeros) after a finished episode
        stacked = {k: torch.stack(v, dim=1) for k, v in root.items()}
        stacked["reward_terms"] = torch.cat(
            [carried_terms.unsqueeze(1), torch.where(done[:, :-1], 0.0, terms[:, :-1])], dim=1
        )
        data = {k: stacked[k] for k in (*CARRIED, "action", LOG_PROB_KEY)}
        self._carrier["reward_terms"] = torch.where(done[:, -1], 0.0, terms[:, -1])
        data["collector"] = TensorDict._new_unsafe(
            {"traj_ids": torch.stack(ids, dim=1)}, batch_size=bs
        )
        data["next"] = TensorDict._new_unsafe(
            {k: nxt_data[k] for k in NEXT_KEYS}, batch_size=bs
        )
        return TensorDict._new_unsafe(data, batch_size=bs)

    # -- state -------------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """The carried step and the next trajectory id, in the layout of torchrl's collector
        (``carrier`` as a nested dict, ``carrier_batch``, ``traj_pool: {"traj_id"}``), so
        checkpoints of either load into both."""
        carrier: dict[str, Any] = {
            k: v.clone() for k, v in self._carrier.items() if k != "traj_ids"
        }
        carrier["collector"] = {"traj_ids": self._carrier["traj_ids"].clone()}
        return {
            "carrier": carrier,
            "carrier_batch": [self.num_envs],
            "traj_pool": {"traj_id": torch.tensor(self._next_traj, dtype=torch.int32)},
        }

    def check_state(self, state: dict[str, Any]) -> None:
        """Check that a :meth:`state_dict` fits this env, changing nothing.

        Raises:
            ValueError: the carried step does not fit this env (another task or config).
        """
        self._parsed(state)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`state_dict`.

        Raises:
            ValueError: the carried step does not fit this env (another task or config).
        """
        self._carrier, self._next_traj = self._parsed(state)

    def _parsed(self, state: dict[str, Any]) -> tuple[dict[str, Tensor], int]:
        carrier = TensorDict(state["carrier"], batch_size=state["carrier_batch"])
        flat = {k: v for k, v in carrier.items() if k != "collector"}
        flat["traj_ids"] = carrier.get(TRAJ_IDS)
        mine = {k: v for k, v in self._carrier.items() if k not in ("action", LOG_PROB_KEY)}
        # after a rollout the carrier also holds the last action, which the next step redraws
        if not set(mine) <= set(flat) or any(
            flat[k].shape != v.shape or flat[k].dtype != v.dtype for k, v in mine.items()
        ):
            raise ValueError(
                "the checkpoint's carried step does not fit this env (entries "
                f"{sorted(flat)} vs {sorted(mine)}, or their shapes): another task or config"
            )
        return flat, int(state["traj_pool"]["traj_id"])
