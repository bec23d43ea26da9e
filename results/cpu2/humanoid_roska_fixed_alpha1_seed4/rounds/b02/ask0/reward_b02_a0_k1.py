# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 1, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.0916, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.2228, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.04572, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.0916
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2228
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.04572
    energy = -energy_weight * energy_raw

    total = progress
    total = total + upright
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "energy": energy,
    }
    return total, terms
