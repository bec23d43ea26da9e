# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.4071, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.9019, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.2073, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.1239, "temperature": 1.903}, {"name": "spin", "transform": "exp", "weight": 0.1336, "temperature": 1.247}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.4071
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.9019
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2073
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1239
    energy_temperature = 1.903
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1336
    spin_temperature = 1.247
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
