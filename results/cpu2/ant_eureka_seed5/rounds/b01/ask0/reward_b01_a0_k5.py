# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 6.741, "temperature": 1.928}, {"name": "action_cost", "transform": "linear", "weight": 0.01898, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 6.741
    progress_temperature = 1.928
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01898
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
    }
    return total, terms
