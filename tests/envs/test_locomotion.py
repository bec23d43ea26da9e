"""Ant and Humanoid: determinism, shapes, resets, task score and human reward by hand."""

import re

import gymnasium
import numpy as np
import pytest
import torch
from env_checks import assert_state_matches_spec

import roska.envs  # noqa: F401  (registers the Gymnasium ids)
from roska.envs import make_task
from roska.envs.locomotion import AntTask

TASKS = ["ant", "humanoid"]


@pytest.fixture(scope="module", params=TASKS)
def task(request):
    return make_task(request.param, num_envs=4, seed=0)


def _rollout(name, seed, steps=30, action_seed=0):
    t = make_task(name, num_envs=3, seed=seed)
    g = torch.Generator().manual_seed(action_seed)
    qs = []
    for _ in range(steps):
        out = t.step(torch.rand(3, t.action_dim, generator=g) * 2 - 1)
        done = out.terminated | out.truncated
        if done.any():
            t.reset(done)
        qs.append(np.array(t._qpos))
    return np.stack(qs), out.observation.clone()


@pytest.mark.parametrize("name", TASKS)
def test_determinism_under_seed(name):
    q1, o1 = _rollout(name, seed=7)
    q2, o2 = _rollout(name, seed=7)
    q3, _ = _rollout(name, seed=8)
    np.testing.assert_array_equal(q1, q2)
    assert torch.equal(o1, o2)
    assert not np.array_equal(q1, q3), "a different seed must give different reset noise"


def test_copies_get_different_reset_noise():
    t = make_task("ant", num_envs=4, seed=0)
    q = np.array(t._qpos)
    assert not np.allclose(q[0], q[1])


def test_shapes_and_dtypes(task):
    n = task.num_envs
    obs = task.reset()
    assert obs.shape == (n, task.observation_dim) and obs.dtype == torch.float32
    out = task.step(torch.zeros(n, task.action_dim))
    assert out.observation.shape == (n, task.observation_dim)
    assert out.observation.dtype == torch.float32
    for x in (out.task_score, out.human_reward):
        assert x.shape == (n,) and x.dtype == torch.float32
    assert out.terminated.dtype == torch.bool and out.truncated.shape == (n,)
    for name, term in out.human_terms.items():
        assert term.shape == (n,), name
    state = task.reward_state
    assert set(state) == set(task.reward_state_spec)
    assert_state_matches_spec(task)


def test_table4_dims():
    assert (make_task("ant", num_envs=1).observation_dim, make_task("ant", num_envs=1).action_dim) == (60, 8)
    h = make_task("humanoid", num_envs=1)
    assert (h.observation_dim, h.action_dim) == (92, 17)


def test_source_text_names_real_attributes_with_their_shapes(task):
    text = task.source_text()
    declared = re.findall(r"self\.(\w+)\s+#\s+(\[[^\]]*\]|float)", text)
    assert len(declared) >= 10
    n = task.num_envs
    for name, shape in declared:
        assert name in task.reward_state_spec, f"source text names unknown attribute {name}"
        spec = task.reward_state_spec[name]
        if shape == "float":
            assert spec.kind == "float", name
            continue
        dims = [d.strip() for d in shape.strip("[]").split(",")]
        expected = [str(x) for x in spec.full_shape(n)]
        got = [str(n) if d == "N" else d for d in dims]
        assert got == expected, f"{name}: text says {shape}, state has {expected}"
    # every attribute used with self. anywhere in the text is a declared one
    used = set(re.findall(r"self\.(\w+)", text))
    assert used <= set(task.reward_state_spec), used - set(task.reward_state_spec)
    assert "(x, y, z, w)" in text


def test_root_state_layout_matches_mujoco():
    t = make_task("ant", num_envs=2, seed=0)
    for _ in range(5):
        t.step(torch.rand(2, 8) * 2 - 1)
    q = torch.from_numpy(np.array(t._qpos)).float()
    r = t.root_states
    assert torch.allclose(r[:, 0:3], q[:, 0:3])
    # xyzw in roska, wxyz in MuJoCo
    assert torch.allclose(r[:, 3:7], torch.cat([q[:, 4:7], q[:, 3:4]], -1))
    assert torch.allclose(r[:, 7:10], torch.from_numpy(np.array(t._qvel[:, 0:3])).float())


