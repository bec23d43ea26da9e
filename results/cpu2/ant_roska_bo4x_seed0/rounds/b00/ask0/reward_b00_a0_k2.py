# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.9337, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 1.0, "temperature": 0.3878}, {"name": "alive", "transform": "linear", "weight": 0.3615, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.04166, "temperature": null}]}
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
    progress_weight = 0.9337
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading_temperature = 0.3878
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.3615
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.04166
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + heading
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
