"""FrankaCabinet: determinism, shapes, the per-episode score, control, human reward by hand."""

import math
import re

import gymnasium
import mujoco
import numpy as np
import pytest
import torch
from env_checks import assert_state_matches_spec

import roska.envs  # noqa: F401  (registers the Gymnasium ids)
from roska.config import PPOConfig
from roska.envs import make_task
from roska.envs.franka import FRANKA_DEFAULT_DOF_POS
from roska.envs.hands import roska_asset
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import PPOTrainer


@pytest.fixture(scope="module")
def task():
    return make_task("franka_cabinet", num_envs=3, seed=0)


def _rollout(seed, steps=20, n=3):
    t = make_task("franka_cabinet", num_envs=n, seed=seed)
    g = torch.Generator().manual_seed(0)
    qs = []
    for _ in range(steps):
        out = t.step(torch.rand(n, 9, generator=g) * 2 - 1)
        done = out.terminated | out.truncated
        if done.any():
            t.reset(done)
        qs.append(np.array(t._qpos))
    return np.stack(qs), out.observation.clone()


def test_determinism_under_seed():
    q1, o1 = _rollout(seed=3)
    q2, o2 = _rollout(seed=3)
    q3, _ = _rollout(seed=4)
    np.testing.assert_array_equal(q1, q2)
    assert torch.equal(o1, o2)
    assert not np.array_equal(q1[0], q3[0]), "a different seed must give different start noise"


def test_table4_dims(task):
    assert (task.observation_dim, task.action_dim) == (23, 9)


def test_shapes_and_dtypes(task):
    n = task.num_envs
    obs = task.reset()
    assert obs.shape == (n, 23) and obs.dtype == torch.float32
    out = task.step(torch.zeros(n, 9))
    for x in (out.task_score, out.human_reward):
        assert x.shape == (n,) and x.dtype == torch.float32
    assert out.terminated.dtype == torch.bool
    state = task.reward_state
    assert set(state) == set(task.reward_state_spec)
    required = {"franka_grasp_pos", "franka_grasp_rot", "drawer_grasp_pos", "drawer_grasp_rot",
                "franka_lfinger_pos", "franka_rfinger_pos", "cabinet_dof_pos", "cabinet_dof_vel",
                "dof_pos", "dof_vel", "actions"}  # fmt: skip
    assert required <= set(state)
    assert_state_matches_spec(task)
    for name, term in out.human_terms.items():
        assert term.shape == (n,), name


def test_source_text_names_real_attributes_with_their_shapes(task):
    text = task.source_text()
    declared = re.findall(r"self\.(\w+)\s+#\s+(\[[^\]]*\]|float)", text)
    assert len(declared) >= 15
    n = task.num_envs
    for name, shape in declared:
        assert name in task.reward_state_spec, f"source text names unknown attribute {name}"
        spec = task.reward_state_spec[name]
        if shape == "float":
            assert spec.kind == "float", name
            continue
        dims = [d.strip() for d in shape.strip("[]").split(",")]
        got = [str(n) if d == "N" else d for d in dims]
        assert got == [str(x) for x in spec.full_shape(n)], f"{name}: text says {shape}"
    used = set(re.findall(r"self\.(\w+)", text)) - {"obs_buf"}
    assert used <= set(task.reward_state_spec), used - set(task.reward_state_spec)
    assert set(dict(declared)) == set(task.reward_state_spec)
    assert "(x, y, z, w)" in text


def _set_drawer(t, openings):
    t.reset()
    top = int(t._cab_qadr[3])
    for i, x in enumerate(openings):
        t._qpos[i, top] = x
    t.batch.forward()
    t._compute(None)


def test_success_is_drawer_open_beyond_039():
    # the per-step indicator; the task score holds it per episode (tests below)
    t = make_task("franka_cabinet", num_envs=3, seed=0)
    _set_drawer(t, [0.40, 0.30, 0.0])
    assert t._task_score().tolist() == [1.0, 0.0, 0.0]
    assert t._terminated().tolist() == [True, False, False]
    assert t.cabinet_dof_pos[:, 3].tolist() == pytest.approx([0.40, 0.30, 0.0])
    # the handle moves with the drawer along +x
    assert (t.drawer_grasp_pos[0, 0] - t.drawer_grasp_pos[2, 0]).item() == pytest.approx(0.40, abs=1e-5)
    assert t.obs_buf[:, 21].tolist() == pytest.approx([0.40, 0.30, 0.0])


