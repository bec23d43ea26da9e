# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 4.0, "temperature": 3.613}, {"name": "height", "transform": "tanh", "weight": 0.3945, "temperature": 0.5}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 4.0
    forward_velocity_temperature = 3.613
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.3945
    height_temperature = 0.5
    height = height_weight * torch.tanh(height_raw / height_temperature)

    total = forward_velocity
    total = total + height
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "height": height,
    }
    return total, terms
