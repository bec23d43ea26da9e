# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.376, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.2768, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1957, "temperature": 1.378}, {"name": "energy", "transform": "linear", "weight": 0.0992, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.1714, "temperature": 0.202}, {"name": "spin", "transform": "exp", "weight": 0.07079, "temperature": 1.862}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.376
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.2768
    heading = heading_weight * heading_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1957
    height_temperature = 1.378
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.0992
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.1714
    action_cost_temperature = 0.202
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.07079
    spin_temperature = 1.862
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + height
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
