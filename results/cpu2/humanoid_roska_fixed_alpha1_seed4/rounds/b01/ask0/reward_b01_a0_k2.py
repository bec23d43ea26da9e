# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 2, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.349, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 1.0, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.04596, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.349
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading = heading_weight * heading_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.04596
    action_cost = -action_cost_weight * action_cost_raw

    total = progress
    total = total + heading
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "action_cost": action_cost,
    }
    return total, terms
