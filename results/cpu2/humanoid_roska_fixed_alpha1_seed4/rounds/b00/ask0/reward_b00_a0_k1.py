# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.8571, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.1935, "temperature": 4.001}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.8571
    progress = progress_weight * progress_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1935
    spin_temperature = 4.001
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "spin": spin,
    }
    return total, terms
