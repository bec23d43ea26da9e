# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 14.47, "temperature": 2.883}, {"name": "heading", "transform": "exp", "weight": 0.6811, "temperature": 0.3427}, {"name": "upright", "transform": "linear", "weight": 0.09959, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.189, "temperature": 0.5048}, {"name": "energy", "transform": "linear", "weight": 0.02101, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 1.385, "temperature": 0.372}, {"name": "joint_limit", "transform": "linear", "weight": 0.1325, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 14.47
    progress_temperature = 2.883
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6811
    heading_temperature = 0.3427
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.09959
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.189
    height_temperature = 0.5048
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.02101
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 1.385
    action_cost_temperature = 0.372
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1325
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + height
    total = total + energy
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "height": height,
        "energy": energy,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
