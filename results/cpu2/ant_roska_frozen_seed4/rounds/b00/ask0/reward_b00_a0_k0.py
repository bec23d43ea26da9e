# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.8539, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.9168, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.4606, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.1818, "temperature": 3.53}, {"name": "action_cost", "transform": "exp", "weight": 0.09233, "temperature": 0.5697}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.8539
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.9168
    heading = heading_weight * heading_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4606
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1818
    energy_temperature = 3.53
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.09233
    action_cost_temperature = 0.5697
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + heading
    total = total + alive
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
