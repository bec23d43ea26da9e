# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 5.327, "temperature": 7.466}, {"name": "heading", "transform": "linear", "weight": 0.7441, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.08349, "temperature": 0.3464}, {"name": "action_cost", "transform": "linear", "weight": 0.0245, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 5.327
    forward_velocity_temperature = 7.466
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.7441
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08349
    upright_temperature = 0.3464
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.0245
    action_cost = -action_cost_weight * action_cost_raw

    total = forward_velocity
    total = total + heading
    total = total + upright
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
        "action_cost": action_cost,
    }
    return total, terms
