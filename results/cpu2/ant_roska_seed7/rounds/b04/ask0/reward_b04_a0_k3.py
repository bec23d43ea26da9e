# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 2.876, "temperature": null}, {"name": "heading", "transform": "linear", "weight": 0.1605, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.1537, "temperature": 0.07151}, {"name": "alive", "transform": "linear", "weight": 0.7696, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.02407, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.2771, "temperature": 0.4471}, {"name": "spin", "transform": "exp", "weight": 0.1204, "temperature": 12.25}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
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
    progress_weight = 2.876
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.1605
    heading = heading_weight * heading_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.1537
    upright_temperature = 0.07151
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.7696
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.02407
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.2771
    action_cost_temperature = 0.4471
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1204
    spin_temperature = 12.25
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + alive
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
