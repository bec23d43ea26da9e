# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.723, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.6144, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1098, "temperature": 1.979}, {"name": "alive", "transform": "linear", "weight": 0.3611, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.723
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6144
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1098
    height_temperature = 1.979
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.3611
    alive = alive_weight * alive_raw

    total = progress
    total = total + heading
    total = total + height
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "alive": alive,
    }
    return total, terms
