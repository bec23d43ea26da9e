"""In-hand reorientation: determinism, shapes, goals, successes and their score, human reward."""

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
from roska.envs import GYM_IDS, make_task
from roska.envs.hands import (
    AllegroHandTask,
    ShadowHandUpsideDownTask,
    cube_symmetries,
    randomize_rotation,
    roska_asset,
)
from roska.envs.torch_utils import quat_axis_angle_distance, quat_mul
from roska.reward.builtin import builtin_reward
from roska.rl.trainer import PPOTrainer

HANDS = ["shadow_hand", "allegro_hand", "shadow_hand_upside_down"]


@pytest.fixture(scope="module", params=HANDS)
def task(request):
    return make_task(request.param, num_envs=3, seed=0)


def _rollout(name, seed, steps=20, n=3):
    t = make_task(name, num_envs=n, seed=seed)
    g = torch.Generator().manual_seed(0)
    qs, goals = [], []
    for _ in range(steps):
        out = t.step(torch.rand(n, t.action_dim, generator=g) * 2 - 1)
        done = out.terminated | out.truncated
        if done.any():
            t.reset(done)
        qs.append(np.array(t._qpos))
        goals.append(t.goal_rot.clone())
    return np.stack(qs), torch.stack(goals), out.observation.clone()


@pytest.mark.parametrize("name", HANDS)
def test_determinism_under_seed(name):
    q1, g1, o1 = _rollout(name, seed=5)
    q2, g2, o2 = _rollout(name, seed=5)
    q3, g3, _ = _rollout(name, seed=6)
    np.testing.assert_array_equal(q1, q2)
    assert torch.equal(g1, g2) and torch.equal(o1, o2)
    assert not torch.equal(g1, g3), "a different seed must draw different goals"


def test_table4_dims():
    dims = {n: (make_task(n, num_envs=1).observation_dim, make_task(n, num_envs=1).action_dim) for n in HANDS}
    assert dims == {
        "shadow_hand": (211, 20),
        "shadow_hand_upside_down": (211, 20),
        "allegro_hand": (88, 16),
    }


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
    assert set(out.human_terms) == {"dist_rew", "rot_rew", "action_penalty", "reach_goal_bonus", "fall_penalty"}
    for name, term in out.human_terms.items():
        assert term.shape == (n,), name
    state = task.reward_state
    assert set(state) == set(task.reward_state_spec)
    required = {"object_pos", "object_rot", "object_linvel", "object_angvel", "goal_pos", "goal_rot",
                "fingertip_pos", "dof_pos", "dof_vel", "actions"}  # fmt: skip
    assert required <= set(state)
    assert_state_matches_spec(task)
    assert state["fingertip_pos"].shape == (n, len(task.fingertips), 3)
    assert torch.isfinite(out.observation).all()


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
    assert set(dict(declared)) == set(task.reward_state_spec), "every reward-input field is documented"
    assert "(x, y, z, w)" in text


def test_state_matches_mujoco(task):
    t = task
    t.reset()
    for _ in range(3):
        t.step(torch.rand(t.num_envs, t.action_dim) * 2 - 1)
    q = torch.from_numpy(np.array(t._qpos)).float()
    o = t._obj_qadr
    assert torch.allclose(t.object_pos, q[:, o : o + 3])
    assert torch.allclose(t.object_rot, torch.cat([q[:, o + 4 : o + 7], q[:, o + 3 : o + 4]], -1))
    assert torch.allclose(t.dof_pos, q[:, t._hand_qadr])
    # fingertip positions are the bodies' frames (one substep behind the joint state)
    data = t.get_data(0)
    for k, body in enumerate(t.fingertips):
        np.testing.assert_allclose(t.fingertip_pos[0, k].numpy(), data.xpos[t.model.body(body).id], atol=0.02)
    # the ghost goal cube shows the goal orientation (mocap quat is wxyz)
    mq = torch.from_numpy(np.array(t._mocap_quat[:, t._goal_mocap])).float()
    assert torch.allclose(t.goal_rot, torch.cat([mq[:, 1:4], mq[:, 0:1]], -1), atol=1e-6)


def _place_object(t, copy, rot_xyzw, pos=None):
    """Write the cube's orientation (and position) of one copy and refresh the state."""
    o = t._obj_qadr
    x, y, z, w = rot_xyzw
    t._qpos[copy, o + 3 : o + 7] = [w, x, y, z]
    if pos is not None:
        t._qpos[copy, o : o + 3] = pos
    t._qvel[copy, :] = 0.0
    t.batch.forward()


