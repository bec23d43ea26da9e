# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.3921, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.9692, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.4919, "temperature": null}]}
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
    progress_weight = 0.3921
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.9692
    heading = heading_weight * heading_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4919
    alive = alive_weight * alive_raw

    total = progress
    total = total + heading
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "alive": alive,
    }
    return total, terms
