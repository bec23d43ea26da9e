# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.113, "temperature": null}, {"name": "height", "transform": "linear", "weight": 0.4332, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.03557, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.03057, "temperature": null}]}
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
    progress_weight = 2.113
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.4332
    height = height_weight * height_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03557
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.03057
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
