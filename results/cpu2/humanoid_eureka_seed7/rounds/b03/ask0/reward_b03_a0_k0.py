# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 4.735, "temperature": 3.605}, {"name": "heading", "transform": "linear", "weight": 0.7182, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.1299, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 4.735
    forward_velocity_temperature = 3.605
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.7182
    heading = heading_weight * heading_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1299
    energy = -energy_weight * energy_raw

    total = forward_velocity
    total = total + heading
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "energy": energy,
    }
    return total, terms
