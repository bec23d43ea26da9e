# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 4, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 0.893, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.05, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.6566, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.1018, "temperature": 2.146}]}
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
    forward_velocity_weight = 0.893
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.05
    upright = upright_weight * upright_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.6566
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1018
    energy_temperature = 2.146
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    total = forward_velocity
    total = total + upright
    total = total + alive
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "alive": alive,
        "energy": energy,
    }
    return total, terms