def test_start_pose_and_relative_control():
    t = make_task("franka_cabinet", num_envs=2, seed=0, start_dof_noise=0.0)
    assert torch.allclose(t.dof_pos, torch.tensor(FRANKA_DEFAULT_DOF_POS).expand(2, 9), atol=1e-6)
    # the gripper starts in front of the handle, pointing at the cabinet, fingers one above the other
    to_handle = t.drawer_grasp_pos - t.franka_grasp_pos
    assert 0.3 < to_handle.norm(dim=-1)[0] < 0.5
    before = t._targets.clone()
    a = torch.zeros(2, 9)
    a[0, 0] = 1.0
    a[0, 7] = -1.0
    t.step(a)
    step = t._targets - before
    assert step[0, 0].item() == pytest.approx(t.dt * 7.5)  # arm: dt * action_scale
    assert step[0, 7].item() == pytest.approx(-0.1 * t.dt * 7.5)  # fingers: speed scale 0.1
    assert step[1].abs().max() == 0.0
    for _ in range(30):
        t.step(torch.zeros(2, 9))
    assert (t.dof_pos[1] - torch.tensor(FRANKA_DEFAULT_DOF_POS)).abs().max() < 0.02, "zero actions hold"
    assert t.cabinet_dof_pos.abs().max() < 1e-3


def _franka_state():
    # copy 0: grasp 1 cm in front of the handle, gripper aligned (forward -> -x, up -> +z), the
    # left finger 1 cm above and the right one 1.5 cm below the handle, drawer open 0.25 m,
    # actions 0.2; copy 1: a finger 5 cm behind the handle ("bad style"), gripper unrotated
    handle = torch.tensor([[0.5, 0.0, 0.7], [0.5, 0.0, 0.7]])
    return {
        "franka_grasp_pos": handle + torch.tensor([[0.01, 0.0, 0.0], [0.3, 0.4, 0.0]]),
        "drawer_grasp_pos": handle,
        "franka_grasp_rot": torch.tensor([[0.5, -0.5, -0.5, 0.5], [0.0, 0.0, 0.0, 1.0]]),
        "drawer_grasp_rot": torch.tensor([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]]),
        "franka_lfinger_pos": torch.tensor([[0.52, 0.0, 0.71], [0.45, 0.0, 0.8]]),
        "franka_rfinger_pos": torch.tensor([[0.52, 0.0, 0.685], [0.8, 0.0, 0.8]]),
        "gripper_forward_axis": torch.tensor([[0.0, 0.0, 1.0]] * 2),
        "gripper_up_axis": torch.tensor([[0.0, 1.0, 0.0]] * 2),
        "drawer_inward_axis": torch.tensor([[-1.0, 0.0, 0.0]] * 2),
        "drawer_up_axis": torch.tensor([[0.0, 0.0, 1.0]] * 2),
        "cabinet_dof_pos": torch.tensor([[0.0, 0.0, 0.0, 0.25], [0.0, 0.0, 0.0, 0.0]]),
        "actions": torch.stack([torch.full((9,), 0.2), torch.zeros(9)]),
    }


def test_human_reward_by_hand():
    t = make_task("franka_cabinet", num_envs=2, seed=0)
    total, terms = t.human_reward(_franka_state())
    # by hand, copy 0: d = 0.01 <= 0.02 -> dist = 2 * (1 / 1.0001)^2 = 1.9996 -> x 2.0 = 3.9992;
    # q = (0.5, -0.5, -0.5, 0.5) turns z to -x and y to +z: dot1 = dot2 = 1 -> rot = 1 -> x 0.5;
    # left finger above, right below -> around = 0.5 -> x 0.25 = 0.125;
    # finger_dist = (0.04 - 0.01) + (0.04 - 0.015) = 0.055 -> x 5 = 0.275;
    # open = 7.5 * (0.25 * 0.5 + 0.25) = 2.8125; action_penalty = -0.01 * 9 * 0.04 = -0.0036;
    # bonus = 0.5 (open > 0.01) + 0.5 (open > 0.2, + around) = 1.0.
    # total = 3.9992 + 0.5 + 0.125 + 0.275 + 2.8125 - 0.0036 + 1.0 = 8.7081
    # copy 1: d = 0.5 -> dist = 2 * (1 / 1.25)^2 = 1.28; rot 0 (dot1 = dot2 = 0); both fingers
    # above the handle -> 0; drawer closed -> 0; but the left finger is 5 cm behind the
    # handle (x 0.45 < 0.5 - 0.04) -> total = -1.
    expected = {
        "dist_reward": [3.9992, 1.28],
        "rot_reward": [0.5, 0.0],
        "around_handle_reward": [0.125, 0.0],
        "finger_dist_reward": [0.275, 0.0],
        "open_reward": [2.8125, 0.0],
        "action_penalty": [-0.0036, 0.0],
        "open_bonus": [1.0, 0.0],
    }
    for k, v in expected.items():
        assert terms[k].tolist() == pytest.approx(v, abs=2e-4), k
    assert total.tolist() == pytest.approx([8.7081, -1.0], abs=3e-4)
    assert torch.isfinite(t.human_reward()[0]).all()


