# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 1.0, "temperature": 6.0}, {"name": "heading", "transform": "exp", "weight": 0.6813, "temperature": 0.4242}, {"name": "upright", "transform": "exp", "weight": 0.4628, "temperature": 0.341}, {"name": "joint_limit", "transform": "linear", "weight": 0.1087, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.0
    progress_temperature = 6.0
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6813
    heading_temperature = 0.4242
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.4628
    upright_temperature = 0.341
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.1087
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "joint_limit": joint_limit,
    }
    return total, terms
