# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.2, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.1708, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1046, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.149, "temperature": 2.566}, {"name": "action_cost", "transform": "exp", "weight": 0.252, "temperature": 0.6302}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.2
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.1708
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1046
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.149
    energy_temperature = 2.566
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.252
    action_cost_temperature = 0.6302
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