def test_task_score_is_progress_towards_target_per_second():
    t = make_task("ant", num_envs=2, seed=0)
    t.reset()
    assert torch.all(t.potentials == t.prev_potentials)
    x0 = np.array(t._qpos[:, 0])
    # copy 0 moves 0.1 m towards the target (+x), copy 1 0.2 m away from it
    t._qpos[0, 0] = x0[0] + 0.1
    t._qpos[1, 0] = x0[1] - 0.2
    t._compute(None)
    score = t._task_score()
    dt = 0.05  # ant.xml timestep 0.01 x frame_skip 5
    assert t.dt == pytest.approx(dt)
    assert score[0].item() == pytest.approx(0.1 / dt, rel=1e-4)
    assert score[1].item() == pytest.approx(-0.2 / dt, rel=1e-4)


def _ant_state():
    d = 8
    lower = torch.full((d,), -0.5)
    upper = torch.full((d,), 0.5)
    dof_pos = torch.zeros(2, d)
    dof_pos[1, 3] = 0.5  # copy 1: joint 3 at its upper limit (scaled 1.0 > 0.99)
    return {
        "heading_proj": torch.tensor([0.9, 0.4]),
        "up_proj": torch.tensor([0.95, 0.5]),
        "potentials": torch.tensor([-100.0, -50.0], dtype=torch.float64),
        "prev_potentials": torch.tensor([-100.5, -49.0], dtype=torch.float64),
        "actions": torch.stack([torch.full((d,), 0.5), torch.zeros(d)]),
        "dof_vel": torch.ones(2, d),
        "dof_pos": dof_pos,
        "dof_limits_lower": lower,
        "dof_limits_upper": upper,
        "torso_position": torch.tensor([[0.0, 0.0, 0.5], [0.0, 0.0, 0.2]]),
    }


def test_ant_human_reward_by_hand():
    t = make_task("ant", num_envs=2)
    total, terms = t.human_reward(_ant_state())
    # copy 0, IsaacGymEnvs' compute_ant_reward by hand:
    #   progress 0.5, alive 0.5, up 0.1 (0.95 > 0.93), heading 0.5 (0.9 > 0.8),
    #   actions -0.005 * 8 * 0.25 = -0.01, electricity -0.05 * 8 * |0.5 * 1 * 0.2| = -0.04
    #   total 1.55
    # copy 1: progress -1.0, heading 0.5 * 0.4 / 0.8 = 0.25, up 0, joint at limit -0.1,
    #   torso 0.2 < 0.31 fell: total = death cost -2.0
    expect0 = {
        "progress_reward": 0.5, "alive_reward": 0.5, "up_reward": 0.1, "heading_reward": 0.5,
        "actions_cost": -0.01, "electricity_cost": -0.04, "dof_at_limit_cost": 0.0,
    }
    expect1 = {
        "progress_reward": -1.0, "alive_reward": 0.5, "up_reward": 0.0, "heading_reward": 0.25,
        "actions_cost": 0.0, "electricity_cost": 0.0, "dof_at_limit_cost": -0.1,
    }
    for k in expect0:
        assert terms[k][0].item() == pytest.approx(expect0[k], abs=1e-6), k
        assert terms[k][1].item() == pytest.approx(expect1[k], abs=1e-6), k
    assert total[0].item() == pytest.approx(1.55, abs=1e-6)
    assert total[1].item() == pytest.approx(-2.0)


