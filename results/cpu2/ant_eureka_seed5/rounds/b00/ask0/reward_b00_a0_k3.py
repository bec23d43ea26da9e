# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 1.109, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.109
    progress = progress_weight * progress_raw

    total = progress
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
    }
    return total, terms
