# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.0916, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.03797, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2242, "temperature": 0.8788}]}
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
    progress_weight = 0.0916
    progress = progress_weight * progress_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03797
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2242
    action_cost_temperature = 0.8788
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
