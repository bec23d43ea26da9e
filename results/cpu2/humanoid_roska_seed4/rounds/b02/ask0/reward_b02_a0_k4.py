# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.1511, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.2732, "temperature": 0.2974}, {"name": "height", "transform": "tanh", "weight": 0.2337, "temperature": 1.151}, {"name": "alive", "transform": "linear", "weight": 0.2388, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.1006, "temperature": 0.8523}]}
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
    progress_weight = 0.1511
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2732
    upright_temperature = 0.2974
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.2337
    height_temperature = 1.151
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.2388
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1006
    action_cost_temperature = 0.8523
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + upright
    total = total + height
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