@pytest.mark.parametrize("name", HANDS)
def test_reaching_the_goal_counts_a_success_and_draws_a_new_goal(name):
    t = make_task(name, num_envs=3, seed=0)
    t.reset()
    goal = t.goal_rot.clone()
    # copy 0: exactly at the goal; copy 1: 0.05 rad off (inside the 0.1 tolerance);
    # copy 2: 0.3 rad off (outside)
    near = quat_mul(goal[1:2], torch.tensor([[math.sin(0.025), 0.0, 0.0, math.cos(0.025)]]))[0]
    far = quat_mul(goal[2:3], torch.tensor([[0.0, math.sin(0.15), 0.0, math.cos(0.15)]]))[0]
    for copy, rot in enumerate([goal[0], near, far]):
        _place_object(t, copy, rot.tolist())
    t._compute(None)  # the post-physics update of a step
    assert t.successes.tolist() == [1.0, 1.0, 0.0]
    assert t.reset_goal_buf.tolist() == [1, 1, 0]
    assert t._task_score().tolist() == [1.0, 1.0, 0.0]
    total, terms = t.human_reward()
    assert terms["reach_goal_bonus"].tolist() == [250.0, 250.0, 0.0]
    # the next step draws new goals for copies 0 and 1 (before its physics), keeps copy 2's
    out = t.step(torch.zeros(3, t.action_dim))
    assert quat_axis_angle_distance(t.goal_rot[0:2], goal[0:2]).min() > 1e-3
    assert torch.equal(t.goal_rot[2], goal[2])
    assert t.successes[:2].tolist() == [1.0, 1.0], "the count carries on with the new goal"
    assert out.task_score.tolist() == [0.0] * 3, "no episode has ended: the score is still 0"
    # a reset clears the counter
    t.reset(torch.tensor([True, False, False]))
    assert t.successes[0].item() == 0.0 and t.successes[1].item() == 1.0


def test_success_rule_of_table4():
    # ShadowHand/AllegroHand count rot_dist < tol, ShadowHand-U rot_dist <= tol
    assert AllegroHandTask.strict_success and not ShadowHandUpsideDownTask.strict_success


@pytest.mark.parametrize("name", HANDS)
def test_dropped_cube_terminates(name):
    t = make_task(name, num_envs=2, seed=0)
    t.reset()
    p = t.goal_pos[0].double().numpy() + np.array([0.0, 0.0, -0.3])
    _place_object(t, 0, t.object_rot[0].tolist(), pos=p)
    t._compute(None)
    assert t._terminated().tolist() == [True, False]


def _hand_state():
    # copy 0: the cube 5 cm from goal_pos and 0.05 rad from the goal orientation, actions 0.5;
    # copy 1: 0.3 m away (fallen) and 1 rad off, actions 0
    a = 0.025  # half of 0.05 rad about z
    b = 0.5  # half of 1 rad about x
    return {
        "object_pos": torch.tensor([[1.03, 0.91, 0.5], [1.0, 0.87, 0.2]]),
        "goal_pos": torch.tensor([[1.0, 0.87, 0.5], [1.0, 0.87, 0.5]]),
        "object_rot": torch.tensor([[0.0, 0.0, math.sin(a), math.cos(a)], [math.sin(b), 0.0, 0.0, math.cos(b)]]),
        "goal_rot": torch.tensor([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]]),
        "actions": torch.stack([torch.full((20,), 0.5), torch.zeros(20)]),
    }  # fmt: skip


def test_human_reward_by_hand():
    t = make_task("shadow_hand", num_envs=2, seed=0, fall_penalty=-50.0)
    total, terms = t.human_reward(_hand_state())
    # by hand, copy 0: goal_dist = |(0.03, 0.04, 0)| = 0.05 -> dist_rew = 0.05 * -10 = -0.5;
    # rot_dist = 0.05 -> rot_rew = 1 / (0.05 + 0.1) = 6.666667; sum(a^2) = 20 * 0.25 = 5 ->
    # action_penalty = 5 * -0.0002 = -0.001; 0.05 <= 0.1 -> bonus 250; not fallen -> 0.
    # total = -0.5 + 6.666667 - 0.001 + 250 = 256.165667
    # copy 1: goal_dist = 0.3 -> -3.0; rot_dist = 1 -> 1 / 1.1 = 0.909091; no actions; no
    # bonus; 0.3 >= 0.24 -> fall_penalty -50. total = -3 + 0.909091 - 50 = -52.090909
    expected = {
        "dist_rew": [-0.5, -3.0],
        "rot_rew": [6.666667, 0.909091],
        "action_penalty": [-0.001, 0.0],
        "reach_goal_bonus": [250.0, 0.0],
        "fall_penalty": [0.0, -50.0],
    }
    for k, v in expected.items():
        assert terms[k].tolist() == pytest.approx(v, abs=2e-4), k
    assert total.tolist() == pytest.approx([256.165667, -52.090909], abs=5e-4)
    assert torch.allclose(total, torch.stack(list(terms.values())).sum(0))
    assert torch.isfinite(t.human_reward()[0]).all()


