"""Tests of roska.llm.offline: the embedded reward designer writes real, compilable rewards."""

import math
import types

import pytest
import torch
from llm_helpers import SYNTHETIC_SPECS, check_reward_runs, extract_python, synthetic_state

from roska.envs import TASKS
from roska.envs.base import FieldSpec
from roska.llm.base import DesignContext, DesignRequest
from roska.llm.feedback import summarize
from roska.llm.offline import (
    FAMILIES,
    LOCOMOTION,
    MODEL_NAME,
    Design,
    OfflineDesigner,
    OfflineDesignError,
    TermChoice,
    family_for,
    parse_design,
    render_code,
)
from roska.llm.prompts import design_request

K = 6


def _ctx(name, spec, **kw):
    return DesignContext(
        task_name=name, description=f"do the {name} task", reward_state_spec=spec, **kw
    )


def _request(ctx, n=K, seed=0):
    return DesignRequest(
        messages=[{"role": "user", "content": "design"}], n=n, seed=seed, context=ctx
    )


def _designs(replies):
    out = [parse_design(extract_python(r.text)) for r in replies]
    assert all(d is not None for d in out)
    return out


def _records(series, score, n=20, length=200.0):
    """``n`` epoch records; ``series[name] = (first, last)`` ramps linearly (or a constant)."""
    recs = []
    for i in range(n):
        f = i / (n - 1)
        terms = {k: v[0] + (v[1] - v[0]) * f for k, v in series.items()}
        recs.append(
            {
                "epoch": i,
                "task_score": score[0] + (score[1] - score[0]) * f,
                "episode_length": length,
                "terms": terms,
            }
        )
    return recs


def _feedback_ctx(name, spec, best_code, records, round_index=1):
    return _ctx(
        name, spec, round_index=round_index, best_code=best_code, feedback=summarize(records)
    )


@pytest.fixture(scope="module")
def ant_spec(tasks):
    return tasks["ant"].reward_state_spec


# -- replies --------------------------------------------------------------------------------
def test_reply_format(tasks):
    req = design_request(tasks["ant"], n=K, seed=0)
    replies = OfflineDesigner(0).generate(req)
    assert len(replies) == K
    for r in replies:
        assert r.model == MODEL_NAME and r.cost_usd == 0.0 and not r.cached
        assert r.prompt_tokens > 0 and r.completion_tokens > 0 and "estimated" in r.note
        code = extract_python(r.text)
        prose = r.text.split("```python")[0]
        assert "ant" in prose and "`" in prose  # prose names the components before the code
        assert code.startswith("# roska-design: {")
        assert "def compute_reward(" in code and "return total, terms" in code
        assert "@torch.jit.script" not in code  # compilation is the pipeline's job
        d = parse_design(r.text)
        for c in d.terms:
            assert f"{c.name}_weight = {c.weight!r}" in code
            if c.temperature is not None:
                assert f"= {c.temperature!r}" in code


def test_determinism(tasks):
    req = design_request(tasks["humanoid"], n=K, seed=0)
    a = [r.text for r in OfflineDesigner(seed=0).generate(req)]
    b = [r.text for r in OfflineDesigner(seed=0).generate(req)]
    c = [r.text for r in OfflineDesigner(seed=1).generate(req)]
    d = [r.text for r in OfflineDesigner(seed=0).generate(design_request(tasks["humanoid"], K, 5))]
    assert a == b
    assert a != c and a != d


def test_diversity(tasks):
    for name in ("ant", "humanoid"):
        designs = _designs(OfflineDesigner(0).generate(design_request(tasks[name], n=K, seed=0)))
        term_sets = {tuple(d.names) for d in designs}
        weights = {tuple(c.weight for c in d.terms) for d in designs}
        assert max(len(term_sets), len(weights)) >= 4
        assert len({d.fingerprint() for d in designs}) == K


