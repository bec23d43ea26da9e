# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.917, "temperature": 2.5}, {"name": "action_cost", "transform": "exp", "weight": 0.2965, "temperature": 0.9335}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.917
    forward_velocity_temperature = 2.5
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2965
    action_cost_temperature = 0.9335
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = forward_velocity
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "action_cost": action_cost,
    }
    return total, terms
