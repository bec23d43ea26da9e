# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 0.1697, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.14, "temperature": 0.129}, {"name": "height", "transform": "linear", "weight": 0.2725, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.08395, "temperature": 1.217}, {"name": "joint_limit", "transform": "linear", "weight": 0.3528, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.01253, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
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
    forward_velocity_weight = 0.1697
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.14
    upright_temperature = 0.129
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.2725
    height = height_weight * height_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.08395
    energy_temperature = 1.217
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.3528
    joint_limit = -joint_limit_weight * joint_limit_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.01253
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + upright
    total = total + height
    total = total + energy
    total = total + joint_limit
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "height": height,
        "energy": energy,
        "joint_limit": joint_limit,
        "spin": spin,
    }
    return total, terms
