# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 1.68, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 1.0, "temperature": 0.1583}, {"name": "upright", "transform": "linear", "weight": 0.06899, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.03436, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.1287, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.68
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading_temperature = 0.1583
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.06899
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03436
    energy = -energy_weight * energy_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1287
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + energy
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "energy": energy,
        "joint_limit": joint_limit,
    }
    return total, terms
