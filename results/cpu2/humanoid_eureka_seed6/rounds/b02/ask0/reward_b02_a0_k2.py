# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 4.727, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 1.243, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.2648, "temperature": 3.448}, {"name": "alive", "transform": "linear", "weight": 0.796, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.05043, "temperature": null}]}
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
    progress_weight = 4.727
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.243
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.2648
    height_temperature = 3.448
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.796
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.05043
    energy = -energy_weight * energy_raw

    total = progress
    total = total + heading
    total = total + height
    total = total + alive
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "alive": alive,
        "energy": energy,
    }
    return total, terms
