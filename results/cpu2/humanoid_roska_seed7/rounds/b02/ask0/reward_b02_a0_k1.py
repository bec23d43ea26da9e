# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 1, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 2.059, "temperature": 4.142}, {"name": "upright", "transform": "exp", "weight": 0.03866, "temperature": 0.3539}, {"name": "alive", "transform": "linear", "weight": 0.2504, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.02252, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.01341, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 2.059
    forward_velocity_temperature = 4.142
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.03866
    upright_temperature = 0.3539
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.2504
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.02252
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.01341
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + upright
    total = total + alive
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "alive": alive,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