# -- every reply compiles and runs on the real state ----------------------------------------
def _all_rounds(designer, ctx_of, state, num_envs, directory):
    """Initial round, a feedback round built from the real terms, an error round."""
    init = designer.generate(_request(ctx_of()))
    texts = [r.text for r in init]
    params, terms = check_reward_runs(init[0].text, state, num_envs, directory)
    # the best candidate's measured terms, ramping a little over 12 epochs
    series = {
        k: (float(v.mean()) * 0.8 + 0.01, float(v.mean()) * 1.2 + 0.02) for k, v in terms.items()
    }
    recs = _records(series, (0.1, 1.5), n=12)
    fb = designer.generate(
        _request(
            ctx_of(round_index=1, best_code=extract_python(init[0].text), feedback=summarize(recs))
        )
    )
    err = designer.generate(
        _request(
            ctx_of(
                round_index=1,
                error_feedback="RuntimeError: boom",
                failed_code=extract_python(init[1].text),
            )
        )
    )
    texts += [r.text for r in fb] + [r.text for r in err]
    assert {d.origin for d in _designs(fb)} == {"refine"}
    assert [d.sample for d in _designs(fb)] == list(range(K))
    assert _designs(fb)[0].fingerprint() != _designs(init)[0].fingerprint()  # changed by feedback
    for t in texts:
        check_reward_runs(t, state, num_envs, directory)
    return texts


@pytest.mark.parametrize("name", sorted(TASKS))
def test_every_registered_task(name, tasks, tmp_path):
    task = tasks[name]
    try:
        family_for(task.reward_state_spec)
    except OfflineDesignError:
        pytest.fail(f"no offline term library fits task {name!r}")

    def ctx_of(**kw):
        return _ctx(name, task.reward_state_spec, **kw)

    _all_rounds(OfflineDesigner(0), ctx_of, task.reward_state, task.num_envs, tmp_path)


@pytest.mark.parametrize("name", sorted(SYNTHETIC_SPECS))
def test_manipulation_families_on_isaacgym_names(name, tmp_path):
    spec = SYNTHETIC_SPECS[name]
    state = synthetic_state(spec, num_envs=5)

    def ctx_of(**kw):
        return _ctx(name, spec, **kw)

    fam = family_for(spec)
    assert fam.name == {"shadow_hand": "hand", "franka_cabinet": "franka_cabinet"}[name]
    for seed in (0, 1):
        _all_rounds(OfflineDesigner(seed), ctx_of, state, 5, tmp_path)


def _pipeline_accepts(pipeline, texts, task, state, workdir):
    for i, text in enumerate(texts):
        reward = pipeline.reward_from_reply(text, task, workdir, name=f"cand{i}", state=state)
        assert reward is not None


@pytest.mark.parametrize("name", sorted(TASKS))
def test_accepted_by_the_reward_pipeline(name, tasks, tmp_path):
    pipeline = pytest.importorskip("roska.reward.pipeline")
    task = tasks[name]
    state = dict(task.reward_state)
    state["task_score"] = torch.zeros(task.num_envs)

    def ctx_of(**kw):
        return _ctx(name, task.reward_state_spec, **kw)

    texts = _all_rounds(OfflineDesigner(0), ctx_of, task.reward_state, task.num_envs, tmp_path)
    _pipeline_accepts(pipeline, texts, task, state, tmp_path / "pipeline")


@pytest.mark.parametrize("name", sorted(SYNTHETIC_SPECS))
def test_synthetic_families_accepted_by_the_pipeline(name, tmp_path):
    pipeline = pytest.importorskip("roska.reward.pipeline")
    spec = SYNTHETIC_SPECS[name]
    state = synthetic_state(spec, num_envs=5)

    def ctx_of(**kw):
        return _ctx(name, spec, **kw)

    texts = _all_rounds(OfflineDesigner(3), ctx_of, state, 5, tmp_path)
    fake_task = types.SimpleNamespace(name=name, reward_state_spec=spec)
    _pipeline_accepts(pipeline, texts, fake_task, state, tmp_path / "pipeline")


#: tasks of your own, with field names no family knows: the generic library serves them
UNFAMILIAR_SPECS = {
    "only_joint_angles": {"joint_angles": FieldSpec((3,)), "dt": FieldSpec((), kind="float")},
    "posture": {"torso_height": FieldSpec(()), "up_axis": FieldSpec((3,)),
                "ctrl": FieldSpec((4,)), "wheel_speed": FieldSpec((2,))},
    "goal_and_score": {"score": FieldSpec(()), "prev_score": FieldSpec(()),
                       "goal_xy": FieldSpec((2,)), "ee_xy": FieldSpec((2,), dtype=torch.float64),
                       "ee_velocity": FieldSpec((2,)), "steps": FieldSpec((), dtype=torch.int64)},
}


