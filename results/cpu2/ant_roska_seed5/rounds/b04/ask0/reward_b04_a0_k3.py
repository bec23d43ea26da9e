# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 3, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 10.35, "temperature": 8.367}, {"name": "height", "transform": "tanh", "weight": 0.1033, "temperature": 0.7134}, {"name": "alive", "transform": "linear", "weight": 0.4699, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2594, "temperature": 0.37}, {"name": "spin", "transform": "linear", "weight": 0.007822, "temperature": null}]}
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
    forward_velocity_weight = 10.35
    forward_velocity_temperature = 8.367
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1033
    height_temperature = 0.7134
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4699
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2594
    action_cost_temperature = 0.37
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.007822
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + height
    total = total + alive
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "height": height,
        "alive": alive,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
