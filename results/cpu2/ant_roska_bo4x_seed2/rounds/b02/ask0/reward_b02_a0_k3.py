# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 0.02108, "temperature": 2.613}, {"name": "heading", "transform": "exp", "weight": 0.2774, "temperature": 0.1465}, {"name": "action_cost", "transform": "linear", "weight": 0.006625, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.09312, "temperature": 3.035}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.02108
    progress_temperature = 2.613
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2774
    heading_temperature = 0.1465
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.006625
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.09312
    spin_temperature = 3.035
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
