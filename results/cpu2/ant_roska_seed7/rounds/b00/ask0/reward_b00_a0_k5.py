# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.952, "temperature": 2.725}, {"name": "height", "transform": "linear", "weight": 0.09713, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.952
    progress_temperature = 2.725
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.09713
    height = height_weight * height_raw

    total = progress
    total = total + height
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
    }
    return total, terms
