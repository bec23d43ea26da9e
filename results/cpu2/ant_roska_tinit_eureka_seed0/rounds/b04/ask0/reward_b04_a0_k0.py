# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 5.144, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.5979, "temperature": 0.2021}, {"name": "upright", "transform": "linear", "weight": 0.08086, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.1399, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.01142, "temperature": null}, {"name": "spin", "transform": "linear", "weight": 0.05392, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 5.144
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5979
    heading_temperature = 0.2021
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08086
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.1399
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.01142
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.05392
    spin = -spin_weight * spin_raw

    total = progress
    total = total + heading
    total = total + upright
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