@pytest.mark.parametrize("name", sorted(UNFAMILIAR_SPECS))
def test_the_generic_library_serves_unfamiliar_field_names(name, tmp_path):
    pipeline = pytest.importorskip("roska.reward.pipeline")
    spec = UNFAMILIAR_SPECS[name]
    state = synthetic_state(spec, num_envs=5)
    state = {k: v.double() if k == "ee_xy" else v for k, v in state.items()}
    fam = family_for(spec)
    assert fam.name == "generic" and any(t.primary for t in fam.terms)
    expected = {"only_joint_angles": {"joint_angles_level", "joint_angles_magnitude"},
                "posture": {"up_axis_upright", "torso_height_height"},
                "goal_and_score": {"ee_xy_to_goal_xy", "ee_velocity_toward_goal_xy",
                                   "score_gain"}}[name]
    assert {t.name for t in fam.terms if t.primary} == expected

    def ctx_of(**kw):
        return _ctx(name, spec, **kw)

    texts = _all_rounds(OfflineDesigner(1), ctx_of, state, 5, tmp_path)
    fake_task = types.SimpleNamespace(name=name, reward_state_spec=spec)
    _pipeline_accepts(pipeline, texts, fake_task, state, tmp_path / "pipeline")


# -- term libraries ---------------------------------------------------------------------------
def test_family_detection_keys_on_names(ant_spec):
    assert family_for(ant_spec) is LOCOMOTION
    partial = {k: v for k, v in ant_spec.items() if k not in ("heading_proj", "potentials")}
    avail = {t.name for t in LOCOMOTION.available(partial)}
    assert "heading" not in avail and "progress" not in avail and "forward_velocity" in avail
    designs, _ = OfflineDesigner(0).design(_ctx("ant", partial), K)
    assert all("heading" not in d.names and "progress" not in d.names for d in designs)
    # a task no family knows gets the generic library built from its fields ...
    assert family_for({"joint_angles": FieldSpec((3,)), "dt": FieldSpec((), kind="float")}).name \
        == "generic"
    # ... unless not one field is usable
    with pytest.raises(OfflineDesignError, match="no reward-term library"):
        family_for({"dt": FieldSpec((), kind="float")})
    assert {f.name for f in FAMILIES} == {"locomotion", "hand", "franka_cabinet"}


def test_design_comment_roundtrip(ant_spec):
    d = Design(
        "locomotion",
        "ant",
        [TermChoice("progress", "tanh", 2.0, 3.0), TermChoice("energy", "exp", 0.2, 2.5)],
        round=3,
        sample=2,
        origin="explore",
    )
    code = render_code(d, ant_spec)
    assert parse_design(code) == d
    assert parse_design("no design here") is None
    assert parse_design("# roska-design: {broken json") is None


# -- feedback rules -------------------------------------------------------------------------
#: a human-like ant design (the library's default transforms and constants), as a best reward
REFERENCE = (
    ("progress", "linear", 1.0),
    ("heading", "linear", 0.5),
    ("upright", "linear", 0.1),
    ("alive", "linear", 0.5),
    ("energy", "linear", 0.05),
    ("action_cost", "linear", 0.02),
    ("joint_limit", "linear", 0.2),
)


def _reference_code(spec):
    best = Design("locomotion", "ant", [TermChoice(*t) for t in REFERENCE])
    return render_code(best, spec), best


def test_dominant_term_is_rescaled(ant_spec):
    code, best = _reference_code(ant_spec)
    recs = _records(
        {
            "progress": (0.1, 1.0),
            "heading": (0.2, 0.45),
            "upright": (0.05, 0.09),
            "alive": (0.5, 0.5),
            "energy": (-40.0, -60.0),
            "action_cost": (-0.01, -0.02),
            "joint_limit": (-0.05, -0.02),
        },
        score=(0.1, 1.0),
    )
    designs, prose = OfflineDesigner(0).design(_feedback_ctx("ant", ant_spec, code, recs), K)
    old = best.term("energy").weight
    for d in designs:
        assert d.term("energy") is not None
        assert d.term("energy").weight <= 0.5 * old
        assert d.term("energy").transform == "linear"
    # others / |mean| = 1.5 / 50 -> clipped at 0.05
    assert designs[0].term("energy").weight == pytest.approx(old * 0.05)
    assert all("dwarfs" in p for p in prose)
    assert {d.origin for d in designs} == {"refine"}


