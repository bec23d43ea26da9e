# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 3, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 1.157, "temperature": null}, {"name": "heading", "transform": "exp", "weight": 0.6449, "temperature": 0.174}, {"name": "height", "transform": "tanh", "weight": 0.1098, "temperature": 1.979}, {"name": "alive", "transform": "linear", "weight": 1.294, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.2123, "temperature": 1.088}, {"name": "spin", "transform": "linear", "weight": 0.01677, "temperature": null}]}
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
    progress_weight = 1.157
    progress = progress_weight * progress_raw

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6449
    heading_temperature = 0.174
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # height: torso height above the ground, m
    height_raw = torso_position[:, 2]
    height_weight = 0.1098
    height_temperature = 1.979
    height = height_weight * torch.tanh(height_raw / height_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 1.294
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.2123
    energy_temperature = 1.088
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.01677
    spin = -spin_weight * spin_raw

    total = progress
    total = total + heading
    total = total + height
    total = total + alive
    total = total + energy
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "height": height,
        "alive": alive,
        "energy": energy,
        "spin": spin,
    }
    return total, terms
