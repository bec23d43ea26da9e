# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.353, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1098, "temperature": 1.979}, {"name": "alive", "transform": "linear", "weight": 1.445, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.2197, "temperature": 1.088}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.353
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1098
    height_temperature = 1.979
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 1.445
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.2197
    energy_temperature = 1.088
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    total = progress
    total = total + height
    total = total + alive
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "alive": alive,
        "energy": energy,
    }
    return total, terms
