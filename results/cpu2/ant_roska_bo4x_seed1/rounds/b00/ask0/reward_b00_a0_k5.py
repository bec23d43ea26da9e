# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 2.0, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.0596, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 2.0
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.0596
    energy = -energy_weight * energy_raw

    total = forward_velocity
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "energy": energy,
    }
    return total, terms
