"""Batched rotation helpers in torch, TorchScript-compatible.

Quaternions are ``(x, y, z, w)``, the order IsaacGym and IsaacGymEnvs use, so reward code written
for those tasks runs unchanged. MuJoCo stores ``(w, x, y, z)``: convert with :func:`wxyz_to_xyzw`
at the boundary.

:func:`quat_rotate_many` is no TorchScript: a float32 numpy version for the tasks' own
observation code.
"""

from __future__ import annotations

import numpy as np
import torch


@torch.jit.script
def wxyz_to_xyzw(q: torch.Tensor) -> torch.Tensor:
    """Reorder quaternions ``[..., 4]`` from MuJoCo's ``(w, x, y, z)`` to ``(x, y, z, w)``."""
    return torch.cat([q[..., 1:4], q[..., 0:1]], dim=-1)


@torch.jit.script
def xyzw_to_wxyz(q: torch.Tensor) -> torch.Tensor:
    """Reorder quaternions ``[..., 4]`` from ``(x, y, z, w)`` to MuJoCo's ``(w, x, y, z)``."""
    return torch.cat([q[..., 3:4], q[..., 0:3]], dim=-1)


@torch.jit.script
def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product ``a * b`` of ``[..., 4]`` xyzw quaternions."""
    x1, y1, z1, w1 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    x2, y2, z2, w2 = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return torch.stack(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ],
        dim=-1,
    )


@torch.jit.script
def quat_conjugate(q: torch.Tensor) -> torch.Tensor:
    """Conjugate (inverse for unit quaternions) of ``[..., 4]`` xyzw quaternions."""
    return torch.cat([-q[..., 0:3], q[..., 3:4]], dim=-1)


@torch.jit.script
def quat_rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors ``v [N, 3]`` by xyzw quaternions ``q [N, 4]`` (body to world)."""
    q_w = q[:, 3:4]
    q_vec = q[:, 0:3]
    a = v * (2.0 * q_w**2 - 1.0)
    b = torch.cross(q_vec, v, dim=-1) * q_w * 2.0
    c = q_vec * (q_vec * v).sum(-1, keepdim=True) * 2.0
    return a + b + c


@torch.jit.script
def quat_rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Rotate vectors ``v [N, 3]`` by the inverse of ``q [N, 4]`` (world to body)."""
    q_w = q[:, 3:4]
    q_vec = q[:, 0:3]
    a = v * (2.0 * q_w**2 - 1.0)
    b = torch.cross(q_vec, v, dim=-1) * q_w * 2.0
    c = q_vec * (q_vec * v).sum(-1, keepdim=True) * 2.0
    return a - b + c


@torch.jit.script
def euler_xyz(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Roll, pitch, yaw ``[N]`` each, in ``[0, 2 pi)``, of xyzw quaternions ``q [N, 4]``."""
    qx, qy, qz, qw = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = torch.atan2(2.0 * (qw * qx + qy * qz), qw * qw - qx * qx - qy * qy + qz * qz)
    sinp = 2.0 * (qw * qy - qz * qx)
    pitch = torch.where(
        torch.abs(sinp) >= 1.0,
        torch.sign(sinp) * (torch.pi / 2.0),
        torch.asin(sinp.clamp(-1.0, 1.0)),
    )
    yaw = torch.atan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)
    two_pi = 2.0 * torch.pi
    return roll % two_pi, pitch % two_pi, yaw % two_pi


@torch.jit.script
def normalize_angle(x: torch.Tensor) -> torch.Tensor:
    """Wrap angles to ``(-pi, pi]``."""
    return torch.atan2(torch.sin(x), torch.cos(x))


@torch.jit.script
def unscale(x: torch.Tensor, lower: torch.Tensor, upper: torch.Tensor) -> torch.Tensor:
    """Map ``x`` from ``[lower, upper]`` to ``[-1, 1]`` (IsaacGym's ``unscale``)."""
    return (2.0 * x - upper - lower) / (upper - lower)


@torch.jit.script
def quat_axis_angle_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Rotation angle ``[N]`` (radians, in ``[0, pi]``) between xyzw quaternions ``a, b [N, 4]``."""
    diff = quat_mul(a, quat_conjugate(b))
    return 2.0 * torch.asin(torch.clamp(torch.norm(diff[:, 0:3], p=2.0, dim=-1), max=1.0))


def quat_rotate_many(q: np.ndarray, v: np.ndarray, inverse: bool = False) -> np.ndarray:
    """:func:`quat_rotate` (or :func:`quat_rotate_inverse`) of ``K`` sets of vectors at once.

    Rotates each ``v[k]`` of ``v [K, N, 3]`` by the xyzw quaternions ``q [N, 4]`` (float32
    numpy arrays) with those functions' operations, so each ``out[k]`` is their result bit for
    bit: the exactly rounded ones in numpy (a fraction of a torch call's cost at small sizes),
    the cross product and the sum in torch, whose rounding is their own.

    Returns:
        ``out [K, N, 3]``, C-contiguous.
    """
    q_w = q[:, 3:4]
    q_vec = q[:, 0:3]
    q_vec_t = torch.from_numpy(q)[:, 0:3]
    v_t = torch.from_numpy(v)
    a = v * (2.0 * (q_w * q_w) - 1.0)  # torch's q_w**2 is q_w * q_w
    b = torch.cross(q_vec_t.unsqueeze(0).expand_as(v_t), v_t, dim=-1).numpy() * q_w * 2.0
    s = torch.from_numpy(q_vec * v).sum(-1, keepdim=True).numpy()
    c = q_vec * s * 2.0
    return (a - b if inverse else a + b) + c
