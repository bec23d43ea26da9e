# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 4.0, "temperature": 5.947}, {"name": "upright", "transform": "exp", "weight": 0.08314, "temperature": 0.4626}, {"name": "height", "transform": "tanh", "weight": 0.3436, "temperature": 0.97}, {"name": "action_cost", "transform": "linear", "weight": 0.02031, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 4.0
    forward_velocity_temperature = 5.947
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08314
    upright_temperature = 0.4626
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.3436
    height_temperature = 0.97
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.02031
    action_cost = -action_cost_weight * action_cost_raw

    total = forward_velocity
    total = total + upright
    total = total + height
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "height": height,
        "action_cost": action_cost,
    }
    return total, terms
