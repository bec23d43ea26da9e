# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 3.856, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.9267, "temperature": 1.69}, {"name": "alive", "transform": "linear", "weight": 0.9858, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.4239, "temperature": 4.184}, {"name": "joint_limit", "transform": "linear", "weight": 0.1136, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.856
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.9267
    heading_temperature = 1.69
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.9858
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.4239
    energy_temperature = 4.184
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1136
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + alive
    total = total + energy
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "alive": alive,
        "energy": energy,
        "joint_limit": joint_limit,
    }
    return total, terms
