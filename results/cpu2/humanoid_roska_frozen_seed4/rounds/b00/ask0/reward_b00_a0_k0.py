# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.264, "temperature": 2.146}, {"name": "upright", "transform": "linear", "weight": 0.08764, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.2038, "temperature": null}]}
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
    progress_weight = 2.264
    progress_temperature = 2.146
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08764
    upright = upright_weight * upright_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.2038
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
