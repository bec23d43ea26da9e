# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 2.0, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1205, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.3635, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.1375, "temperature": 0.5093}]}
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
    progress_weight = 2.0
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1205
    upright = upright_weight * upright_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.3635
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1375
    action_cost_temperature = 0.5093
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + upright
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
