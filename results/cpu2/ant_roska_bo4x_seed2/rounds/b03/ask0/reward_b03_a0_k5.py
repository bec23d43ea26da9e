# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.02108, "temperature": 2.613}, {"name": "height", "transform": "tanh", "weight": 0.02527, "temperature": 1.294}, {"name": "action_cost", "transform": "linear", "weight": 0.01222, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.02108
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.02527
    height_temperature = 1.294
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01222
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + height
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "action_cost": action_cost,
    }
    return total, terms
