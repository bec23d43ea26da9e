# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 12.36, "temperature": 2.06}, {"name": "height", "transform": "tanh", "weight": 0.1263, "temperature": 1.044}, {"name": "energy", "transform": "linear", "weight": 0.1119, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.05889, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.1679, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 12.36
    progress_temperature = 2.06
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1263
    height_temperature = 1.044
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1119
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.05889
    action_cost = -action_cost_weight * action_cost_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1679
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + height
    total = total + energy
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "energy": energy,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
