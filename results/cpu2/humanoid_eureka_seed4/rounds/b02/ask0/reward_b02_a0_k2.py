# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.07135, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.366, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.005536, "temperature": null}]}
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
    progress_weight = 0.07135
    progress = progress_weight * progress_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.366
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.005536
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