def test_flat_terms_get_a_new_temperature_or_are_dropped(ant_spec, tmp_path, tasks):
    best = Design(
        "locomotion",
        "ant",
        [
            TermChoice("progress", "tanh", 2.0, 3.0),
            TermChoice("heading", "exp", 0.5, 0.3),
            TermChoice("alive", "linear", 0.5),
            TermChoice("joint_limit", "linear", 0.2),
        ],
    )
    code = render_code(best, ant_spec)
    recs = _records(
        {
            "progress": (0.2, 1.9),  # varies: kept
            "heading": (1e-4, 1e-4),  # flat near 0: exp(-d / T) saturated, T too small
            "alive": (0.5, 0.5),  # constant by construction: exempt
            "joint_limit": (0.0, 0.0),  # flat linear penalty: dropped
        },
        score=(0.2, 1.2),
    )
    designs, prose = OfflineDesigner(0).design(_feedback_ctx("ant", ant_spec, code, recs), K)
    for d in designs:
        h = d.term("heading")
        assert h is not None and h.transform == "exp"
        assert h.temperature == pytest.approx(3.0)  # factor -ln(2e-4)/ln 2 = 12.3, clipped to 10
        assert d.term("joint_limit") is None
        assert d.term("progress") is not None
    assert all(d.term("alive") is not None for d in designs)  # exempt: never dropped by a rule
    assert "drop it" in prose[0] and "temperature 0.3 -> 3" in prose[0]
    check_reward_runs(
        "```python\n" + render_code(designs[0], ant_spec) + "```",
        tasks["ant"].reward_state,
        tasks["ant"].num_envs,
        tmp_path,
    )


def test_flat_saturated_tanh_and_threshold():
    spec = SYNTHETIC_SPECS["shadow_hand"]
    best = Design(
        "hand",
        "shadow_hand",
        [
            TermChoice("rotation_distance", "exp", 2.0, 0.5),
            TermChoice("success", "below", 5.0, 0.1),
        ],
    )
    recs = _records({"rotation_distance": (0.3, 1.9), "success": (0.0, 0.0)}, score=(0.5, 3.0))
    ctx = _feedback_ctx("shadow_hand", spec, render_code(best, spec), recs)
    designs, _ = OfflineDesigner(0).design(ctx, 3)
    assert all(d.term("success").temperature == pytest.approx(0.2) for d in designs)  # loosened
    loco = Design(
        "locomotion",
        "ant",
        [TermChoice("progress", "tanh", 2.0, 1.0), TermChoice("heading", "linear", 0.5)],
    )
    spec_l = {k: FieldSpec(()) for k in ("potentials", "prev_potentials", "heading_proj")}
    recs = _records({"progress": (1.999, 1.999), "heading": (0.1, 0.4)}, score=(0.5, 2.0))
    designs, _ = OfflineDesigner(0).design(
        _feedback_ctx("ant", spec_l, render_code(loco, spec_l), recs), 2
    )
    assert all(d.term("progress").temperature > 1.0 for d in designs)  # saturated: raised


def test_near_zero_task_score_triggers_a_rewrite(ant_spec, tmp_path, tasks):
    code, best = _reference_code(ant_spec)
    recs = _records(
        {n: (0.1 * (i + 1), 0.2 * (i + 1)) for i, n in enumerate(best.names)}, score=(0.001, -0.004)
    )
    designs, prose = OfflineDesigner(0).design(_feedback_ctx("ant", ant_spec, code, recs), K)
    assert all(d.origin == "rewrite" for d in designs)
    assert all(d.fingerprint() != best.fingerprint() for d in designs)
    combos = set()
    for d in designs:
        (primary,) = [c for c in d.terms if c.name in ("progress", "forward_velocity")]
        assert (primary.name, primary.transform) != ("progress", "linear")
        combos.add((primary.name, primary.transform))
        p = LOCOMOTION.term(primary.name).transform(primary.transform)
        assert 2.0 * p.weight_range[0] <= primary.weight <= 2.0 * p.weight_range[1]  # emphasised
        for c in d.terms:  # penalties halved
            t = LOCOMOTION.term(c.name)
            if t.sense in ("cost", "distance"):
                assert c.weight <= 0.5 * t.transform(c.transform).weight_range[1] + 1e-9
    assert len(combos) >= 2  # the other task-term/transform combinations, in drawn order
    assert "rewrite" in prose[0]
    replies = OfflineDesigner(0).generate(_request(_feedback_ctx("ant", ant_spec, code, recs)))
    for r in replies:
        check_reward_runs(r.text, tasks["ant"].reward_state, tasks["ant"].num_envs, tmp_path)


