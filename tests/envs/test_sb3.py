"""The stable-baselines3 face (``roska.envs.sb3.BatchedVecEnv``) against SB3's own tooling."""

import gymnasium
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.env_checker import check_env  # noqa: E402
from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.vec_env import (  # noqa: E402
    DummyVecEnv,
    VecCheckNan,
    VecEnv,
    VecMonitor,
    VecNormalize,
)

import roska.envs  # noqa: E402
from roska.envs import make_task  # noqa: E402
from roska.envs.sb3 import BatchedVecEnv  # noqa: E402


def _venv(n=3, **kwargs):
    return BatchedVecEnv(make_task("ant", num_envs=n, **kwargs))


def test_is_an_sb3_vec_env_and_lazy_export():
    venv = _venv()
    assert isinstance(venv, VecEnv) and roska.envs.BatchedVecEnv is BatchedVecEnv
    assert venv.num_envs == 3 and venv.observation_space.shape == (60,)
    assert venv.get_attr("render_mode") == [None, None, None]
    assert venv.get_attr("max_episode_steps", indices=[0, 2]) == [1000, 1000]
    assert venv.env_is_wrapped(Monitor) == [False, False, False]
    venv.set_attr("max_episode_steps", 5)
    assert venv.task.max_episode_steps == 5
    with pytest.raises(NotImplementedError, match="all of them"):
        venv.set_attr("max_episode_steps", 7, indices=[1])
    assert venv.env_method("field_sizes") == [venv.task.field_sizes()] * 3
    venv.close()


def test_sb3_autoreset_semantics():
    venv = _venv(max_episode_steps=1000)
    venv.seed(0)
    venv.reset()
    task = venv.task
    task.progress_buf[1] = 999  # copy 1 times out on the next step
    obs, rew, dones, infos = venv.step(np.zeros((3, 8), np.float32))
    assert dones.tolist() == [False, True, False] and dones.dtype == np.bool_
    assert rew.shape == (3,) and rew.dtype == np.float32
    assert [i["TimeLimit.truncated"] for i in infos] == [False, True, False]
    assert "terminal_observation" in infos[1] and "terminal_observation" not in infos[0]
    assert infos[1]["terminal_observation"].shape == (60,)
    assert not np.array_equal(infos[1]["terminal_observation"], obs[1])  # obs[1]: the reset one
    assert task.progress_buf.tolist() == [1, 0, 1]
    assert isinstance(infos[0]["task_score"], float) and "reward_terms/progress_reward" in infos[0]
    venv.close()


def test_matches_dummy_vec_env_of_single_envs():
    """Seeded alike (``seed(s)``: copy i as a single env seeded s + i), the batched adapter
    gives DummyVecEnv's observations, rewards, dones and terminal observations."""
    actions = np.random.default_rng(1).uniform(-1, 1, (9, 3, 8)).astype(np.float32)
    ours = _venv(max_episode_steps=4)
    ref = DummyVecEnv([lambda: gymnasium.make("roska/Ant-v0", max_episode_steps=4)] * 3)
    ours.seed(7)
    ref.seed(7)
    assert ours.seed_used is None
    np.testing.assert_array_equal(ours.reset(), ref.reset())
    assert ours.seed_used == [7, 8, 9]
    for a in actions:
        o, r, d, i = ours.step(a)
        ro, rr, rd, ri = ref.step(a)
        np.testing.assert_allclose(o, ro, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(r, rr, rtol=1e-5, atol=1e-6)
        np.testing.assert_array_equal(d, rd)
        for x, y in zip(i, ri, strict=True):
            assert x["TimeLimit.truncated"] == y["TimeLimit.truncated"]
            assert ("terminal_observation" in x) == ("terminal_observation" in y)
            if "terminal_observation" in x:
                np.testing.assert_allclose(
                    x["terminal_observation"], y["terminal_observation"], rtol=1e-5, atol=1e-6
                )
            assert x["task_score"] == pytest.approx(float(y["task_score"]), rel=1e-5, abs=1e-6)
    ours.close()
    ref.close()


def test_single_env_passes_sb3_env_checker():
    env = gymnasium.make("roska/Ant-v0")
    check_env(env, warn=True)
    env.close()


def test_vec_normalize_vec_monitor_and_nan_check():
    venv = VecNormalize(VecMonitor(VecCheckNan(_venv(n=2, max_episode_steps=5), raise_exception=True)))
    venv.seed(0)
    obs = venv.reset()
    assert obs.shape == (2, 60)
    episodes = []
    for _ in range(10):
        obs, rew, dones, infos = venv.step(np.random.default_rng(0).uniform(-1, 1, (2, 8)))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()
        for i, done in enumerate(dones):
            if done:
                episodes.append(infos[i]["episode"]["l"])
                # VecNormalize normalises the terminal observation too
                assert np.abs(infos[i]["terminal_observation"]).max() <= venv.clip_obs
    assert episodes == [5, 5, 5, 5]
    venv.close()


def test_ppo_learns_two_iterations():
    venv = VecNormalize(VecMonitor(_venv(n=4, max_episode_steps=10)))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=2 * 16 * 4)
    assert model.num_timesteps == 128
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (4, 8)
    venv.close()
