# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.339, "temperature": 1.782}, {"name": "upright", "transform": "linear", "weight": 0.1509, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1235, "temperature": 1.761}, {"name": "spin", "transform": "exp", "weight": 0.05092, "temperature": 1.787}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.339
    forward_velocity_temperature = 1.782
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1509
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1235
    height_temperature = 1.761
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.05092
    spin_temperature = 1.787
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = forward_velocity
    total = total + upright
    total = total + height
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "height": height,
        "spin": spin,
    }
    return total, terms
