# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.616, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.5088, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.4039, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.04266, "temperature": 2.361}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.616
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5088
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.4039
    upright = upright_weight * upright_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.04266
    spin_temperature = 2.361
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "spin": spin,
    }
    return total, terms
