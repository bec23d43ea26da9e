# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.123, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.09639, "temperature": 2.355}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.123
    progress = progress_weight * progress_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.09639
    spin_temperature = 2.355
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "spin": spin,
    }
    return total, terms
