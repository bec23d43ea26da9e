# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 3.877, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.3366, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1867, "temperature": 3.242}, {"name": "alive", "transform": "linear", "weight": 0.8949, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.3038, "temperature": 2.297}, {"name": "action_cost", "transform": "exp", "weight": 0.1406, "temperature": 0.2263}]}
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
    progress_weight = 3.877
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3366
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1867
    height_temperature = 3.242
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.8949
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.3038
    energy_temperature = 2.297
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1406
    action_cost_temperature = 0.2263
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + heading
    total = total + height
    total = total + alive
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
