# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 8.709, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 2.0, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1463, "temperature": 6.241}, {"name": "alive", "transform": "linear", "weight": 0.796, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.1168, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.1747, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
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
    progress_weight = 8.709
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 2.0
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1463
    height_temperature = 6.241
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.796
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1168
    energy = -energy_weight * energy_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1747
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + height
    total = total + alive
    total = total + energy
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "alive": alive,
        "energy": energy,
        "joint_limit": joint_limit,
    }
    return total, terms
