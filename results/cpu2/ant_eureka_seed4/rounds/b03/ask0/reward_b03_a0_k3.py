# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.7287, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1647, "temperature": 0.6575}, {"name": "alive", "transform": "linear", "weight": 0.653, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.1101, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.2024, "temperature": 1.137}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.7287
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1647
    height_temperature = 0.6575
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.653
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1101
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.2024
    spin_temperature = 1.137
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + height
    total = total + alive
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "alive": alive,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
