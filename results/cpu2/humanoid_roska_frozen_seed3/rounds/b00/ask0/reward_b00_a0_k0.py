# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.34, "temperature": 3.133}, {"name": "heading", "transform": "exp", "weight": 0.3371, "temperature": 0.1788}, {"name": "upright", "transform": "exp", "weight": 0.3329, "temperature": 0.1259}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.34
    progress_temperature = 3.133
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3371
    heading_temperature = 0.1788
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.3329
    upright_temperature = 0.1259
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    total = progress
    total = total + heading
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
    }
    return total, terms
