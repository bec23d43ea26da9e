# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.9709, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 1.0, "temperature": null}, {"name": "height", "transform": "linear", "weight": 0.3979, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.1392, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.9709
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.3979
    height = height_weight * height_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1392
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + height
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "joint_limit": joint_limit,
    }
    return total, terms
