# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.427, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.009227, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.427
    progress = progress_weight * progress_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.009227
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
    }
    return total, terms
