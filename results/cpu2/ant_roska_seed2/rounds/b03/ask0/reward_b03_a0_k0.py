# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.04959, "temperature": 1.504}, {"name": "energy", "transform": "linear", "weight": 0.1018, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.01526, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.04959
    progress_temperature = 1.504
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1018
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01526
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
