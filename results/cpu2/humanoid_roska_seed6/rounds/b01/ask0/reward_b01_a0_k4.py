# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 8.819, "temperature": 1.958}, {"name": "heading", "transform": "exp", "weight": 0.5794, "temperature": 0.5457}, {"name": "upright", "transform": "exp", "weight": 0.9967, "temperature": 0.0988}, {"name": "alive", "transform": "linear", "weight": 0.4529, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.4616, "temperature": 1.141}, {"name": "joint_limit", "transform": "linear", "weight": 0.09089, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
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
    progress_weight = 8.819
    progress_temperature = 1.958
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5794
    heading_temperature = 0.5457
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.9967
    upright_temperature = 0.0988
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4529
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4616
    action_cost_temperature = 1.141
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.09089
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + alive
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "alive": alive,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
