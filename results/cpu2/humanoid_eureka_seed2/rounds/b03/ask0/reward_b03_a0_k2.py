# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 3, "sample": 2, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 0.1262, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.01003, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.002125, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 0.1262
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01003
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.002125
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
