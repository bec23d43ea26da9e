# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.6485, "temperature": null}, {"name": "height", "transform": "linear", "weight": 0.486, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.4466, "temperature": 0.533}, {"name": "spin", "transform": "linear", "weight": 0.01185, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.6485
    progress = progress_weight * progress_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.486
    height = height_weight * height_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4466
    action_cost_temperature = 0.533
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.01185
    spin = -spin_weight * spin_raw

    total = progress
    total = total + height
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
