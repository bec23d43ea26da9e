# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.575, "temperature": 1.488}, {"name": "upright", "transform": "exp", "weight": 0.1565, "temperature": 0.1094}, {"name": "height", "transform": "linear", "weight": 0.4701, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.03699, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.4055, "temperature": 1.034}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.575
    forward_velocity_temperature = 1.488
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1565
    upright_temperature = 0.1094
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.4701
    height = height_weight * height_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.03699
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4055
    action_cost_temperature = 1.034
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = forward_velocity
    total = total + upright
    total = total + height
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "height": height,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
