# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 1.766, "temperature": 1.643}, {"name": "upright", "transform": "exp", "weight": 0.1714, "temperature": 0.4742}, {"name": "action_cost", "transform": "exp", "weight": 0.3183, "temperature": 0.3849}, {"name": "spin", "transform": "exp", "weight": 0.1618, "temperature": 4.467}]}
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
    forward_velocity_weight = 1.766
    forward_velocity_temperature = 1.643
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1714
    upright_temperature = 0.4742
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.3183
    action_cost_temperature = 0.3849
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1618
    spin_temperature = 4.467
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = forward_velocity
    total = total + upright
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "upright": upright,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
