"""After training: ``python -m roska.play`` and ``python -m roska.export`` on a smoke run's policy."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import torch

from roska import export as roska_export
from roska import play as roska_play
from roska.rl.checkpoint import (
    POLICY_FORMAT,
    PolicyLoadError,
    load_policy,
    save_policy,
)
from roska.rl.evaluate import evaluate_policy

pytestmark = pytest.mark.e2e

ROOT = Path(__file__).resolve().parents[1]


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.endswith("_API_KEY")}
    env.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    env.setdefault("MUJOCO_GL", "egl")
    return env


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """One ``scale=smoke`` ROSKA run on ant (its best policy, config and held-out evaluation)."""
    d = tmp_path_factory.mktemp("play") / "run"
    p = subprocess.run(
        [sys.executable, "-m", "roska.main", "task=ant", "method=roska", "scale=smoke",
         "executor.kind=inprocess", "progress=false", f"hydra.run.dir={d}"],
        cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert (d / "best" / "policy.pt").is_file() and (d / "best" / "eval.json").is_file()
    return d


@pytest.fixture(scope="module")
def short_policy(run_dir, tmp_path_factory):
    """The run's policy as a self-describing file whose task stops episodes after 30 steps."""
    pol = load_policy(run_dir)
    meta = dict(pol.meta)
    meta["task_kwargs"] = {**meta["task_kwargs"], "max_episode_steps": 30}
    path = tmp_path_factory.mktemp("short") / "policy.pt"
    save_policy(path, pol.state, meta)
    return path


def _observations(pol, n_steps=20):
    """Observations the policy meets on its task (4 copies), plus far-off ones (the clip)."""
    task = pol.make_task(4, seed=1, max_episode_steps=50)
    act = pol.deterministic()
    obs = [task.reset(seed=1)]
    for _ in range(n_steps):
        obs.append(task.step(act(obs[-1]), human_reward=False).observation)
    task.close()
    g = torch.Generator().manual_seed(0)
    return torch.cat([*obs, 20.0 * torch.randn(8, pol.observation_dim, generator=g)])


