# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.64, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.2732, "temperature": 0.1221}, {"name": "height", "transform": "tanh", "weight": 0.1181, "temperature": 2.0}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.64
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2732
    upright_temperature = 0.1221
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1181
    height_temperature = 2.0
    height = height_weight * torch.tanh(height_raw / height_temperature)

    total = progress
    total = total + upright
    total = total + height
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
    }
    return total, terms
