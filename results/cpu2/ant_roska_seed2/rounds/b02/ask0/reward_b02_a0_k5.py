# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.0228, "temperature": 2.613}, {"name": "upright", "transform": "linear", "weight": 0.07812, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.1001, "temperature": 1.038}, {"name": "action_cost", "transform": "linear", "weight": 0.01869, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.0228
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.07812
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1001
    energy_temperature = 1.038
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01869
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + upright
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
