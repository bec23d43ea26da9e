"""The Gymnasium vector face against Gymnasium's own vector envs, wrappers and checkers, and the
torchrl routes (``GymWrapper`` over it, ``GymEnv``)."""

import copy
import subprocess
import sys

import gymnasium
import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode

import roska.envs  # noqa: F401  (registers roska/<Task>-v0)
from roska.envs.gym_api import BatchedVectorEnv, autoreset_mode_of

MODES = list(AutoresetMode)


def _zeros(env):
    return np.zeros((env.num_envs, env.single_action_space.shape[0]), np.float32)


# -- autoreset_mode --------------------------------------------------------------------------
def test_autoreset_mode_default_metadata_and_kwarg():
    env = gymnasium.make_vec("roska/Ant-v0", num_envs=2)
    assert env.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    assert env.autoreset_mode is AutoresetMode.SAME_STEP
    for mode, name in [(m, n) for m in MODES for n in (m, m.value, m.name, m.name.lower())]:
        env = gymnasium.make_vec("roska/Ant-v0", num_envs=2, autoreset_mode=name)
        assert env.metadata["autoreset_mode"] is mode and env.autoreset_mode is mode
    assert BatchedVectorEnv.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP  # untouched
    with pytest.raises(ValueError, match="autoreset_mode must be one of"):
        autoreset_mode_of("sometimes")


def _run(env, seeds, actions):
    out = [env.reset(seed=seeds)]
    for a in actions:
        last = out[-1]
        if env.metadata["autoreset_mode"] is AutoresetMode.DISABLED and len(last) == 5:
            done = last[2] | last[3]
            if done.any():
                env.reset(options={"reset_mask": done})
        out.append(env.step(a))
    return out


def _present(infos):
    """Gymnasium's vector infos without the keys no copy has (Gymnasium leaves those out; roska
    keeps every key, with an all-False mask, so that a reader sees a fixed set of keys)."""
    out = {}
    for k, v in infos.items():
        if k.startswith("_"):
            continue
        mask = infos.get("_" + k)
        if mask is not None and not mask.any():
            continue
        out[k] = _present(v) if isinstance(v, dict) else v
        if mask is not None:
            out["_" + k] = mask
    return out


def _assert_same(a, b, path):
    if isinstance(a, dict):
        assert set(a) == set(b), (path, sorted(a), sorted(b))
        for k in a:
            _assert_same(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert b.dtype == object and a.shape == b.shape, path
        for x, y in zip(a, b, strict=True):
            assert (x is None) == (y is None), path
            if x is not None:
                assert x.dtype == y.dtype, path
                np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-6, err_msg=path)
    else:
        a, b = np.asarray(a), np.asarray(b)
        assert a.dtype == b.dtype and a.shape == b.shape, (path, a.dtype, b.dtype)
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6, err_msg=path)


