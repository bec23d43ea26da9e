# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 1.007, "temperature": 1.599}, {"name": "upright", "transform": "exp", "weight": 0.6203, "temperature": 0.1621}, {"name": "energy", "transform": "linear", "weight": 0.02101, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.5664, "temperature": 0.7825}, {"name": "joint_limit", "transform": "linear", "weight": 0.0841, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.007
    progress_temperature = 1.599
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.6203
    upright_temperature = 0.1621
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.02101
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.5664
    action_cost_temperature = 0.7825
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.0841
    joint_limit = -joint_limit_weight * joint_limit_raw

    total = progress
    total = total + upright
    total = total + energy
    total = total + action_cost
    total = total + joint_limit
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
    }
    return total, terms
