# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.483, "temperature": 6.0}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.483
    progress_temperature = 6.0
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    total = progress
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
    }
    return total, terms
