# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.481, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.09155, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.07228, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.4004, "temperature": 0.6531}, {"name": "spin", "transform": "exp", "weight": 0.1068, "temperature": 0.9344}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.481
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.09155
    upright = upright_weight * upright_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.07228
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4004
    action_cost_temperature = 0.6531
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1068
    spin_temperature = 0.9344
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + upright
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