def test_grasp_frame_axes_match_the_gripper():
    t = make_task("franka_cabinet", num_envs=1, seed=0, start_dof_noise=0.0)
    d = t.get_data(0)
    from roska.envs.torch_utils import quat_rotate

    up = quat_rotate(t.franka_grasp_rot, t.gripper_up_axis)[0].numpy()
    lf, rf = d.xpos[t._lfinger], d.xpos[t._rfinger]
    # the up axis points from the right finger to the left one
    assert np.dot(up, (lf - rf) / np.linalg.norm(lf - rf)) > 0.99
    fwd = quat_rotate(t.franka_grasp_rot, t.gripper_forward_axis)[0].numpy()
    assert fwd[0] < -0.99, "the gripper starts pointing at the cabinet (-x)"


def test_cabinet_asset_loads_on_its_own():
    m = mujoco.MjModel.from_xml_path(roska_asset("cabinet.xml"))
    names = [m.joint(j).name for j in range(m.njnt)]
    assert names == ["door_left_joint", "door_right_joint", "drawer_bottom_joint", "drawer_top_joint"]
    assert tuple(m.jnt_range[3]) == (0.0, 0.4)


def test_ppo_smoke():
    task = make_task("franka_cabinet", num_envs=8, seed=0)
    cfg = PPOConfig(horizon=8, minibatch_size=64, ppo_epochs=1, actor_hidden=[32], critic_hidden=[32])
    recs = PPOTrainer(task, builtin_reward("human", task), cfg, seed=0).learn(2)
    assert len(recs) == 2 and all(math.isfinite(r.reward) for r in recs)
    assert set(recs[-1].terms) >= {"dist_reward", "rot_reward", "open_reward"}


def test_gymnasium_make_vec_and_render():
    env = gymnasium.make_vec("roska/FrankaCabinet-v0", num_envs=2)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (2, 23)
    obs, rew, term, trunc, info = env.step(np.zeros((2, 9), np.float32))
    assert np.isfinite(rew).all() and info["task_score"].shape == (2,)
    env.close()
    env = gymnasium.make("roska/FrankaCabinet-v0", render_mode="rgb_array", width=96, height=72)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (72, 96, 3) and frame.std() > 5
    env.close()


# -- the task score: success of the last finished episode, held between episode ends ----------
def _open_drawer(t, copy):
    """Pull copy ``copy``'s top drawer fully open (at rest): the next step ends its episode."""
    t._qpos[copy, int(t._cab_qadr[3])] = 0.4
    t._qvel[copy, int(t._cab_dadr[3])] = 0.0


def _scripted_episodes(opens, steps, n=3, max_episode_steps=5, open_after=2, seed=0):
    """Zero actions; copy ``i`` opens the drawer in its episode ``e`` when ``opens(i, e)``.

    The drawer is opened once the episode has run ``open_after`` steps, so a successful episode
    ends on its step ``open_after + 1``, a failed one on its step ``max_episode_steps`` (time
    limit). Finished copies are reset after each step, as the adapters do.

    Returns:
        ``(task_score [steps, N], per-step indicator [steps, N], episodes ended [N])``.
    """
    t = make_task("franka_cabinet", num_envs=n, seed=seed, max_episode_steps=max_episode_steps)
    episode = [0] * n
    scores, indicators = [], []
    for _ in range(steps):
        for i in range(n):
            if int(t.progress_buf[i]) == open_after and opens(i, episode[i]):
                _open_drawer(t, i)
        out = t.step(torch.zeros(n, 9))
        scores.append(out.task_score.clone())
        indicators.append(t._task_score())
        done = out.terminated | out.truncated
        assert torch.equal(out.task_score, t.last_episode_success)
        for i in np.flatnonzero(done.numpy()):
            episode[i] += 1
        if done.any():
            t.reset(done)
            assert torch.equal(t.last_episode_success, out.task_score), "a reset keeps the score"
    return torch.stack(scores), torch.stack(indicators), episode


