# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.8955, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.09125, "temperature": null}, {"name": "height", "transform": "linear", "weight": 0.1275, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.623, "temperature": null}]}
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
    progress_weight = 0.8955
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.09125
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1275
    height = height_weight * height_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.623
    alive = alive_weight * alive_raw

    total = progress
    total = total + upright
    total = total + height
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "alive": alive,
    }
    return total, terms
