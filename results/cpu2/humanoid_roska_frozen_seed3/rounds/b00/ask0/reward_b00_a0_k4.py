# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 4, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.596, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.5
    progress = progress_weight * progress_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.596
    alive = alive_weight * alive_raw

    total = progress
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "alive": alive,
    }
    return total, terms
