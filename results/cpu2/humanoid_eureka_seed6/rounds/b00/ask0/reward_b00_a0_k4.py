# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 4, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 1.157, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1098, "temperature": 0.6948}, {"name": "alive", "transform": "linear", "weight": 0.7022, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.2956, "temperature": 1.088}]}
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
    progress_weight = 1.157
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1098
    height_temperature = 0.6948
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.7022
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.2956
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
