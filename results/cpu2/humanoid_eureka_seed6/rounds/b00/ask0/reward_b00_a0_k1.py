# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.5532, "temperature": 0.4004}, {"name": "alive", "transform": "linear", "weight": 0.4061, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.4819, "temperature": 1.178}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.5
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5532
    heading_temperature = 0.4004
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4061
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.4819
    energy_temperature = 1.178
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    total = progress
    total = total + heading
    total = total + alive
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "alive": alive,
        "energy": energy,
    }
    return total, terms
