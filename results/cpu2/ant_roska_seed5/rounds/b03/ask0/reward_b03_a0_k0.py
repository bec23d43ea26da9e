# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 3, "sample": 0, "origin": "refine", "terms": [{"name": "forward_velocity", "transform": "tanh", "weight": 3.936, "temperature": 10.63}, {"name": "alive", "transform": "linear", "weight": 0.7612, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.186, "temperature": 1.843}, {"name": "action_cost", "transform": "exp", "weight": 0.4892, "temperature": 1.147}, {"name": "spin", "transform": "linear", "weight": 0.008871, "temperature": null}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    velocity: torch.Tensor,
    ang_velocity: torch.Tensor,
    targets: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # forward_velocity: torso velocity along the horizontal direction to the target, m/s
    forward_velocity_dir = targets[:, 0:2] - torso_position[:, 0:2]
    forward_velocity_dir = forward_velocity_dir / torch.norm(forward_velocity_dir, p=2, dim=-1, keepdim=True).clamp_min(1e-6)
    forward_velocity_raw = (velocity[:, 0:2] * forward_velocity_dir).sum(dim=-1)
    forward_velocity_weight = 3.936
    forward_velocity_temperature = 10.63
    forward_velocity = forward_velocity_weight * torch.tanh(forward_velocity_raw / forward_velocity_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.7612
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.186
    energy_temperature = 1.843
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.4892
    action_cost_temperature = 1.147
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.008871
    spin = -spin_weight * spin_raw

    total = forward_velocity
    total = total + alive
    total = total + energy
    total = total + action_cost
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "forward_velocity": forward_velocity,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
        "spin": spin,
    }
    return total, terms
