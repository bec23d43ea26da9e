# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 3.377, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1128, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.08673, "temperature": 1.447}, {"name": "spin", "transform": "linear", "weight": 0.03117, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.377
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1128
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.08673
    energy_temperature = 1.447
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.03117
    spin = -spin_weight * spin_raw

    total = progress
    total = total + upright
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
