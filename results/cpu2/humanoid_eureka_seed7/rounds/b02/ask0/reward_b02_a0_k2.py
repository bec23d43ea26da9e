# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.767, "temperature": 1.94}, {"name": "heading", "transform": "linear", "weight": 0.3949, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.2649, "temperature": 0.1848}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.767
    forward_velocity_temperature = 1.94
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3949
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2649
    upright_temperature = 0.1848
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    total = forward_velocity
    total = total + heading
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
    }
    return total, terms
