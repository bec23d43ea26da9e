# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.906, "temperature": 2.613}, {"name": "action_cost", "transform": "linear", "weight": 0.01458, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.906
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01458
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
    }
    return total, terms
