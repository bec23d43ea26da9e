# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 3, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 0.8124, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.2896, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.9911, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    targets: torch.Tensor,
    heading_proj: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 0.8124
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2896
    heading = heading_weight * heading_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.9911
    alive = alive_weight * alive_raw

    total = forward_velocity
    total = total + heading
    total = total + alive
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "alive": alive,
    }
    return total, terms
