# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.6786, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1203, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.09687, "temperature": 1.482}, {"name": "spin", "transform": "exp", "weight": 0.08138, "temperature": 1.137}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.6786
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1203
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.09687
    height_temperature = 1.482
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.08138
    spin_temperature = 1.137
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + upright
    total = total + height
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "spin": spin,
    }
    return total, terms
