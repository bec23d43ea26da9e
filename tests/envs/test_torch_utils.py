"""Quaternion helpers against MuJoCo's own functions."""

import mujoco
import numpy as np
import torch

from roska.envs import torch_utils as tu


def _random_quats(n, seed=0):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_quat_rotate_matches_mujoco():
    q_wxyz = _random_quats(5)
    v = np.random.default_rng(1).normal(size=(5, 3))
    q = tu.wxyz_to_xyzw(torch.tensor(q_wxyz))
    got = tu.quat_rotate(q, torch.tensor(v)).numpy()
    got_inv = tu.quat_rotate_inverse(q, torch.tensor(v)).numpy()
    for i in range(5):
        res = np.zeros(3)
        mujoco.mju_rotVecQuat(res, v[i], q_wxyz[i])
        np.testing.assert_allclose(got[i], res, atol=1e-12)
        neg = np.zeros(4)
        mujoco.mju_negQuat(neg, q_wxyz[i])
        mujoco.mju_rotVecQuat(res, v[i], neg)
        np.testing.assert_allclose(got_inv[i], res, atol=1e-12)


def test_quat_mul_matches_mujoco():
    a, b = _random_quats(4, 2), _random_quats(4, 3)
    got = tu.xyzw_to_wxyz(tu.quat_mul(tu.wxyz_to_xyzw(torch.tensor(a)), tu.wxyz_to_xyzw(torch.tensor(b))))
    for i in range(4):
        res = np.zeros(4)
        mujoco.mju_mulQuat(res, a[i], b[i])
        np.testing.assert_allclose(got[i].numpy(), res, atol=1e-12)


def test_axis_angle_distance():
    # rotation of 0.3 rad about z
    half = 0.15
    q = torch.tensor([[0.0, 0.0, np.sin(half), np.cos(half)]])
    ident = torch.tensor([[0.0, 0.0, 0.0, 1.0]])
    assert abs(tu.quat_axis_angle_distance(q, ident).item() - 0.3) < 1e-6


def test_euler_yaw():
    half = 0.4
    q = torch.tensor([[0.0, 0.0, np.sin(half), np.cos(half)]], dtype=torch.float64)
    roll, pitch, yaw = tu.euler_xyz(q)
    assert abs(yaw.item() - 0.8) < 1e-9 and abs(roll.item()) < 1e-9