@pytest.mark.parametrize("mode", MODES, ids=[m.name for m in MODES])
def test_matches_gymnasium_sync_vector_env_of_single_envs(mode):
    """Observations, rewards, flags, ``final_obs``/``final_info`` and every info key, dtype and
    ``_`` mask are those of Gymnasium's ``SyncVectorEnv`` over ``gymnasium.make`` single envs
    seeded alike, in each auto-reset mode (time limit 4, so episodes end at steps 4 and 8)."""
    actions = np.random.default_rng(0).uniform(-1, 1, (10, 3, 8)).astype(np.float32)
    ours = gymnasium.make_vec("roska/Ant-v0", num_envs=3, max_episode_steps=4, autoreset_mode=mode)
    ref = gymnasium.make_vec(
        "roska/Ant-v0",
        num_envs=3,
        max_episode_steps=4,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode},
    )
    got, want = _run(ours, [5, 6, 7], actions), _run(ref, [5, 6, 7], actions)
    saw_end = False
    for t, (x, y) in enumerate(zip(got, want, strict=True)):
        if t == 0:
            np.testing.assert_array_equal(x[0], y[0])
            continue
        obs, rew, term, trunc, infos = x
        np.testing.assert_allclose(obs, y[0], rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(rew, y[1], rtol=1e-5, atol=1e-6)  # float32 vs float64
        np.testing.assert_array_equal(term, y[2])
        np.testing.assert_array_equal(trunc, y[3])
        _assert_same(_present(infos), y[4], f"{mode.name} step {t}")
        saw_end |= bool(trunc.any())
        for k, v in infos.items():
            if k.startswith("_"):
                assert v.dtype == np.bool_ and v.shape == (3,), k
    assert saw_end
    if mode is AutoresetMode.SAME_STEP:
        infos = got[4][4]  # the step the first episodes ended on
        assert infos["final_obs"].dtype == object and infos["_final_obs"].all()
        assert infos["final_obs"][0].shape == (60,) and infos["final_obs"][0].dtype == np.float32
        assert infos["final_info"]["_task_score"].all() and not infos["_task_score"].any()
        assert infos["task_score"].dtype == np.float32
        assert "reward_terms/progress_reward" in infos["final_info"]
    ours.close()
    ref.close()


def test_next_step_keeps_the_placeholder_step_out_of_the_episode_score():
    """NEXT_STEP steps an ended copy once more (the batch steps all copies) and drops it: its
    second 'episode end' must not reach the hands' running average of finished episodes."""
    seen = {}
    for mode in ("same_step", "next_step"):
        env = gymnasium.make_vec(
            "roska/AllegroHand-v0", num_envs=2, max_episode_steps=50, autoreset_mode=mode
        )
        env.reset(seed=0)
        task = env.unwrapped.task
        a = _zeros(env)
        env.step(a)
        task.progress_buf[0] = 49  # copy 0 times out on the next step, with 3 goals reached
        task.successes = task.successes.clone()
        task.successes[0] = 3.0
        _, _, _, trunc, _ = env.step(a)
        assert trunc.tolist() == [True, False]
        first = task.consecutive_successes
        obs, rew, term, trunc, infos = env.step(a)
        seen[mode] = (first, task.consecutive_successes, obs, rew, infos)
        env.close()
    same, nxt = seen["same_step"], seen["next_step"]
    assert same[0] == pytest.approx(0.3) and nxt[0] == pytest.approx(0.3)
    assert nxt[1] == pytest.approx(0.3) == same[1]
    assert nxt[3][0] == 0.0 and nxt[4]["_task_score"].tolist() == [False, True]
    np.testing.assert_allclose(nxt[2][1], same[2][1], rtol=1e-6)


def test_disabled_mode_resets_with_a_mask_only():
    env = gymnasium.make_vec("roska/Ant-v0", num_envs=3, max_episode_steps=1000, autoreset_mode="disabled")
    env.reset(seed=0)
    task = env.unwrapped.task
    task.progress_buf[1] = 999
    obs, _, _, trunc, infos = env.step(_zeros(env))
    assert trunc.tolist() == [False, True, False] and "final_obs" not in infos
    assert task.progress_buf.tolist() == [1, 1000, 1]  # copy 1 was not reset
    with pytest.raises(RuntimeError, match="reset_mask"):
        env.step(_zeros(env))
    for bad, err in [
        ([False, True, False], TypeError),
        (np.array([0, 1, 0]), TypeError),
        (np.array([False, True]), ValueError),
        (np.zeros(3, bool), ValueError),
    ]:
        with pytest.raises(err):
            env.reset(options={"reset_mask": bad})
    before = obs.copy()
    obs, _ = env.reset(options={"reset_mask": np.array([False, True, False])})
    assert task.progress_buf.tolist() == [1, 0, 1]
    np.testing.assert_array_equal(obs[[0, 2]], before[[0, 2]])
    env.step(_zeros(env))
    env.close()


# -- Gymnasium's wrappers and checker ----------------------------------------------------------
def test_gymnasium_vector_wrappers():
    from gymnasium.wrappers.vector import (
        DictInfoToList,
        NormalizeObservation,
        NormalizeReward,
        RecordEpisodeStatistics,
    )

    # NormalizeObservation (like every Gymnasium observation wrapper) needs NEXT_STEP
    with pytest.raises(ValueError, match="NEXT_STEP"):
        NormalizeObservation(gymnasium.make_vec("roska/Ant-v0", num_envs=2))
    env = gymnasium.make_vec("roska/Ant-v0", num_envs=2, max_episode_steps=3, autoreset_mode="next_step")
    env = RecordEpisodeStatistics(NormalizeReward(NormalizeObservation(env)))
    obs, _ = env.reset(seed=0)
    episodes = []
    for _ in range(8):
        obs, rew, term, trunc, infos = env.step(env.action_space.sample())
        assert np.isfinite(obs).all() and np.isfinite(rew).all()
        if "episode" in infos:
            episodes.append(infos["episode"]["l"][infos["_episode"]])
    assert [e.tolist() for e in episodes] == [[3, 3], [3, 3]]
    env.close()
    # SAME_STEP: episode statistics and the list-of-dicts view of the infos
    env = gymnasium.make_vec("roska/Ant-v0", num_envs=2, max_episode_steps=3)
    env = DictInfoToList(RecordEpisodeStatistics(env))
    env.reset(seed=0)
    for _ in range(3):
        _, _, _, trunc, infos = env.step(env.action_space.sample())
    assert trunc.all() and isinstance(infos, list)
    assert infos[0]["episode"]["l"] == 3 and infos[0]["final_obs"].shape == (60,)
    assert "task_score" in infos[0]["final_info"] and "task_score" not in infos[0]
    env.close()


def test_single_env_passes_gymnasium_env_checker():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("roska/Ant-v0")
    check_env(env.unwrapped, skip_render_check=True)
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert isinstance(info["task_score"], np.float32) and "reward_terms/progress_reward" in info
    env.close()


# -- seeding -----------------------------------------------------------------------------------
def test_reset_with_a_list_of_seeds_seeds_each_copy_like_a_single_env():
    env = gymnasium.make_vec("roska/Humanoid-v0", num_envs=3)
    obs, _ = env.reset(seed=[11, 12, 13])
    assert env.unwrapped.seed_used == [11, 12, 13]
    for i, s in enumerate([11, 12, 13]):
        single = gymnasium.make("roska/Humanoid-v0")
        np.testing.assert_array_equal(obs[i], single.reset(seed=s)[0])
        single.close()
    with pytest.raises(ValueError, match="one per copy"):
        env.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="non-negative"):
        env.reset(seed=[1, -2, 3])
    # None entries draw a seed, recorded so that the reset can be replayed
    obs, _ = env.reset(seed=[1, None, 3])
    used = env.unwrapped.seed_used
    assert used[0] == 1 and used[2] == 3 and isinstance(used[1], int)
    np.testing.assert_array_equal(env.reset(seed=used)[0], obs)
    env.close()


