# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 4, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.328, "temperature": 9.046}, {"name": "heading", "transform": "exp", "weight": 0.5345, "temperature": 0.7368}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.328
    progress_temperature = 9.046
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5345
    heading_temperature = 0.7368
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    total = progress
    total = total + heading
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
    }
    return total, terms