def test_no_rule_fires_strengthens_the_task_term(ant_spec):
    code, best = _reference_code(ant_spec)
    recs = _records(
        {n: (0.05 * (i + 1), 0.1 * (i + 1)) for i, n in enumerate(best.names) if n != "alive"}
        | {"alive": (0.5, 0.5)},
        score=(0.5, 2.0),
    )
    designs, prose = OfflineDesigner(0).design(_feedback_ctx("ant", ant_spec, code, recs), K)
    for d, p in zip(designs, prose, strict=True):
        assert 1.2 - 1e-6 <= d.term("progress").weight <= 2.5 + 1e-6  # drawn upwards from 1.0
        assert "strengthen the task-aligned `progress`" in p
    assert len({d.fingerprint() for d in designs}) == K


def test_code_without_design_line_is_rewritten(ant_spec):
    llm_code = (
        "def compute_reward(potentials: torch.Tensor, prev_potentials: torch.Tensor):\n"
        "    r = (potentials - prev_potentials).float()\n    return r, {'progress': r}\n"
    )
    recs = _records({"progress": (0.1, 2.0)}, score=(0.1, 2.0))
    designs, prose = OfflineDesigner(0).design(_feedback_ctx("ant", ant_spec, llm_code, recs), 3)
    assert all(d.origin == "rewrite" for d in designs)
    assert "roska-design" in prose[0]


def test_error_feedback_starts_from_scratch(ant_spec):
    code, best = _reference_code(ant_spec)
    ctx = _ctx("ant", ant_spec, round_index=2, error_feedback="TypeError: x", failed_code=code)
    designs, prose = OfflineDesigner(0).design(ctx, 4)
    assert all(d.origin == "fresh" and d.round == 2 for d in designs)
    assert all(d.fingerprint() != best.fingerprint() for d in designs)
    assert "from scratch" in prose[0]


def test_needs_context():
    with pytest.raises(ValueError, match="context"):
        OfflineDesigner().generate(DesignRequest([{"role": "user", "content": "x"}], 1))


def test_rule_helpers():
    from roska.llm.feedback import SeriesStats
    from roska.llm.offline import is_flat, score_near_zero

    assert is_flat(SeriesStats((1.0, 1.0), 1.0, 1.0, 1.0))
    assert is_flat(SeriesStats((1.0, 1.04), 1.04, 1.02, 1.0))
    assert not is_flat(SeriesStats((1.0, 1.2), 1.2, 1.1, 1.0))
    assert not is_flat(SeriesStats((math.nan,), math.nan, math.nan, math.nan))
    assert score_near_zero(SeriesStats((0.0, 0.01), 0.02, 0.01, -0.03))
    assert not score_near_zero(SeriesStats((0.0, 0.3), 0.3, 0.1, 0.0))
    assert torch.__version__  # torch is importable alongside (scripting tests rely on it)


@pytest.mark.parametrize("name", sorted(TASKS))
def test_every_term_and_transform_passes_the_pipeline(name, tasks, tmp_path):
    """Each available term with each of its transforms (a revision may draw any of them)."""
    pipeline = pytest.importorskip("roska.reward.pipeline")
    task = tasks[name]
    spec = task.reward_state_spec
    fam = family_for(spec)
    avail = fam.available(spec)
    state = dict(task.reward_state)
    state["task_score"] = torch.zeros(task.num_envs)
    texts = []
    for j in range(max(len(t.transforms) for t in avail)):
        terms = []
        for t in avail:
            tr = t.transforms[j % len(t.transforms)]
            terms.append(TermChoice(t.name, tr.name, tr.weight, tr.temperature))
        texts.append("```python\n" + render_code(Design(fam.name, name, terms), spec) + "```\n")
    _pipeline_accepts(pipeline, texts, task, state, tmp_path)