def test_play_prints_the_held_out_score(run_dir, capsys):
    # the run's seed, episodes and copies: the held-out evaluation's very episodes
    assert roska_play.main([str(run_dir), "--episodes", "8", "--seed", "0"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("task score: ") and "95% CI" in out[0] and "8 episodes" in out[0]
    report = json.loads(out[-1])
    held_out = json.loads((run_dir / "best" / "eval.json").read_text())
    assert report["episodes"] == 8 and report["num_envs"] == 8
    assert report["env_seeds"] == [2**31]
    assert report["score"] == pytest.approx(held_out["score"], abs=1e-9)
    assert report["episode_scores"] == pytest.approx(held_out["episode_scores"], abs=1e-9)


def test_play_records_a_playable_mp4(short_policy, tmp_path, capsys):
    why = roska_play.mp4_writer_available()
    if why:
        pytest.skip(why)
    out = tmp_path / "play.mp4"
    rc = roska_play.main([str(short_policy), "--episodes", "4", "--num-envs", "2",
                          "--video", str(out), "--width", "128", "--height", "96"])
    assert rc == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("task score: ") and "4 episodes" in lines[0]
    video = json.loads(lines[-1])["video"]
    assert video["episodes"] == [0, 2]  # copy 0 of each of the 2 rounds
    assert 2 < video["frames"] <= 2 * 31  # a reset frame and at most 30 steps per episode
    import imageio.v2 as imageio

    reader = imageio.get_reader(out)
    frames = [f for f in reader]
    meta = reader.get_meta_data()
    reader.close()
    assert len(frames) == video["frames"]
    assert frames[0].shape == (96, 128, 3) and meta["codec"] == "h264"
    assert meta["fps"] == pytest.approx(video["fps"])
    assert any(f.std() > 1 for f in frames)  # a picture, not a blank frame


def test_exported_torchscript_runs_without_roska(run_dir, tmp_path):
    out = run_dir / "policy.ts"
    p = subprocess.run(
        [sys.executable, "-m", "roska.export", str(run_dir), "--format", "torchscript",
         "--out", str(out)],
        cwd=tmp_path, env=_env(), capture_output=True, text=True, timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    pol = load_policy(run_dir)
    obs = _observations(pol)
    torch.save(obs, tmp_path / "obs.pt")
    script = textwrap.dedent(f"""
        import importlib.abc, json, sys

        class NoRoska(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("roska", "torchrl", "tensordict"):
                    raise ImportError(f"{{name}} must not be needed")
                return None

        sys.meta_path.insert(0, NoRoska())
        import torch

        extra = {{"meta.json": ""}}
        policy = torch.jit.load({str(out)!r}, _extra_files=extra)
        meta = json.loads(extra["meta.json"])
        a = policy(torch.randn(3, meta["observation_dim"]))
        assert a.shape == (3, meta["action_dim"]) and bool((a.abs() <= 1).all())
        torch.save(policy(torch.load({str(tmp_path / 'obs.pt')!r})), {str(tmp_path / 'act.pt')!r})
        assert not [m for m in sys.modules if m.split(".")[0] in ("roska", "torchrl", "tensordict")]
        print(json.dumps(meta))
    """)
    q = subprocess.run([sys.executable, "-I", "-c", script], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert q.returncode == 0, q.stderr[-3000:]
    meta = json.loads(q.stdout.splitlines()[-1])
    assert meta["task"] == "ant" and (meta["observation_dim"], meta["action_dim"]) == (60, 8)
    assert meta["obs_norm"] is True
    # roska's deterministic actions (DeterministicPolicy, as the held-out evaluation acts)
    ours = pol.deterministic()(obs)
    theirs = torch.load(tmp_path / "act.pt")
    torch.testing.assert_close(theirs, ours, atol=1e-5, rtol=1e-5)
    # the exported module on float64 input too
    module = torch.jit.load(str(out))
    torch.testing.assert_close(module(obs.double()), ours, atol=1e-5, rtol=1e-5)


def test_exported_onnx_matches_roska(run_dir, tmp_path):
    ort = pytest.importorskip("onnxruntime", reason="ONNX export is the 'onnx' extra")
    if roska_export.onnx_available():
        pytest.skip(roska_export.onnx_available())
    out = tmp_path / "policy.onnx"
    assert roska_export.main([str(run_dir), "--format", "onnx", "--out", str(out)]) == 0
    pol = load_policy(run_dir)
    obs = _observations(pol, n_steps=5)
    session = ort.InferenceSession(str(out))
    (theirs,) = session.run(["action"], {"observation": obs.numpy()})
    torch.testing.assert_close(torch.from_numpy(theirs), pol.deterministic()(obs),
                               atol=1e-5, rtol=1e-5)
    import onnx

    props = {p.key: p.value for p in onnx.load(str(out)).metadata_props}
    assert json.loads(props["roska_meta"])["task"] == "ant"


def test_onnx_without_the_extra_names_it(run_dir, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "onnxscript", None)  # import onnxscript -> ImportError
    rc = roska_export.main([str(run_dir), "--format", "onnx", "--out", str(tmp_path / "p.onnx")])
    assert rc == 2 and "roska[onnx]" in capsys.readouterr().err
    assert not (tmp_path / "p.onnx").exists()


def test_load_policy_with_any_num_envs_and_both_file_kinds(run_dir, short_policy, tmp_path):
    legacy = load_policy(run_dir / "best" / "policy.pt")  # the trainer state runs write
    assert legacy.meta["task"] == "ant" and legacy.meta["format"] == POLICY_FORMAT
    assert set(legacy.state) == {"actor", "critic", "obs_norm", "value_norm"}
    saved = torch.load(short_policy, weights_only=True)  # plain data and tensors only
    assert saved["format"] == POLICY_FORMAT and "optim" not in saved
    assert "reward_norm" not in saved and saved["meta"]["task_kwargs"]["max_episode_steps"] == 30
    # a run directory whose best/policy.pt is a policy file, without a config.yaml
    other = tmp_path / "run"
    (other / "best").mkdir(parents=True)
    save_policy(other / "best" / "policy.pt", legacy.state, legacy.meta)
    again = load_policy(other)
    assert again.meta == legacy.meta
    assert all(torch.equal(v, legacy.state["actor"][k]) for k, v in again.state["actor"].items())
    # 3 copies (the run trained 16): the same evaluation from either file
    scores = []
    for pol in (legacy, again):
        task = pol.make_task(3, seed=None, max_episode_steps=20)
        scores.append(evaluate_policy(pol.state, task, pol.ppo, 3, seed=5).episode_scores)
        task.close()
    assert scores[0] == scores[1] and len(scores[0]) == 3


def test_load_errors_name_the_path(run_dir, tmp_path, capsys):
    with pytest.raises(PolicyLoadError, match="not a roska run"):
        load_policy(tmp_path)
    with pytest.raises(PolicyLoadError, match="no such"):
        load_policy(tmp_path / "missing")
    bad = tmp_path / "bad" / "best"
    bad.mkdir(parents=True)
    (bad / "policy.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(PolicyLoadError, match=r"bad/best/policy\.pt: not a readable"):
        load_policy(bad.parent)
    orphan = tmp_path / "orphan.pt"
    torch.save(torch.load(run_dir / "best" / "policy.pt", weights_only=True), orphan)
    with pytest.raises(PolicyLoadError, match="no run directory"):
        load_policy(orphan)
    assert roska_play.main([str(tmp_path), "--episodes", "1"]) == 2
    assert "not a roska run" in capsys.readouterr().err
