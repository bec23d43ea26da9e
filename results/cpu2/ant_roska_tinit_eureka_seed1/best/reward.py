# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 4, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "linear", "weight": 0.9229, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.5893, "temperature": 0.2039}, {"name": "upright", "transform": "exp", "weight": 0.2848, "temperature": 0.4272}, {"name": "energy", "transform": "linear", "weight": 0.06391, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.06466, "temperature": 1.134}]}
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
    forward_velocity_weight = 0.9229
    forward_velocity = forward_velocity_weight * forward_velocity_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5893
    heading_temperature = 0.2039
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2848
    upright_temperature = 0.4272
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.06391
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.06466
    action_cost_temperature = 1.134
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    total = forward_velocity
    total = total + heading
    total = total + upright
    total = total + energy
    total = total + action_cost
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "heading": heading,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
    }
    return total, terms
