# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.06974, "temperature": 8.657}, {"name": "height", "transform": "tanh", "weight": 0.08313, "temperature": 0.6058}, {"name": "action_cost", "transform": "linear", "weight": 0.0058, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.0412, "temperature": 1.932}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.06974
    progress_temperature = 8.657
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.08313
    height_temperature = 0.6058
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.0058
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.0412
    spin_temperature = 1.932
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + height
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "height": height,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