def test_int_seed_keeps_the_task_seeding():
    env = gymnasium.make_vec("roska/Ant-v0", num_envs=2)
    obs, _ = env.reset(seed=3)
    task = roska.envs.make_task("ant", num_envs=2)
    np.testing.assert_array_equal(obs, task.reset(seed=3).numpy())
    assert env.unwrapped.seed_used == 3
    env.close()


@pytest.mark.parametrize("make", [gymnasium.make_vec, gymnasium.make], ids=["vector", "single"])
def test_unseeded_envs_differ_and_record_their_seed(make):
    kwargs = {"num_envs": 2} if make is gymnasium.make_vec else {}
    a, b = make("roska/Ant-v0", **kwargs), make("roska/Ant-v0", **kwargs)
    oa, ob = a.reset()[0], b.reset()[0]
    assert not np.array_equal(oa, ob)
    sa = a.unwrapped.seed_used
    assert isinstance(sa, int) and sa != b.unwrapped.seed_used
    c = make("roska/Ant-v0", **kwargs)
    np.testing.assert_array_equal(c.reset(seed=sa)[0], oa)  # the recorded seed replays it
    d = make("roska/Ant-v0", seed=sa, **kwargs)  # ... and so does the constructor's seed
    np.testing.assert_array_equal(d.reset()[0], oa)
    if make is gymnasium.make_vec:  # copies of one env differ too
        assert not np.array_equal(oa[0], oa[1])
    for e in (a, b, c, d):
        e.close()


