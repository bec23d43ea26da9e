# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 1, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 7.749, "temperature": 6.119}, {"name": "action_cost", "transform": "linear", "weight": 0.02154, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.4535, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 7.749
    progress_temperature = 6.119
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.02154
    action_cost = -action_cost_weight * action_cost_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.4535
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
