# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.548, "temperature": 1.599}, {"name": "upright", "transform": "exp", "weight": 0.433, "temperature": 0.1745}, {"name": "action_cost", "transform": "exp", "weight": 0.4616, "temperature": 0.7436}, {"name": "joint_limit", "transform": "linear", "weight": 0.09089, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.548
    progress_temperature = 1.599
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.433
    upright_temperature = 0.1745
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4616
    action_cost_temperature = 0.7436
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.09089
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + upright
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
