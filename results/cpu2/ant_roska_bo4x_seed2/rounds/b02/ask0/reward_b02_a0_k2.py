# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.02108, "temperature": 2.613}, {"name": "upright", "transform": "exp", "weight": 0.1422, "temperature": 0.4851}, {"name": "action_cost", "transform": "exp", "weight": 0.1441, "temperature": 0.2383}]}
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
    progress_weight = 0.02108
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1422
    upright_temperature = 0.4851
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1441
    action_cost_temperature = 0.2383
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
