# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 1.665, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.1913, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.665
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.1913
    alive = alive_weight * alive_raw

    total = forward_velocity
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "alive": alive,
    }
    return total, terms
