"""Ant and Humanoid: determinism, shapes, resets, task score and human reward by hand.

Both robots of each task are covered: the IsaacGym-like models (default, ``model="isaac"``) and
Gymnasium's (``model="gymnasium"``).
"""

import math
import re

import gymnasium
import mujoco
import numpy as np
import pytest
import torch
from env_checks import assert_state_matches_spec

import roska.envs  # noqa: F401  (registers the Gymnasium ids)
from roska.envs import make_task
from roska.envs.assets import roska_asset
from roska.envs.locomotion import LOCOMOTION_FIELDS, AntTask, HumanoidTask

TASKS = ["ant", "humanoid"]
MODELS = ["isaac", "gymnasium"]
VARIANTS = [(t, m) for t in TASKS for m in MODELS]
VARIANT_IDS = [f"{t}-{m}" for t, m in VARIANTS]


@pytest.fixture(scope="module", params=VARIANTS, ids=VARIANT_IDS)
def task(request):
    name, model = request.param
    return make_task(name, num_envs=4, seed=0, model=model)


def _rollout(name, seed, steps=30, action_seed=0, model="isaac"):
    t = make_task(name, num_envs=3, seed=seed, model=model)
    g = torch.Generator().manual_seed(action_seed)
    qs = []
    for _ in range(steps):
        out = t.step(torch.rand(3, t.action_dim, generator=g) * 2 - 1)
        done = out.terminated | out.truncated
        if done.any():
            t.reset(done)
        qs.append(np.array(t._qpos))
    return np.stack(qs), out.observation.clone()


@pytest.mark.parametrize(("name", "model"), VARIANTS, ids=VARIANT_IDS)
def test_determinism_under_seed(name, model):
    q1, o1 = _rollout(name, seed=7, model=model)
    q2, o2 = _rollout(name, seed=7, model=model)
    q3, _ = _rollout(name, seed=8, model=model)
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


@pytest.mark.parametrize(
    ("name", "model", "dims"),
    [
        ("ant", "isaac", (60, 8)),
        ("ant", "gymnasium", (60, 8)),
        ("humanoid", "isaac", (108, 21)),  # Table 4's
        ("humanoid", "gymnasium", (92, 17)),  # Gymnasium's humanoid has no ankles
    ],
)
def test_table4_dims(name, model, dims):
    t = make_task(name, num_envs=1, model=model)
    assert (t.observation_dim, t.action_dim) == dims
    assert t.reset().shape == (1, dims[0])


def test_default_model_is_isaac():
    for name in TASKS:
        assert make_task(name, num_envs=1).params.model == "isaac"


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
    dt = 0.01665  # isaac_ant.xml timestep 0.00555 x frame_skip 3 (about IsaacGym's dt 0.0166)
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


def test_ant_human_reward_reads_a_state_that_requires_grad():
    # the locomotion rewards compute in numpy: inputs that track gradients are read detached
    t = make_task("ant", num_envs=2)
    plain = t.human_reward(_ant_state())
    state = {k: v.clone().requires_grad_(v.is_floating_point()) for k, v in _ant_state().items()}
    total, terms = t.human_reward(state)
    assert torch.equal(total, plain[0]) and not total.requires_grad
    assert all(torch.equal(terms[k], plain[1][k]) for k in plain[1])
    assert state["actions"].requires_grad  # the caller's tensors are left as they were