def test_humanoid_human_reward_by_hand():
    t = make_task("humanoid", num_envs=1)
    d = 17
    efforts = torch.ones(d) * 10.0
    efforts[0] = 40.0  # motor 0 is the strongest: ratio 1, others 0.25
    dof_pos = torch.zeros(1, d)
    dof_pos[0, 0] = 0.495  # scaled 0.99 > 0.98 on the strongest motor
    state = {
        "heading_proj": torch.tensor([1.0]),
        "up_proj": torch.tensor([1.0]),
        "potentials": torch.tensor([-10.0], dtype=torch.float64),
        "prev_potentials": torch.tensor([-10.25], dtype=torch.float64),
        "actions": torch.full((1, d), 0.1),
        "dof_vel": torch.full((1, d), 2.0),
        "dof_pos": dof_pos,
        "dof_limits_lower": torch.full((d,), -0.5),
        "dof_limits_upper": torch.full((d,), 0.5),
        "motor_efforts": efforts,
        "torso_position": torch.tensor([[0.0, 0.0, 1.3]]),
    }
    total, terms = t.human_reward(state)
    # progress 0.25, alive 2.0, up 0.1, heading 0.5
    # actions: -0.01 * 17 * 0.01 = -0.0017
    # electricity: -0.05 * sum(|0.1 * 2 * 0.1| * ratio) = -0.05 * 0.02 * (1 + 16 * 0.25) = -0.005
    # joint limit: -(0.25 * (0.99 - 0.98) / 0.02) * 1 = -0.125
    expect = {
        "progress_reward": 0.25, "alive_reward": 2.0, "up_reward": 0.1, "heading_reward": 0.5,
        "actions_cost": -0.0017, "electricity_cost": -0.005, "dof_at_limit_cost": -0.125,
    }
    for k, v in expect.items():
        assert terms[k][0].item() == pytest.approx(v, abs=1e-5), k
    assert total[0].item() == pytest.approx(sum(expect.values()), abs=1e-5)


def test_human_reward_finite_on_live_state(task):
    task.reset()
    out = task.step(torch.rand(task.num_envs, task.action_dim) * 2 - 1)
    assert torch.isfinite(out.human_reward).all()


def test_termination_and_truncation():
    t = AntTask(num_envs=2, seed=0, max_episode_steps=3)
    t._qpos[1, 2] = 0.1  # copy 1's torso below the termination height (0.31)
    t._compute(None)
    assert t._terminated().tolist() == [False, True]
    t.step(torch.zeros(2, 8))
    t.reset(torch.tensor([False, True]))
    assert t.progress_buf.tolist() == [1, 0]
    out = t.step(torch.zeros(2, 8))
    out = t.step(torch.zeros(2, 8))
    assert out.truncated.tolist() == [True, False]
    assert not out.terminated[0]


def test_unstable_copy_is_reset_and_flagged():
    t = make_task("ant", num_envs=2, seed=0)
    t._qvel[0, :] = np.nan
    out = t.step(torch.zeros(2, 8))
    assert out.unstable.tolist() == [True, False]
    assert out.terminated[0]
    assert torch.isfinite(out.observation).all() and torch.isfinite(out.human_reward).all()


def test_bad_actions_shape():
    t = make_task("ant", num_envs=2)
    with pytest.raises(ValueError, match="actions must have shape"):
        t.step(torch.zeros(3, 8))


def test_gymnasium_make_vec_autoresets():
    env = gymnasium.make_vec("roska/Ant-v0", num_envs=3, max_episode_steps=1000)
    assert env.num_envs == 3 and env.single_observation_space.shape == (60,)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 60) and obs.dtype == np.float32
    task = env.unwrapped.task
    task.progress_buf[1] = 999  # copy 1 reaches the time limit at the next step
    obs, rew, term, trunc, info = env.step(np.zeros((3, 8), np.float32))
    assert trunc.tolist() == [False, True, False] and not term.any()
    assert info["_final_obs"].tolist() == [False, True, False]
    assert task.progress_buf.tolist() == [1, 0, 1]  # copy 1 was reset in the same step
    np.testing.assert_array_equal(obs[1], task.obs_buf[1].numpy())
    assert not np.array_equal(info["final_obs"][1], obs[1])
    assert rew.shape == (3,) and "task_score" in info
    env.close()


def test_gymnasium_make_vec_same_seed_same_obs():
    a = gymnasium.make_vec("roska/Humanoid-v0", num_envs=2)
    b = gymnasium.make_vec("roska/Humanoid-v0", num_envs=2)
    np.testing.assert_array_equal(a.reset(seed=3)[0], b.reset(seed=3)[0])


def test_single_env_renders():
    env = gymnasium.make("roska/Ant-v0", render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert obs.shape == (60,) and isinstance(r, float)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 1.0
    env.close()
