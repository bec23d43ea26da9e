# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 3.877, "temperature": 3.18}, {"name": "heading", "transform": "exp", "weight": 0.5406, "temperature": 0.2229}, {"name": "upright", "transform": "linear", "weight": 0.05937, "temperature": null}]}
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
    forward_velocity_weight = 3.877
    forward_velocity_temperature = 3.18
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5406
    heading_temperature = 0.2229
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.05937
    upright = upright_weight * upright_raw

    total = forward_velocity
    total = total + heading
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
    }
    return total, terms
