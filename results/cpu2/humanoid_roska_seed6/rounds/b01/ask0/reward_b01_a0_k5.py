# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.9181, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.7523, "temperature": 1.005}, {"name": "joint_limit", "transform": "linear", "weight": 0.1767, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.03829, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.9181
    progress = progress_weight * progress_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.7523
    action_cost_temperature = 1.005
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1767
    joint_limit = -joint_limit_weight * joint_limit_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.03829
    spin = -spin_weight * spin_raw

    total = progress
    total = total + action_cost
    total = total + joint_limit
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
        "spin": spin,
    }
    return total, terms
