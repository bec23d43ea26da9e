# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 4, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.483, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.7458, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.2049, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.1888, "temperature": 0.1641}, {"name": "joint_limit", "transform": "linear", "weight": 0.3152, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.3211, "temperature": 2.025}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.483
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.7458
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2049
    upright = upright_weight * upright_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1888
    action_cost_temperature = 0.1641
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.3152
    joint_limit = -joint_limit_weight * joint_limit_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.3211
    spin_temperature = 2.025
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + action_cost
    total = total + joint_limit
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
        "spin": spin,
    }
    return total, terms
