# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.0226, "temperature": 2.613}, {"name": "alive", "transform": "linear", "weight": 0.4566, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.0226
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4566
    alive = alive_weight * alive_raw

    total = progress
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "alive": alive,
    }
    return total, terms
