# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.2747, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.3804, "temperature": 0.09161}, {"name": "height", "transform": "tanh", "weight": 0.2042, "temperature": 1.0}, {"name": "joint_limit", "transform": "linear", "weight": 0.3167, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.2747
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.3804
    upright_temperature = 0.09161
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.2042
    height_temperature = 1.0
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.3167
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + upright
    total = total + height
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "joint_limit": joint_limit,
    }
    return total, terms
