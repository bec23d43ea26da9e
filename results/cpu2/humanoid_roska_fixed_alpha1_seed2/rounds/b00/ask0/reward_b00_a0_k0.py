# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 0, "origin": "fresh", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 0.6678, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.008387, "temperature": null}]}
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
    forward_velocity_weight = 0.6678
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.008387
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "spin": spin,
    }
    return total, terms
