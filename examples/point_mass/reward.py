# A hand-written reward for the point-mass task, checked with
#   python -m roska.reward check --module examples.point_mass.task --task point_mass \
#       examples/point_mass/reward.py
# ruff: noqa: UP006, UP035 (the reward-file convention of the prompts: typing's Dict and Tuple)
from typing import Dict, Tuple

import torch


def compute_reward(
    position: torch.Tensor, target: torch.Tensor, actions: torch.Tensor
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    distance = torch.norm(target - position, p=2, dim=-1)
    near = torch.exp(-distance / 0.2)
    effort = -0.01 * (actions * actions).sum(dim=-1)
    return near + effort, {"near": near, "effort": effort}
