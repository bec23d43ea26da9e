# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 4, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.37, "temperature": 5.479}, {"name": "energy", "transform": "linear", "weight": 0.1028, "temperature": null}]}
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
    progress_weight = 3.37
    progress_temperature = 5.479
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1028
    energy = -energy_weight * energy_raw

    total = progress
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "energy": energy,
    }
    return total, terms
