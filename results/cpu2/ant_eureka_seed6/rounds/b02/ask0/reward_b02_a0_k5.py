# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 2, "sample": 5, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 3.095, "temperature": 3.896}, {"name": "heading", "transform": "exp", "weight": 0.416, "temperature": 0.1917}, {"name": "upright", "transform": "exp", "weight": 0.2315, "temperature": 0.1009}, {"name": "alive", "transform": "linear", "weight": 1.178, "temperature": null}, {"name": "energy", "transform": "linear", "weight": 0.0805, "temperature": null}, {"name": "joint_limit", "transform": "linear", "weight": 0.05535, "temperature": null}, {"name": "spin", "transform": "exp", "weight": 0.1189, "temperature": 1.804}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    torso_position: torch.Tensor,
    ang_velocity: torch.Tensor,
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_pos: torch.Tensor,
    dof_vel: torch.Tensor,
    dof_limits_lower: torch.Tensor,
    dof_limits_upper: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 3.095
    progress_temperature = 3.896
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.416
    heading_temperature = 0.1917
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.2315
    upright_temperature = 0.1009
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # alive: a bonus for every step the robot keeps going
    alive_raw = torch.ones_like(torso_position[:, 0])
    alive_weight = 1.178
    alive = alive_weight * alive_raw

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.0805
    energy = -energy_weight * energy_raw

    # joint_limit: fraction of joints within 2% of a limit
    joint_limit_span = (dof_limits_upper - dof_limits_lower).clamp_min(1e-6)
    joint_limit_pos = 2.0 * (dof_pos - dof_limits_lower) / joint_limit_span - 1.0
    joint_limit_raw = (torch.abs(joint_limit_pos) > 0.98).float().mean(dim=-1)
    joint_limit_weight = 0.05535
    joint_limit = -joint_limit_weight * joint_limit_raw

    # spin: torso angular speed, rad/s
    spin_raw = torch.norm(ang_velocity, p=2, dim=-1)
    spin_weight = 0.1189
    spin_temperature = 1.804
    spin = spin_weight * torch.exp(-spin_raw / spin_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + alive
    total = total + energy
    total = total + joint_limit
    total = total + spin
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "alive": alive,
        "energy": energy,
        "joint_limit": joint_limit,
        "spin": spin,
    }
    return total, terms
