# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.575, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.09261, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.04335, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2771, "temperature": 0.2196}, {"name": "joint_limit", "transform": "linear", "weight": 0.107, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.1204, "temperature": 2.723}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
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
    progress_weight = 1.575
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.09261
    heading = heading_weight * heading_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.04335
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2771
    action_cost_temperature = 0.2196
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.107
    joint_limit = -joint_limit_weight * joint_limit_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1204
    spin_temperature = 2.723
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + energy
    total = total + action_cost
    total = total + joint_limit
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "energy": energy,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
        "spin": spin,
    }
    return total, terms
