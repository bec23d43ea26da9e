"""Bring your own task: register_task, the reward check CLI and the generic offline designer, on
the README's example (examples/point_mass)."""

import importlib
import os
import subprocess
import sys
from pathlib import Path

import gymnasium
import pytest
import torch
from env_checks import assert_state_matches_spec

from roska.envs import make_task, register_task, registry, task_class, task_names
from roska.llm.offline import OfflineDesigner, family_for, parse_design
from roska.llm.prompts import design_request
from roska.reward.__main__ import main as reward_main
from roska.reward.pipeline import reward_from_reply, sample_reward_state

ROOT = Path(__file__).resolve().parents[2]


def _unregister(name):
    registry.TASKS.pop(name, None)
    env_id = registry.GYM_IDS.pop(name, None)
    if env_id is not None:
        gymnasium.registry.pop(env_id, None)


@pytest.fixture
def point_mass(monkeypatch):
    """The example's task class, registered for the test (and removed after it, so tests that
    list the registry see roska's own tasks only)."""
    monkeypatch.syspath_prepend(str(ROOT))
    cls = importlib.import_module("examples.point_mass.task").PointMassTask
    register_task("point_mass", cls)  # again, where an earlier test removed it
    yield cls
    _unregister("point_mass")


def test_register_task_and_make_task(point_mass):
    assert task_class("point_mass") is point_mass and "point_mass" in task_names()
    task = make_task("point_mass", num_envs=4, seed=1)
    try:
        assert (task.observation_dim, task.action_dim) == (6, 2)
        assert_state_matches_spec(task)
        obs = task.reset()
        assert obs.shape == (4, 6)
        before = torch.norm(task.target - task.position, dim=-1)
        for _ in range(30):  # push straight at the target
            out = task.step((task.target - task.position).sign())
        after = torch.norm(task.target - task.position, dim=-1)
        assert (after < before).all() and out.task_score.shape == (4,)
        assert torch.allclose(out.task_score, -after)
        total, terms = task.human_reward()
        assert set(terms) == {"distance", "action_cost"} and total.shape == (4,)
        assert_state_matches_spec(task)
        src = task.source_text()
        assert all(f"self.{name}" in src for name in task.reward_state_spec)
    finally:
        task.close()
    # Gymnasium's faces find it too
    env = gymnasium.make_vec("roska/PointMass-v0", num_envs=2)
    try:
        assert env.reset(seed=0)[0].shape == (2, 6)
    finally:
        env.close()


def test_register_task_refuses_a_second_task_under_the_same_name(point_mass):
    class Other(point_mass):
        pass

    with pytest.raises(ValueError, match="registered already"):
        register_task("point_mass", Other)
    assert register_task("point_mass", point_mass) is point_mass  # the same class: fine
    register_task("point_mass", Other, overwrite=True)
    assert task_class("point_mass") is Other
    with pytest.raises(ValueError, match="task name"):
        register_task("no such/name", Other)
    with pytest.raises(KeyError, match="task.module"):
        task_class("no_such_task")


def test_task_module_is_imported_on_demand(point_mass):
    _unregister("point_mass")
    with pytest.raises(KeyError, match="unknown task 'point_mass'"):
        task_class("point_mass")
    # a .py path registers it (the module is loaded afresh under its own name)
    cls = task_class("point_mass", str(ROOT / "examples" / "point_mass" / "task.py"))
    assert cls.__name__ == "PointMassTask" and "point_mass" in registry.TASKS


def test_reward_check_cli_as_the_readme_runs_it():
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    p = subprocess.run(
        [sys.executable, "-m", "roska.reward", "check", "--module", "examples.point_mass.task",
         "--task", "point_mass", "examples/point_mass/reward.py"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert "accepted: compute_reward(position, target, actions)" in p.stdout
    assert "near" in p.stdout and "effort" in p.stdout


def test_reward_check_cli_names_the_known_tasks(capsys):
    assert reward_main(["check", "--task", "no_such_task", str(ROOT / "README.md")]) == 2
    err = capsys.readouterr().err
    assert "unknown task 'no_such_task'" in err and "ant" in err and "--module" in err


def test_reward_check_cli_takes_the_task_kwargs(point_mass, capsys):
    path = str(ROOT / "examples" / "point_mass" / "reward.py")
    args = ["check", "--task", "point_mass", "--steps", "3", path]
    assert reward_main([*args, "--kwargs", '{"start_range": 0.1}']) == 0
    assert "accepted" in capsys.readouterr().out
    assert reward_main([*args, "--kwargs", "[1]"]) == 2
    assert "JSON object" in capsys.readouterr().err


def _records(terms, score, n=12):
    return [
        {"epoch": i, "task_score": score[0] + (score[1] - score[0]) * i / (n - 1),
         "episode_length": 200.0,
         "terms": {k: v * (0.8 + 0.4 * i / (n - 1)) + 0.01 for k, v in terms.items()}}
        for i in range(n)
    ]


def test_the_offline_designer_writes_checkable_rewards_for_unfamiliar_fields(point_mass, tmp_path):
    task = make_task("point_mass", num_envs=8, nthread=1)
    spec = task.reward_state_spec
    task.close()
    fam = family_for(spec)
    assert fam.name == "generic"
    names = {t.name for t in fam.available(spec)}
    assert {"position_to_target", "velocity_toward_target", "velocity_speed", "action_cost"} <= names
    assert {t.name for t in fam.terms if t.primary} == {"position_to_target",
                                                          "velocity_toward_target"}
    state = sample_reward_state("point_mass", num_envs=8, steps=10)
    designer = OfflineDesigner(0)
    init = designer.generate(design_request(task, n=4, seed=0))
    texts = [r.text for r in init]
    accepted = [reward_from_reply(t, "point_mass", tmp_path, f"init{i}", state=state)
                for i, t in enumerate(texts)]
    best = accepted[0]
    assert parse_design(texts[0]).family == "generic"
    means = {k: s.mean for k, s in best.report.terms.items()}

    def ask(**kw):
        req = design_request(task, n=4, seed=0, round_index=1, best_code=best.path.read_text(),
                             **kw)
        return [r.text for r in designer.generate(req)]

    later = ask(records=_records(means, (-0.9, -0.3)))  # the rules' revisions
    later += ask(records=_records(means, (0.0, 0.0)))  # a near-zero score: rewrites
    later += ask(error_feedback="RuntimeError: boom", failed_code=texts[1])
    for i, t in enumerate(later):
        reward_from_reply(t, "point_mass", tmp_path, f"later{i}", state=state)
    fingerprints = {parse_design(t).fingerprint() for t in texts + later}
    assert len(fingerprints) == len(texts + later)  # never the same design twice
