# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 3, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 1.362, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.4597, "temperature": 0.8144}, {"name": "energy", "transform": "linear", "weight": 0.09282, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.1082, "temperature": 3.122}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 1.362
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.4597
    upright_temperature = 0.8144
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.09282
    energy = -energy_weight * energy_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1082
    spin_temperature = 3.122
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = forward_velocity
    total = total + upright
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
