# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.988, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.0454, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.8985, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.1136, "temperature": null}]}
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
    progress_weight = 1.988
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.0454
    upright = upright_weight * upright_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.8985
    alive = alive_weight * alive_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1136
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + upright
    total = total + alive
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "alive": alive,
        "joint_limit": joint_limit,
    }
    return total, terms
