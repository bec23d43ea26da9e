# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.1453, "temperature": 2.613}, {"name": "spin", "transform": "linear", "weight": 0.02538, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.1453
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.02538
    spin = -spin_weight * spin_raw

    total = progress
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "spin": spin,
    }
    return total, terms
