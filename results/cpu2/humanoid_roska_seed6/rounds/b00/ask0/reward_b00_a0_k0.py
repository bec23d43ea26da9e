# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 1.0, "temperature": 0.1562}, {"name": "upright", "transform": "exp", "weight": 0.3655, "temperature": 0.09806}, {"name": "action_cost", "transform": "exp", "weight": 0.42, "temperature": 0.2152}]}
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
    progress_weight = 0.5
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading_temperature = 0.1562
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.3655
    upright_temperature = 0.09806
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.42
    action_cost_temperature = 0.2152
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
