# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 4, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.911, "temperature": 3.676}, {"name": "height", "transform": "tanh", "weight": 0.1737, "temperature": 0.5773}, {"name": "alive", "transform": "linear", "weight": 0.371, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.008509, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.4256, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.911
    forward_velocity_temperature = 3.676
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1737
    height_temperature = 0.5773
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.371
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.008509
    action_cost = -action_cost_weight * action_cost_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.4256
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = forward_velocity
    total = total + height
    total = total + alive
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "height": height,
        "alive": alive,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
