# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.232, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.08676, "temperature": 0.2636}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.232
    progress = progress_weight * progress_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.08676
    action_cost_temperature = 0.2636
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
    }
    return total, terms
