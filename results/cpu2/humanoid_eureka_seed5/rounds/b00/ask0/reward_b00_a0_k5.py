# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.436, "temperature": 1.464}, {"name": "heading", "transform": "linear", "weight": 0.6103, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.3629, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2883, "temperature": 1.128}, {"name": "joint_limit", "transform": "linear", "weight": 0.08677, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.436
    forward_velocity_temperature = 1.464
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6103
    heading = heading_weight * heading_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.3629
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2883
    action_cost_temperature = 1.128
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.08677
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = forward_velocity
    total = total + heading
    total = total + alive
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "alive": alive,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
