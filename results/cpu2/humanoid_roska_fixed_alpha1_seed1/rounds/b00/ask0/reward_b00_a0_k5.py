# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.7148, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.05, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.3109, "temperature": 0.3907}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.7148
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.05
    upright = upright_weight * upright_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.3109
    action_cost_temperature = 0.3907
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + upright
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "action_cost": action_cost,
    }
    return total, terms