def test_task_score_holds_the_last_episodes_success():
    # copy 0 opens the drawer in every episode, copy 1 never, copy 2 in episodes 0 and 2 only
    pattern = {0: lambda e: True, 1: lambda e: False, 2: lambda e: e in (0, 2)}
    scores, _, episodes = _scripted_episodes(lambda i, e: pattern[i](e), steps=11)
    # by hand (steps counted from 1): a success ends its episode on the episode's step 3, a
    # failure on its step 5. Copy 0: episodes end on steps 3, 6, 9 -> 0 0 then 1 from step 3.
    # Copy 1: every episode ends on the time limit -> 0 throughout. Copy 2: episode 0 succeeds
    # on step 3 (held 1 on steps 3-7), episode 1 fails on step 8 (0 on steps 8-10), episode 2
    # succeeds on step 11 (1).
    assert scores[:, 0].tolist() == [0, 0] + [1] * 9
    assert scores[:, 1].tolist() == [0] * 11
    assert scores[:, 2].tolist() == [0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 1]
    assert episodes == [3, 2, 3]
    # the epoch means: 9/11, 0, 6/11
    assert scores.mean(0).tolist() == pytest.approx([9 / 11, 0.0, 6 / 11])


def test_task_score_of_a_policy_that_always_opens_reads_one():
    scores, indicator, episodes = _scripted_episodes(lambda i, e: i == 0, steps=60, n=2)
    assert episodes == [20, 12]
    # copy 0 opens the drawer in each of its 20 episodes: 0 only before the first one ends
    assert scores[:, 0].mean().item() == pytest.approx(58 / 60) and scores[:, 0].mean() >= 0.9
    assert scores[20:, 0].min().item() == 1.0, "an epoch after the first episodes reads 1"
    assert scores[:, 1].max().item() == 0.0, "never opened: 0"
    # the per-step indicator (the old score) is 1 on one step per successful episode only
    assert indicator[:, 0].mean().item() == pytest.approx(20 / 60)


def test_task_score_counts_an_unstable_episode_as_a_failure():
    t = make_task("franka_cabinet", num_envs=2, seed=0, max_episode_steps=50)
    _open_drawer(t, 0)
    _open_drawer(t, 1)
    out = t.step(torch.zeros(2, 9))
    assert out.terminated.tolist() == [True, True] and out.task_score.tolist() == [1.0, 1.0]
    t.reset(out.terminated)
    out = t.step(torch.zeros(2, 9))
    assert out.task_score.tolist() == [1.0, 1.0], "held while the next episodes run"
    # copy 0 diverges with its drawer open: its episode ends, and counts as a failure
    _open_drawer(t, 0)
    t._qpos[0, int(t._qadr[0])] = np.nan
    out = t.step(torch.zeros(2, 9))
    assert out.unstable.tolist() == [True, False] and out.terminated.tolist() == [True, False]
    assert out.task_score.tolist() == [0.0, 1.0]
    t.reset(out.terminated)
    assert t.last_episode_success.tolist() == [0.0, 1.0]
    t.reset()
    assert t.last_episode_success.tolist() == [0.0, 0.0], "a reset of all copies starts afresh"


def test_task_score_is_deterministic_under_seed():
    a = _scripted_episodes(lambda i, e: (i + e) % 2 == 0, steps=16, seed=7)
    b = _scripted_episodes(lambda i, e: (i + e) % 2 == 0, steps=16, seed=7)
    assert torch.equal(a[0], b[0]) and a[2] == b[2]


def test_task_score_is_held_through_gymnasium_autoreset():
    env = gymnasium.make_vec("roska/FrankaCabinet-v0", num_envs=2, max_episode_steps=4)
    env.reset(seed=0)
    task = env.unwrapped.task
    _open_drawer(task, 0)
    _, _, term, trunc, info = env.step(np.zeros((2, 9), np.float32))
    assert term.tolist() == [True, False] and info["task_score"].tolist() == [1.0, 0.0]
    # copy 0 was auto-reset in that step; its score is held through its next episode
    seen = []
    for _ in range(3):
        _, _, term, trunc, info = env.step(np.zeros((2, 9), np.float32))
        seen.append(info["task_score"].tolist())
    assert seen == [[1.0, 0.0]] * 3
    assert trunc.tolist() == [False, True]  # copy 1's first episode hit the time limit: a failure
    env.close()
