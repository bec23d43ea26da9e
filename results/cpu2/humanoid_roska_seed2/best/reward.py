# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 4, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.317, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.3188, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.3479, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.01956, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.317
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3188
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.3479
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.01956
    energy = -energy_weight * energy_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "energy": energy,
    }
    return total, terms
