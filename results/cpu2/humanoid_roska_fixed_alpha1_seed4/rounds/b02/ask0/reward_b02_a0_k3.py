# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.0916, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 1.0, "temperature": 0.2466}, {"name": "energy", "transform": "linear", "weight": 0.01161, "temperature": null}]}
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
    progress_weight = 0.0916
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading_temperature = 0.2466
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.01161
    energy = -energy_weight * energy_raw

    total = progress
    total = total + heading
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "energy": energy,
    }
    return total, terms
