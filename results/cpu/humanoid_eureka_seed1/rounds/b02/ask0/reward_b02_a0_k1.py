# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 1, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.881, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.8764, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.4094, "temperature": 0.4412}]}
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
    progress_weight = 2.881
    progress = progress_weight * progress_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.8764
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4094
    action_cost_temperature = 0.4412
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
