# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 2, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 0.3047, "temperature": null}, {"name": "upright", "transform": "exp", "weight": 0.165, "temperature": 0.4818}, {"name": "height", "transform": "linear", "weight": 0.1058, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.2519, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.3805, "temperature": 1.208}, {"name": "action_cost", "transform": "exp", "weight": 0.09795, "temperature": 1.123}, {"name": "spin", "transform": "exp", "weight": 0.059, "temperature": 2.81}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 0.3047
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.165
    upright_temperature = 0.4818
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1058
    height = height_weight * height_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.2519
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.3805
    energy_temperature = 1.208
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.09795
    action_cost_temperature = 1.123
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.059
    spin_temperature = 2.81
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + upright
    total = total + height
    total = total + alive
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "upright": upright,
        "height": height,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
