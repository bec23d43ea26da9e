# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 0, "sample": 4, "origin": "fresh", "terms": [{"name": "progress", "transform": "tanh", "weight": 1.046, "temperature": 3.343}, {"name": "heading", "transform": "exp", "weight": 0.6793, "temperature": 0.3969}, {"name": "alive", "transform": "linear", "weight": 0.3592, "temperature": null}, {"name": "action_cost", "transform": "linear", "weight": 0.0289, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.1902, "temperature": 4.217}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    heading_proj: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 1.046
    progress_temperature = 3.343
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.6793
    heading_temperature = 0.3969
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.3592
    alive = alive_weight * alive_raw

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.0289
    action_cost = -action_cost_weight * action_cost_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1902
    spin_temperature = 4.217
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + alive
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "alive": alive,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