def test_actions_map_to_joint_targets():
    t = make_task("shadow_hand", num_envs=2, seed=0)
    t.reset()
    lo, hi = t._act_lower, t._act_upper
    t.step(torch.stack([-torch.ones(20), torch.zeros(20)]))
    ctrl = torch.from_numpy(np.array(t._ctrl[:, t._act_of_dof]))
    assert torch.allclose(ctrl[0], lo) and torch.allclose(ctrl[1], (lo + hi) / 2)
    # relative control (IsaacGym's useRelativeControl): target += dof_speed_scale * dt * action
    r = make_task("allegro_hand", num_envs=1, seed=0, use_relative_control=True)
    before = r._prev_targets.clone()
    r.step(torch.full((1, 16), 0.01))
    expected = (before + 20.0 * r.dt * 0.01).clamp(r._act_lower, r._act_upper)
    assert torch.allclose(r._prev_targets, expected)


def test_upside_down_hand_holds_the_cube_with_zero_actions():
    t = make_task("shadow_hand_upside_down", num_envs=2, seed=0)
    palm = t.get_data(0).xpos[t.model.body("robot0:palm").id]
    assert t.object_pos[0, 2] < palm[2] - 0.02, "the cube hangs below the palm"
    for _ in range(100):  # 1.6 s
        out = t.step(torch.zeros(2, 20))
        assert not out.terminated.any()
    assert (t.object_pos - t.goal_pos).norm(dim=-1).max() < 0.03
    # the palm faces down: the palm frame's local y axis (the palm normal is -y) points up
    xmat = t.get_data(0).xmat[t.model.body("robot0:palm").id].reshape(3, 3)
    assert xmat[2, 1] > 0.99


def test_cube_symmetries():
    q = cube_symmetries()
    assert q.shape == (24, 4)
    # distinct rotations (q and -q are the same rotation)
    dots = np.abs(q @ q.T)
    assert np.allclose(np.diag(dots), 1.0) and (dots[~np.eye(24, dtype=bool)] < 0.999).all()
    # each maps the coordinate axes onto coordinate axes
    for x, y, z, w in q:
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, np.array([w, x, y, z]))
        assert np.allclose(np.sort(np.abs(m)), [0] * 6 + [1] * 3, atol=1e-9)


def test_randomize_rotation_is_unit():
    for u in [(0.3, -0.7), (1.0, 1.0), (-0.2, 0.0)]:
        assert np.linalg.norm(randomize_rotation(*u)) == pytest.approx(1.0)


def test_allegro_asset_loads_on_its_own():
    m = mujoco.MjModel.from_xml_path(roska_asset("allegro_hand.xml"))
    assert m.nu == 16 and m.njnt == 17  # 16 hinges + the cube's free joint
    rng = {m.joint(f"joint_{i}").name: tuple(m.jnt_range[m.joint(f"joint_{i}").id]) for i in (1, 12, 15)}
    assert rng == {"joint_1": (-0.196, 1.61), "joint_12": (0.263, 1.396), "joint_15": (-0.162, 1.719)}
    assert m.geom("palm").contype == 1 and m.body("goal").mocapid[0] >= 0


@pytest.mark.parametrize("name", HANDS)
def test_ppo_smoke(name):
    task = make_task(name, num_envs=8, seed=0)
    cfg = PPOConfig(horizon=8, minibatch_size=64, ppo_epochs=1, actor_hidden=[32], critic_hidden=[32])
    recs = PPOTrainer(task, builtin_reward("human", task), cfg, seed=0).learn(2)
    assert len(recs) == 2 and all(math.isfinite(r.reward) for r in recs)
    assert set(recs[-1].terms) >= {"dist_rew", "rot_rew", "reach_goal_bonus"}


@pytest.mark.parametrize("name", HANDS)
def test_gymnasium_make_vec_and_render(name):
    env = gymnasium.make_vec(GYM_IDS[name], num_envs=2)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (2, env.single_observation_space.shape[0])
    obs, rew, term, trunc, info = env.step(np.zeros((2, env.single_action_space.shape[0]), np.float32))
    assert rew.shape == (2,) and np.isfinite(rew).all() and "task_score" in info
    env.close()
    env = gymnasium.make(GYM_IDS[name], render_mode="rgb_array", width=96, height=72)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.shape == (72, 96, 3) and frame.std() > 5
    env.close()


# -- the task score: IsaacGym's consecutive_successes, a running average over finished episodes --
def _script_step(t, successes, drop=(), timeout=()):
    """One zero-action step after setting the success counts ``successes [N]``.

    The episodes of copies ``drop`` end with a fallen cube, those of ``timeout`` at the time
    limit. Build ``t`` with ``success_tolerance=0.0``, so that the step itself reaches no goal.
    """
    t.successes = torch.tensor(successes, dtype=torch.float32)
    for copy in drop:
        p = t.goal_pos[copy].double().numpy() + np.array([0.0, 0.0, -0.3])
        _place_object(t, copy, t.object_rot[copy].tolist(), pos=p)
    for copy in timeout:
        t.progress_buf[copy] = t.max_episode_steps - 1
    return t.step(torch.zeros(t.num_envs, t.action_dim))


