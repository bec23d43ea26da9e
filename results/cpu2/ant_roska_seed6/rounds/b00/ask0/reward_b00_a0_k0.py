# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.299, "temperature": 3.808}, {"name": "alive", "transform": "linear", "weight": 0.4836, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.02141, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.299
    forward_velocity_temperature = 3.808
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.4836
    alive = alive_weight * alive_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.02141
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + alive
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "alive": alive,
        "spin": spin,
    }
    return total, terms
