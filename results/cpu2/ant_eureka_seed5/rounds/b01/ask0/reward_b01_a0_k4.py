# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.904, "temperature": 3.388}, {"name": "heading", "transform": "exp", "weight": 0.8314, "temperature": 0.2334}, {"name": "action_cost", "transform": "linear", "weight": 0.03257, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.1249, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.904
    progress_temperature = 3.388
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.8314
    heading_temperature = 0.2334
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.03257
    action_cost = -action_cost_weight * action_cost_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1249
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
