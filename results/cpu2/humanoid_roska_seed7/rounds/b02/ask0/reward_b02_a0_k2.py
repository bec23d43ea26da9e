# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 2.809, "temperature": 6.047}, {"name": "upright", "transform": "exp", "weight": 0.0749, "temperature": 0.3539}, {"name": "energy", "transform": "linear", "weight": 0.03699, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.05019, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.4017, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 2.809
    forward_velocity_temperature = 6.047
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.0749
    upright_temperature = 0.3539
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03699
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.05019
    action_cost = -action_cost_weight * action_cost_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.4017
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = forward_velocity
    total = total + upright
    total = total + energy
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
