# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 4, "sample": 3, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 7.72, "temperature": 4.416}, {"name": "upright", "transform": "exp", "weight": 0.1488, "temperature": 0.2115}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 7.72
    forward_velocity_temperature = 4.416
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1488
    upright_temperature = 0.2115
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    total = forward_velocity
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
    }
    return total, terms
