# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 4, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 4.214, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.2577, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1058, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.2356, "temperature": 0.5308}, {"name": "energy", "transform": "linear", "weight": 0.06016, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 4.214
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2577
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1058
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.2356
    height_temperature = 0.5308
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.06016
    energy = -energy_weight * energy_raw

    total = forward_velocity
    total = total + heading
    total = total + upright
    total = total + height
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
        "height": height,
        "energy": energy,
    }
    return total, terms
