# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 1, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 2.375, "temperature": 3.479}, {"name": "heading", "transform": "linear", "weight": 0.2173, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.08314, "temperature": 0.584}, {"name": "height", "transform": "tanh", "weight": 0.3436, "temperature": 2.016}]}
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
    forward_velocity_weight = 2.375
    forward_velocity_temperature = 3.479
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2173
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08314
    upright_temperature = 0.584
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.3436
    height_temperature = 2.016
    height = height_weight * torch.tanh(height_raw / height_temperature)

    total = forward_velocity
    total = total + heading
    total = total + upright
    total = total + height
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
        "height": height,
    }
    return total, terms
