# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 1.981, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.05411, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.0906, "temperature": 0.6575}, {"name": "energy", "transform": "linear", "weight": 0.04451, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.08445, "temperature": 1.137}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.981
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.05411
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.0906
    height_temperature = 0.6575
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.04451
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.08445
    spin_temperature = 1.137
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + upright
    total = total + height
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
