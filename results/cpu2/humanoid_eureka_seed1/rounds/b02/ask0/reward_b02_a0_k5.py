# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.62, "temperature": 1.452}, {"name": "upright", "transform": "exp", "weight": 0.3483, "temperature": 0.4321}, {"name": "alive", "transform": "linear", "weight": 0.2288, "temperature": null}]}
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
    progress_weight = 3.62
    progress_temperature = 1.452
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.3483
    upright_temperature = 0.4321
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.2288
    alive = alive_weight * alive_raw

    total = progress
    total = total + upright
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "alive": alive,
    }
    return total, terms
