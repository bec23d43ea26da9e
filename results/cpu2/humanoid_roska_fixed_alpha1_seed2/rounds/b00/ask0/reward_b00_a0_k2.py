# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.658, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.3514, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.1414, "temperature": 2.058}, {"name": "action_cost", "transform": "linear", "weight": 0.01183, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.658
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3514
    heading = heading_weight * heading_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1414
    energy_temperature = 2.058
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01183
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + heading
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
