# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.05275, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.01283, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.5
    progress = progress_weight * progress_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.05275
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.01283
    spin = -spin_weight * spin_raw

    total = progress
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
