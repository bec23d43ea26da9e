# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 0, "sample": 2, "origin": "fresh", "terms": [{"name": "progress", "transform": "linear", "weight": 0.7921, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.2768, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.04335, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2771, "temperature": 0.3319}, {"name": "spin", "transform": "exp", "weight": 0.07079, "temperature": 3.301}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.7921
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2768
    heading = heading_weight * heading_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.04335
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2771
    action_cost_temperature = 0.3319
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.07079
    spin_temperature = 3.301
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
