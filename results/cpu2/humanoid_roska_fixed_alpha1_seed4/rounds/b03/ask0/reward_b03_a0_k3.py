# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.1207, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.02319, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.1207
    progress = progress_weight * progress_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.02319
    energy = -energy_weight * energy_raw

    total = progress
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "energy": energy,
    }
    return total, terms
