# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.0916, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.3264, "temperature": 1.182}, {"name": "energy", "transform": "linear", "weight": 0.03539, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.0916
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.3264
    height_temperature = 1.182
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03539
    energy = -energy_weight * energy_raw

    total = progress
    total = total + height
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "energy": energy,
    }
    return total, terms
