
import torch


@torch.jit.script
def compute_reward(
    potentials: torch.Tensor, prev_potentials: torch.Tensor, up_proj: torch.Tensor
) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    progress = (potentials - prev_potentials).float()
    upright = 0.1 * up_proj
    return progress + upright, {"progress": progress, "upright": upright}
