# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 1.852, "temperature": 2.123}, {"name": "joint_limit", "transform": "linear", "weight": 0.2833, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.852
    progress_temperature = 2.123
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.2833
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "joint_limit": joint_limit,
    }
    return total, terms
