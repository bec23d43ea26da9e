# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 1, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 2.435, "temperature": 2.114}, {"name": "upright", "transform": "exp", "weight": 0.1165, "temperature": 0.3587}, {"name": "alive", "transform": "linear", "weight": 0.8885, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.08957, "temperature": null}]}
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
    forward_velocity_weight = 2.435
    forward_velocity_temperature = 2.114
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1165
    upright_temperature = 0.3587
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.8885
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.08957
    energy = -energy_weight * energy_raw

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
