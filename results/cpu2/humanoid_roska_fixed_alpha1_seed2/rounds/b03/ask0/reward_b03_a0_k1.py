# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 1, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.5044, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.4002, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.2782, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2972, "temperature": 0.2924}, {"name": "spin", "transform": "exp", "weight": 0.1835, "temperature": 4.386}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.5044
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.4002
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2782
    upright = upright_weight * upright_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2972
    action_cost_temperature = 0.2924
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1835
    spin_temperature = 4.386
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
