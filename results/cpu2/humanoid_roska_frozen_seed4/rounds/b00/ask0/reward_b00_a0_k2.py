# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 2.0, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.2102, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.1961, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.04133, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.0
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2102
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1961
    upright = upright_weight * upright_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.04133
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "action_cost": action_cost,
    }
    return total, terms
