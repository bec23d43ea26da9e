# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.576, "temperature": 6.0}, {"name": "heading", "transform": "linear", "weight": 0.5224, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.576
    progress_temperature = 6.0
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5224
    heading = heading_weight * heading_raw

    total = progress
    total = total + heading
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
    }
    return total, terms
