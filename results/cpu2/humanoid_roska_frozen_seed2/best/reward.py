# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 1.104, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.2763, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1963, "temperature": null}]}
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
    progress_weight = 1.104
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2763
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1963
    upright = upright_weight * upright_raw

    total = progress
    total = total + heading
    total = total + upright
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
    }
    return total, terms
