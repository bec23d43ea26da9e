# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.1052, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.08694, "temperature": 0.1221}, {"name": "height", "transform": "tanh", "weight": 0.2042, "temperature": 1.0}, {"name": "action_cost", "transform": "exp", "weight": 0.2453, "temperature": 0.4585}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.1052
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08694
    upright_temperature = 0.1221
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.2042
    height_temperature = 1.0
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2453
    action_cost_temperature = 0.4585
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + upright
    total = total + height
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "action_cost": action_cost,
    }
    return total, terms
