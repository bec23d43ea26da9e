# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.627, "temperature": 5.951}, {"name": "upright", "transform": "exp", "weight": 0.08979, "temperature": 0.3183}, {"name": "height", "transform": "tanh", "weight": 0.0962, "temperature": 1.571}, {"name": "energy", "transform": "linear", "weight": 0.03945, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.627
    forward_velocity_temperature = 5.951
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08979
    upright_temperature = 0.3183
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.0962
    height_temperature = 1.571
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03945
    energy = -energy_weight * energy_raw

    total = forward_velocity
    total = total + upright
    total = total + height
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "height": height,
        "energy": energy,
    }
    return total, terms
