# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 4, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 5.727, "temperature": 9.194}, {"name": "heading", "transform": "exp", "weight": 0.2469, "temperature": 0.6733}, {"name": "action_cost", "transform": "exp", "weight": 0.2594, "temperature": 0.4038}, {"name": "spin", "transform": "linear", "weight": 0.02199, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 5.727
    forward_velocity_temperature = 9.194
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2469
    heading_temperature = 0.6733
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2594
    action_cost_temperature = 0.4038
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.02199
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + heading
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
