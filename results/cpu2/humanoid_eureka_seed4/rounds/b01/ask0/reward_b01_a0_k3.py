# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.247, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.05, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.247
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.05
    upright = upright_weight * upright_raw

    total = progress
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
    }
    return total, terms
