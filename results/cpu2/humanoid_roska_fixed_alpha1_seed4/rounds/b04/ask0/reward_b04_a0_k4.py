# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 4, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.01896, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.005519, "temperature": null}]}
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
    progress_weight = 0.01896
    progress = progress_weight * progress_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.005519
    energy = -energy_weight * energy_raw

    total = progress
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "energy": energy,
    }
    return total, terms
