# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 2, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 6.099, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 1.0, "temperature": 0.4344}, {"name": "upright", "transform": "exp", "weight": 0.1138, "temperature": 0.1915}, {"name": "alive", "transform": "linear", "weight": 0.3311, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.5646, "temperature": 2.024}, {"name": "action_cost", "transform": "exp", "weight": 0.1957, "temperature": 0.1771}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 6.099
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 1.0
    heading_temperature = 0.4344
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1138
    upright_temperature = 0.1915
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.3311
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.5646
    energy_temperature = 2.024
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1957
    action_cost_temperature = 0.1771
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = forward_velocity
    total = total + heading
    total = total + upright
    total = total + alive
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
