# roska-design: {"v": 1, "family": "locomotion", "task": "humanoid", "round": 1, "sample": 0, "origin": "refine", "terms": [{"name": "progress", "transform": "linear", "weight": 3.099, "temperature": null}, {"name": "alive", "transform": "linear", "weight": 0.2519, "temperature": null}, {"name": "energy", "transform": "exp", "weight": 0.2266, "temperature": 1.208}, {"name": "action_cost", "transform": "exp", "weight": 0.143, "temperature": 1.672}, {"name": "joint_limit", "transform": "linear", "weight": 0.312, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.059, "temperature": 3.825}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.099
    progress = progress_weight * progress_raw

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 0.2519
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.2266
    energy_temperature = 1.208
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    # action_cost: mean squared action: smooth, economical control
    action_cost_raw = (actions * actions).mean(dim=-1)
    action_cost_weight = 0.143
    action_cost_temperature = 1.672
    action_cost = action_cost_weight * torch.exp(-action_cost_raw / action_cost_temperature)

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.312
    joint_limit = -joint_limit_weight * joint_limit_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.059
    spin_temperature = 3.825
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + alive
    total = total + energy
    total = total + action_cost
    total = total + joint_limit
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "alive": alive,
        "energy": energy,
        "action_cost": action_cost,
        "joint_limit": joint_limit,
        "spin": spin,
    }
    return total, terms
