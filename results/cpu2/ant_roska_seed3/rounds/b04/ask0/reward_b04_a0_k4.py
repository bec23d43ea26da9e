# roska-design: {"v": 1, "family": "locomotion", "task": "ant", "round": 4, "sample": 4, "origin": "refine", "terms": [{"name": "progress", "transform": "tanh", "weight": 2.008, "temperature": 3.869}, {"name": "heading", "transform": "exp", "weight": 0.5559, "temperature": 0.5563}, {"name": "upright", "transform": "exp", "weight": 0.08849, "temperature": 0.7446}, {"name": "energy", "transform": "exp", "weight": 0.2231, "temperature": 3.643}]}
import torch
from typing import Dict, Tuple


def compute_reward(
    potentials: torch.Tensor,
    prev_potentials: torch.Tensor,
    up_proj: torch.Tensor,
    heading_proj: torch.Tensor,
    dof_vel: torch.Tensor,
    actions: torch.Tensor,
) -> Tuple[torch.Tensor, Dict[str, torch.Tensor]]:
    # progress: speed towards the target, m/s (change of the potential -distance/dt)
    progress_raw = (potentials - prev_potentials).float()
    progress_weight = 2.008
    progress_temperature = 3.869
    progress = progress_weight * torch.tanh(progress_raw / progress_temperature)

    # heading: alignment of the torso's forward axis with the direction to the target
    heading_raw = heading_proj
    heading_weight = 0.5559
    heading_temperature = 0.5563
    heading = heading_weight * torch.exp(-(1.0 - heading_raw) / heading_temperature)

    # upright: alignment of the torso's up axis with the world's up axis
    upright_raw = up_proj
    upright_weight = 0.08849
    upright_temperature = 0.7446
    upright = upright_weight * torch.exp(-(1.0 - upright_raw) / upright_temperature)

    # energy: mean |action x joint velocity|, the power spent
    energy_raw = torch.abs(actions * dof_vel).mean(dim=-1)
    energy_weight = 0.2231
    energy_temperature = 3.643
    energy = energy_weight * torch.exp(-energy_raw / energy_temperature)

    total = progress
    total = total + heading
    total = total + upright
    total = total + energy
    terms: Dict[str, torch.Tensor] = {
        "progress": progress,
        "heading": heading,
        "upright": upright,
        "energy": energy,
    }
    return total, terms
