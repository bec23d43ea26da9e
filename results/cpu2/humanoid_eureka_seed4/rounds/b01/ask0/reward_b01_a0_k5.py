# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 1.046, "temperature": 1.716}, {"name": "heading", "transform": "linear", "weight": 1.0, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.153, "temperature": 3.213}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.046
    progress_temperature = 1.716
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading = heading_weight * heading_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.153
    energy_temperature = 3.213
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    total = progress
    total = total + heading
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "energy": energy,
    }
    return total, terms