@pytest.mark.parametrize("name", HANDS)
def test_task_score_is_the_running_average_of_finished_episodes(name):
    t = make_task(name, num_envs=3, seed=0, success_tolerance=0.0)
    scores = []
    # copies 0 and 1 end their episodes with 3 and 1 successes (a fall, the time limit):
    # 0.1 * (3 + 1) / 2 + 0.9 * 0 = 0.2, reported by every copy
    out = _script_step(t, [3.0, 1.0, 0.0], drop=[0], timeout=[1])
    assert out.terminated.tolist() == [True, False, False]
    assert out.truncated.tolist() == [False, True, False]
    assert out.task_score.tolist() == pytest.approx([0.2] * 3)
    scores.append(out.task_score)
    t.reset(out.terminated | out.truncated)  # as an adapter does: the average survives
    assert t.consecutive_successes == pytest.approx(0.2) and t.successes[:2].tolist() == [0.0, 0.0]
    # no episode ends: unchanged, though copy 2 has reached goals
    out = _script_step(t, [0.0, 0.0, 2.0])
    assert not (out.terminated | out.truncated).any()
    assert out.task_score.tolist() == pytest.approx([0.2] * 3)
    scores.append(out.task_score)
    # copy 2 ends with 4: 0.1 * 4 / 1 + 0.9 * 0.2 = 0.58
    out = _script_step(t, [0.0, 0.0, 4.0], timeout=[2])
    assert out.truncated.tolist() == [False, False, True]
    assert out.task_score.tolist() == pytest.approx([0.58] * 3)
    scores.append(out.task_score)
    t.reset(out.truncated)
    # the epoch mean is the running average's mean over the steps: (0.2 + 0.2 + 0.58) / 3
    assert torch.stack(scores).mean().item() == pytest.approx(0.98 / 3)
    t.reset()
    assert t.consecutive_successes == 0.0, "a reset of all copies starts afresh"


def test_task_score_averaging_factor_and_unstable_episodes():
    t = make_task("allegro_hand", num_envs=3, seed=0, success_tolerance=0.0, av_factor=0.5)
    # copy 0 diverges with 5 successes (its episode counts 0), copy 1 ends with 2, copy 2 runs:
    # 0.5 * (0 + 2) / 2 + 0.5 * 0 = 0.5
    t._qpos[0, int(t._hand_qadr[0])] = np.nan
    out = _script_step(t, [5.0, 2.0, 7.0], timeout=[1])
    assert out.unstable.tolist() == [True, False, False]
    assert out.task_score.tolist() == pytest.approx([0.5] * 3)
    t.reset(out.terminated | out.truncated)
    # then copy 2 falls with 7: 0.5 * 7 + 0.5 * 0.5 = 3.75
    out = _script_step(t, [0.0, 0.0, 7.0], drop=[2])
    assert out.terminated.tolist() == [False, False, True]
    assert out.task_score.tolist() == pytest.approx([3.75] * 3)
    with pytest.raises(ValueError, match="av_factor"):
        make_task("allegro_hand", num_envs=1, av_factor=0.0)


def _random_score_rollout(seed, steps=24, n=4):
    """Random actions and short episodes, finished copies reset as an adapter does.

    Returns the task scores ``[steps, N]`` and the running average recomputed here from the
    episodes' final success counts (read after the step, before the reset).
    """
    t = make_task("shadow_hand", num_envs=n, seed=seed, max_episode_steps=6, success_tolerance=1.2)
    g = torch.Generator().manual_seed(seed)
    scores, expected, ema = [], [], 0.0
    for _ in range(steps):
        out = t.step(torch.rand(n, t.action_dim, generator=g) * 2 - 1)
        done = out.terminated | out.truncated
        final = torch.where(out.unstable, torch.zeros(n), t.successes)
        if done.any():
            ema = 0.1 * final[done].mean().item() + 0.9 * ema
            t.reset(done)
        scores.append(out.task_score.clone())
        expected.append(ema)
    return torch.stack(scores), torch.tensor(expected)


def test_task_score_follows_episode_ends_and_is_deterministic():
    s1, ref = _random_score_rollout(seed=2)
    s2, _ = _random_score_rollout(seed=2)
    assert torch.equal(s1, s2)
    assert torch.allclose(s1, ref[:, None].expand_as(s1), atol=1e-6)
    assert ref.max() > 0, "some finished episode reached a goal (the check is not vacuous)"
