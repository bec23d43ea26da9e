# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.06324, "temperature": 4.908}, {"name": "action_cost", "transform": "linear", "weight": 0.005727, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.01569, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.06324
    progress_temperature = 4.908
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.005727
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.01569
    spin = -spin_weight * spin_raw

    total = progress
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
