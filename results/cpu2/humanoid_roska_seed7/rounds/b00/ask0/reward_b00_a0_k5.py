# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 5, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 1.572, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.3886, "temperature": 0.1931}, {"name": "upright", "transform": "exp", "weight": 0.4636, "temperature": 0.2908}, {"name": "action_cost", "transform": "exp", "weight": 0.2467, "temperature": 0.4894}, {"name": "spin", "transform": "exp", "weight": 0.07573, "temperature": 1.116}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.572
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.3886
    heading_temperature = 0.1931
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.4636
    upright_temperature = 0.2908
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2467
    action_cost_temperature = 0.4894
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.07573
    spin_temperature = 1.116
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = forward_velocity
    total = total + heading
    total = total + upright
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
