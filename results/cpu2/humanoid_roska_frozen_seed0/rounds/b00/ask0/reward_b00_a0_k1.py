# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 1, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.247, "temperature": 3.666}, {"name": "heading", "transform": "exp", "weight": 0.6162, "temperature": 0.1936}, {"name": "upright", "transform": "exp", "weight": 0.128, "temperature": 0.1915}, {"name": "alive", "transform": "linear", "weight": 0.9748, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.08976, "temperature": 1.008}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.247
    progress_temperature = 3.666
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6162
    heading_temperature = 0.1936
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.128
    upright_temperature = 0.1915
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.9748
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.08976
    action_cost_temperature = 1.008
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + alive
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "alive": alive,
        "action_cost": action_cost,
    }
    return total, terms
