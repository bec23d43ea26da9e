# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.14, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.6304, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.09507, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.0214, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.14
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6304
    heading = heading_weight * heading_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.09507
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.0214
    spin = -spin_weight * spin_raw

    total = progress
    total = total + heading
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
