# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.682, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1117, "temperature": 0.5364}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.682
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1117
    height_temperature = 0.5364
    height = height_weight * torch.tanh(height_raw / height_temperature)

    total = progress
    total = total + height
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
    }
    return total, terms