# -- torchrl -----------------------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["same_step", "disabled"])
def test_torchrl_gym_wrapper_over_the_batched_env(mode):
    """``GymWrapper(make_vec(...))`` passes torchrl's spec check, and its rollouts carry the
    true terminal observations (``final_obs``) as ``("next", "observation")`` at episode ends
    and the reset observations after them, as the wrapped env returned them."""
    from torchrl.envs import GymWrapper
    from torchrl.envs.utils import check_env_specs

    inner = gymnasium.make_vec("roska/Ant-v0", num_envs=3, max_episode_steps=3, autoreset_mode=mode)
    log = []
    step, reset = inner.step, inner.reset

    def logged_step(actions):
        out = step(actions)
        log.append(("step", copy.deepcopy(out)))
        return out

    def logged_reset(**kwargs):
        out = reset(**kwargs)
        log.append(("reset", copy.deepcopy(out[0])))
        return out

    inner.step, inner.reset = logged_step, logged_reset
    env = GymWrapper(inner)
    assert env.batch_size == torch.Size([3])
    check_env_specs(env)
    env.set_seed(0)
    log.clear()
    zero = torch.zeros(3, 8)
    td = env.rollout(7, policy=lambda td: td.set("action", zero), break_when_any_done=False)
    assert log[0][0] == "reset"
    obs, t = log[0][1], 0
    for kind, out in log[1:]:
        if kind == "reset":  # DISABLED: torchrl resets the ended copies (a reset_mask)
            obs = out
            continue
        np.testing.assert_array_equal(td["observation"][:, t].numpy(), obs)
        nxt, rew, term, trunc, infos = out
        final = nxt.copy()
        if "final_obs" in infos:
            final[infos["_final_obs"]] = np.stack(infos["final_obs"][infos["_final_obs"]])
        np.testing.assert_array_equal(td["next", "observation"][:, t].numpy(), final)
        np.testing.assert_allclose(td["next", "reward"][:, t, 0].numpy(), rew)
        assert td["next", "truncated"][:, t, 0].tolist() == trunc.tolist()
        obs, t = nxt, t + 1
    assert t == 7 and td["next", "done"].sum() == 6  # steps 3 and 6 of all three copies
    ends = td["next", "done"][:, 2, 0]
    assert ends.all() and not torch.equal(td["next", "observation"][:, 2], td["observation"][:, 3])
    env.close()


def test_torchrl_gym_wrapper_refuses_next_step():
    from torchrl.envs import GymWrapper

    env = gymnasium.make_vec("roska/Ant-v0", num_envs=2, autoreset_mode="next_step")
    with pytest.raises(RuntimeError, match="SAME_STEP or DISABLED"):
        GymWrapper(env)
    env.close()


def test_torchrl_gym_env_single_copy_and_num_envs_refused():
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    env = GymEnv("roska/Ant-v0")
    check_env_specs(env)
    assert env.rollout(3)["next", "observation"].shape == (3, 60)
    env.close()
    with pytest.raises(ValueError, match=r"GymWrapper\(gymnasium.make_vec"):
        GymEnv("roska/Ant-v0", num_envs=2)


# -- stable-baselines3 stays optional ------------------------------------------------------
def test_roska_imports_without_stable_baselines3():
    """``roska.envs`` never imports SB3; ``roska.envs.BatchedVecEnv`` names the extra."""
    code = (
        "import sys; sys.modules['stable_baselines3'] = None\n"
        "import roska.envs\n"
        "try:\n    roska.envs.BatchedVecEnv\nexcept ImportError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "roska[sb3]" in out.stdout