def test_humanoid_human_reward_by_hand():
    t = make_task("humanoid", num_envs=1)
    d = 21
    assert t.D == d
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
    # actions: -0.01 * 21 * 0.01 = -0.0021
    # electricity: -0.05 * sum(|0.1 * 2 * 0.1| * ratio) = -0.05 * 0.02 * (1 + 20 * 0.25) = -0.006
    # joint limit: -(0.25 * (0.99 - 0.98) / 0.02) * 1 = -0.125
    expect = {
        "progress_reward": 0.25, "alive_reward": 2.0, "up_reward": 0.1, "heading_reward": 0.5,
        "actions_cost": -0.0021, "electricity_cost": -0.006, "dof_at_limit_cost": -0.125,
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


@pytest.mark.parametrize("name", ["ant", "humanoid"])
def test_a_copy_flying_off_below_mujocos_warning_is_unstable(name):
    # MuJoCo warns only above 1e10; a copy at 2 000 m/s used to score its flight as progress
    t = make_task(name, num_envs=2, seed=0)
    lone = make_task(name, num_envs=2, seed=0)
    assert t.max_qvel == 400.0
    t._qvel[0, 0] = -2000.0  # the root flies away from the target (+x) at 2 km/s
    out = t.step(torch.zeros(2, t.action_dim))
    ref = lone.step(torch.zeros(2, t.action_dim))
    assert out.unstable.tolist() == [True, False] and out.terminated[0]
    assert out.task_score[0] == 0.0 and out.step_score[0] == 0.0
    assert np.abs(t._qvel[0]).max() < 10.0  # reset before anything read it
    assert out.task_score[1] == ref.task_score[1] and not ref.unstable.any()


def test_max_qvel_is_the_bound_and_a_task_may_set_its_own():
    t = make_task("ant", num_envs=2, seed=0)
    t._qvel[0, 6] = 0.9 * t.max_qvel  # fast, within the bound: the step goes on
    assert not t.step(torch.zeros(2, 8)).unstable.any()
    t.max_qvel = 1e-3  # every moving copy now counts as diverged
    t._qvel[:, 6] = 1.0
    assert t.step(torch.zeros(2, 8)).unstable.all()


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


# -- IsaacGym's reset ---------------------------------------------------------------------------
@pytest.mark.parametrize(("name", "model"), VARIANTS, ids=VARIANT_IDS)
def test_reset_spreads_every_dof_strictly_inside_its_limits(name, model):
    """IsaacGym's reset (default pose clamped into the limits, +-0.2 rad noise, clamped again),
    with the default kept the noise width inside: no DOF starts pinned at a limit."""
    t = make_task(name, num_envs=64, seed=0, model=model)
    t.reset()
    q = np.array(t._qpos)[:, t._qadr]  # [64, D]
    lo = t.model.jnt_range[t.model.actuator_trnid[t._act_of_dof, 0], 0]
    hi = t.model.jnt_range[t.model.actuator_trnid[t._act_of_dof, 0], 1]
    assert np.all(q > lo) and np.all(q < hi), "a DOF starts at or beyond a limit"
    assert np.all(q.std(axis=0) > 0.05), "every DOF must be spread across the copies"
    # the noise is uniform +-0.2 rad around the clamped default
    spread = q.max(axis=0) - q.min(axis=0)
    assert np.all(spread <= 0.4 + 1e-9) and np.all(spread > 0.25)
    # joint velocities uniform in +-0.1 rad/s, the root at the model's start pose
    v = np.array(t._qvel)[:, t._dadr]
    assert np.all(np.abs(v) <= 0.1) and v.std() > 0.03
    np.testing.assert_allclose(np.array(t._qpos)[:, :7], np.tile(t.model.qpos0[:7], (64, 1)))


def test_reset_default_is_clamped_into_the_limits_like_isaacgym():
    # the isaac ant's ankles (legs 1, 4: 30..100 deg; legs 2, 3: -100..-30 deg) have their
    # default 0 outside: it is clamped inside, 0.2 rad past the nearer limit
    t = make_task("ant", num_envs=1)
    ankles = [t.dof_names.index(f"ankle_{i}") for i in range(1, 5)]
    expect = np.radians([30.0, -30.0, -30.0, 30.0]) + np.array([0.2, -0.2, -0.2, 0.2])
    np.testing.assert_allclose(t._reset_center[ankles], expect, atol=1e-9)
    hips = [t.dof_names.index(f"hip_{i}") for i in range(1, 5)]
    np.testing.assert_allclose(t._reset_center[hips], 0.0)


def test_narrow_joint_gets_its_midpoint_and_half_range_noise():
    t = make_task("ant", num_envs=1, reset_noise_scale=1.0)  # wider than half the hips' 80 deg
    hip = t.dof_names.index("hip_1")
    assert t._reset_center[hip] == pytest.approx(0.0)
    assert t._reset_half[hip] == pytest.approx(math.radians(40.0))


# -- the IsaacGym-like robots --------------------------------------------------------------------
def _joint(m, name):
    return m.joint(name)


def test_isaac_ant_matches_nv_ant_facts():
    t = make_task("ant", num_envs=1)
    m = t.model
    assert m.nu == 8
    np.testing.assert_allclose(m.actuator_gear[:, 0], 15.0)
    np.testing.assert_allclose(m.actuator_ctrlrange, np.tile([-1.0, 1.0], (8, 1)))
    np.testing.assert_allclose(t.motor_efforts.numpy(), 15.0)
    assert t.dof_names == ["hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4"]
    for i in range(1, 5):
        hip, ankle = _joint(m, f"hip_{i}"), _joint(m, f"ankle_{i}")
        np.testing.assert_allclose(np.degrees(hip.range), [-40.0, 40.0], atol=1e-9)
        np.testing.assert_allclose(hip.axis, [0.0, 0.0, 1.0])
        ankle_range = [30.0, 100.0] if i in (1, 4) else [-100.0, -30.0]
        np.testing.assert_allclose(np.degrees(ankle.range), ankle_range, atol=1e-9)
        for j in (hip, ankle):
            assert m.dof_armature[j.dofadr[0]] == pytest.approx(0.01)
            assert m.dof_damping[j.dofadr[0]] == pytest.approx(0.1)
    torso = m.geom("torso_geom")
    assert torso.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE and torso.size[0] == pytest.approx(0.25)
    assert m.geom("foot_geom_1").friction[0] == pytest.approx(1.5)
    # density 5: a light ant (under 1 kg); one env step is about 1/60 s
    assert 0.5 < m.body_subtreemass[m.body("torso").id] < 1.5
    assert t.dt == pytest.approx(1 / 60, rel=0.01)


HUMANOID_GEARS = {
    "abdomen_z": 67.5, "abdomen_y": 67.5, "abdomen_x": 67.5,
    "right_hip_x": 45.0, "right_hip_z": 45.0, "right_hip_y": 135.0, "right_knee": 90.0,
    "right_ankle_y": 22.5, "right_ankle_x": 22.5,
    "left_hip_x": 45.0, "left_hip_z": 45.0, "left_hip_y": 135.0, "left_knee": 90.0,
    "left_ankle_y": 22.5, "left_ankle_x": 22.5,
    "right_shoulder1": 67.5, "right_shoulder2": 67.5, "right_elbow": 45.0,
    "left_shoulder1": 67.5, "left_shoulder2": 67.5, "left_elbow": 45.0,
}


def test_isaac_humanoid_matches_nv_humanoid_facts():
    t = make_task("humanoid", num_envs=1)
    m = t.model
    assert m.nu == 21 and t.D == 21
    # dof_pos in IsaacGym's DOF order, the MJCF joint order (hinges after the root)
    assert t.dof_names == [m.joint(j).name for j in range(1, m.njnt)]
    assert t.dof_names == list(HUMANOID_GEARS)
    np.testing.assert_allclose(t.motor_efforts.numpy(), list(HUMANOID_GEARS.values()))
    for side in ("right", "left"):
        for axis in ("x", "y"):
            j = _joint(m, f"{side}_ankle_{axis}")
            np.testing.assert_allclose(np.degrees(j.range), [-50.0, 50.0], atol=1e-9)
    # joint classes: (damping, stiffness)
    classes = {
        "abdomen_y": (5.0, 20.0),  # bigger_stiff_joint
        "right_hip_y": (5.0, 20.0),
        "abdomen_x": (5.0, 10.0),  # big_joint
        "left_hip_x": (5.0, 10.0),
        "right_shoulder1": (5.0, 10.0),
        "right_ankle_x": (1.0, 2.0),  # small_joint
        "left_elbow": (1.0, 2.0),
        "right_knee": (0.1, 5.0),  # default
    }
    for name, (damping, stiffness) in classes.items():
        j = _joint(m, name)
        assert m.dof_damping[j.dofadr[0]] == pytest.approx(damping), name
        assert m.jnt_stiffness[j.id] == pytest.approx(stiffness), name
    assert t.feet == ["right_foot", "left_foot"]
    assert t.dt == pytest.approx(1 / 60, rel=0.01)


def test_isaac_assets_load_on_their_own():
    for f, nu in (("isaac_ant.xml", 8), ("isaac_humanoid.xml", 21)):
        assert mujoco.MjModel.from_xml_path(roska_asset(f)).nu == nu


@pytest.mark.parametrize("name", TASKS)
def test_isaac_robot_stays_stable_under_bang_bang_actions(name):
    # full-torque actions that flip now and then: what a trained policy does, and what made
    # the light ant diverge at a 0.0083 s physics step
    n = 16
    t = make_task(name, num_envs=n, seed=0)
    g = torch.Generator().manual_seed(0)
    a = torch.where(torch.rand(n, t.action_dim, generator=g) < 0.5, -1.0, 1.0)
    for _ in range(300):
        a = torch.where(torch.rand(n, t.action_dim, generator=g) < 0.1, -a, a)
        out = t.step(a)
        assert not out.unstable.any()
        done = out.terminated | out.truncated
        if done.any():
            t.reset(done)


def test_isaac_humanoid_stands_at_its_start():
    # with zero actions the humanoid starts above the termination height and is not fallen
    t = make_task("humanoid", num_envs=2, seed=0)
    out = t.step(torch.zeros(2, 21))
    assert not out.terminated.any()
    assert torch.all(t.torso_position[:, 2] > 1.2)


def test_gymnasium_make_vec_humanoid_isaac_and_gymnasium():
    env = gymnasium.make_vec("roska/Humanoid-v0", num_envs=4)
    assert env.observation_space.shape == (4, 108) and env.action_space.shape == (4, 21)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (4, 108)
    env.close()
    env = gymnasium.make_vec("roska/Humanoid-v0", num_envs=4, model="gymnasium")
    assert env.observation_space.shape == (4, 92) and env.action_space.shape == (4, 17)
    env.close()


def test_frame_skip_defaults_to_the_robot_and_can_be_set():
    assert make_task("ant", num_envs=1).frame_skip == 3
    assert make_task("ant", num_envs=1, model="gymnasium").dt == pytest.approx(0.05)
    assert make_task("humanoid", num_envs=1).dt == pytest.approx(3 * 0.00555)
    assert make_task("ant", num_envs=1, frame_skip=4).dt == pytest.approx(4 * 0.00555)


# -- parameters and the field table --------------------------------------------------------------
def test_parameters_are_data_with_per_task_defaults():
    h = make_task("humanoid", num_envs=1, termination_height=0.5, death_cost=-3)
    assert h.params.termination_height == 0.5 and h.termination_height == 0.5
    assert h.params.death_cost == -3.0 and isinstance(h.params.death_cost, float)
    # the humanoid's other defaults are IsaacGymEnvs' Humanoid.yaml values, not the ant's
    assert h.params.contact_force_scale == HumanoidTask.defaults.contact_force_scale == 0.01
    assert AntTask.defaults.contact_force_scale == 0.1
    assert make_task("ant", num_envs=1).params == AntTask.defaults


def test_unknown_parameters_fail_naming_them():
    with pytest.raises(TypeError, match=r"unknown task parameter\(s\) 'gear', 'speed'"):
        make_task("humanoid", num_envs=1, speed=1.0, gear=2)
    with pytest.raises(ValueError, match=r"model must be one of \['gymnasium', 'isaac'\]"):
        make_task("ant", num_envs=1, model="nv_ant")
    with pytest.raises(ValueError, match="reset_noise_scale"):
        make_task("ant", num_envs=1, reset_noise_scale=-0.1)


@pytest.mark.parametrize(("name", "model"), VARIANTS, ids=VARIANT_IDS)
def test_spec_and_source_text_follow_the_field_table(name, model):
    t = make_task(name, num_envs=2, model=model)
    names = [f.name for f in LOCOMOTION_FIELDS]
    assert list(t.reward_state_spec) == names
    assert list(t.reward_state) == names
    declared = re.findall(r"^#\s+self\.(\w+)\s+#", t.source_text(), flags=re.M)
    assert declared == names
    assert t.reward_state_spec["dof_pos"].shape == (t.D,)
    assert t.reward_state_spec["obs_buf"].shape == (t.observation_dim,)
    listed = re.search(r"actions:\n((?:#   .*\n)+)", t.source_text()).group(1)
    assert listed.replace("#   ", "").split() == t.dof_names
