# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.9565, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1569, "temperature": 0.7286}, {"name": "energy", "transform": "linear", "weight": 0.1195, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.02762, "temperature": null}]}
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
    progress_weight = 0.9565
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1569
    height_temperature = 0.7286
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1195
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.02762
    spin = -spin_weight * spin_raw

    total = progress
    total = total + height
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
