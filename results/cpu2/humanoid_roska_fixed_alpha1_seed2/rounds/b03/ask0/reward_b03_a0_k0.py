# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5183, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.5574, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.3145, "temperature": 0.08495}, {"name": "action_cost", "transform": "exp", "weight": 0.2273, "temperature": 0.4047}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.5183
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5574
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.3145
    upright_temperature = 0.08495
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2273
    action_cost_temperature = 0.4047
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "action_cost": action_cost,
    }
    return total, terms
