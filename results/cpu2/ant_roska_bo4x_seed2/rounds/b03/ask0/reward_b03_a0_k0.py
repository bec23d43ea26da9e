# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.01381, "temperature": 1.533}, {"name": "heading", "transform": "linear", "weight": 0.5988, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.02527, "temperature": 1.294}, {"name": "alive", "transform": "linear", "weight": 0.4204, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.00795, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.01381
    progress_temperature = 1.533
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5988
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.02527
    height_temperature = 1.294
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4204
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.00795
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + heading
    total = total + height
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
