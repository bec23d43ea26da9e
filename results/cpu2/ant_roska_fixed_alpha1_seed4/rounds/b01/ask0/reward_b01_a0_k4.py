# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 1, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 3.266, "temperature": null}, {"name": "upright", "transform": "linear", "weight": 0.05411, "temperature": null}, {"name": "height", "transform": "tanh", "weight": 0.1824, "temperature": 1.114}, {"name": "alive", "transform": "linear", "weight": 0.9437, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.04451, "temperature": null}, {"name": "action_cost", "transform": "exp", "weight": 0.192, "temperature": 0.6334}, {"name": "spin", "transform": "exp", "weight": 0.1322, "temperature": 0.6673}]}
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
    progress_weight = 3.266
    progress = progress_weight * progress_raw

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.05411
    upright = upright_weight * upright_raw

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1824
    height_temperature = 1.114
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.9437
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.04451
    energy = -energy_weight * energy_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.192
    action_cost_temperature = 0.6334
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1322
    spin_temperature = 0.6673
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
