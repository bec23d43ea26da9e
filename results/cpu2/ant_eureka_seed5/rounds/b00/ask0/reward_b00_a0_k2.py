# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5656, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.3417, "temperature": 0.5681}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.5656
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3417
    heading_temperature = 0.5681
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    total = progress
    total = total + heading
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
    }
    return total, terms
