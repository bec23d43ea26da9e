# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.944, "temperature": 6.0}, {"name": "upright", "transform": "linear", "weight": 0.1014, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.944
    progress_temperature = 6.0
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1014
    upright = upright_weight * upright_raw

    total = progress
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
    }
    return total, terms
