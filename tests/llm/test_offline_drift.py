"""Tests of the offline designer as a stand-in for an LLM: re-asks give new samples, first
designs are drawn, revisions move as GPT-4o's do (``llm.drift``), one designer for every method."""

import dataclasses
import json
import math
from pathlib import Path

import pytest
from llm_helpers import extract_python

from roska.config import LLMConfig
from roska.llm.base import DesignContext, DesignRequest, LLMConfigError
from roska.llm.factory import make_designer
from roska.llm.feedback import summarize
from roska.llm.offline import (
    ANCHORS,
    DEFAULT_DRIFT,
    DRIFT_LEVELS,
    LOCOMOTION,
    RULES,
    Design,
    OfflineDesigner,
    TermChoice,
    apply_rules,
    parse_design,
    profile_for,
    render_code,
    resolve_drift,
)
from roska.llm.prompts import design_request

K = 6
CONF = Path(__file__).resolve().parents[2] / "conf"

#: a best ant design with 9 constants in 6 terms
BEST = Design(
    "locomotion",
    "ant",
    [
        TermChoice("progress", "tanh", 2.0, 3.0),
        TermChoice("heading", "exp", 0.5, 0.3),
        TermChoice("upright", "exp", 0.2, 0.2),
        TermChoice("alive", "linear", 0.5),
        TermChoice("energy", "linear", 0.05),
        TermChoice("action_cost", "linear", 0.02),
    ],
)
#: term series of a healthy policy: every term varies, none dominates (no rule fires)
HEALTHY = {
    "progress": (0.1, 1.0),
    "heading": (0.2, 0.45),
    "upright": (0.1, 0.18),
    "alive": (0.5, 0.5),
    "energy": (-0.3, -0.2),
    "action_cost": (-0.05, -0.1),
}


def _feedback(series=HEALTHY, score=(0.1, 2.0), n=20):
    recs = []
    for i in range(n):
        f = i / (n - 1)
        recs.append(
            {
                "epoch": i,
                "task_score": score[0] + (score[1] - score[0]) * f,
                "episode_length": 200.0,
                "terms": {k: a + (b - a) * f for k, (a, b) in series.items()},
            }
        )
    return summarize(recs)


@pytest.fixture(scope="module")
def ant_spec(tasks):
    return tasks["ant"].reward_state_spec


def _revision_ctx(spec, round_index, best=BEST):
    return DesignContext(
        "ant",
        "run forward",
        spec,
        round_index=round_index,
        best_code=render_code(best, spec),
        feedback=_feedback(),
    )


def _request(ctx, seed, n=K):
    return DesignRequest([{"role": "user", "content": "design"}], n, seed=seed, context=ctx)


def _fingerprints(replies):
    return [parse_design(extract_python(r.text)).fingerprint() for r in replies]


def _diff(best, d):
    """(terms added, terms dropped, factors of the re-tuned constants of the kept terms)."""
    old, new = {c.name: c for c in best.terms}, {c.name: c for c in d.terms}
    factors = []
    for name in old.keys() & new.keys():
        a, b = old[name], new[name]
        if a.transform != b.transform:  # a transform switch is no re-tuning
            continue
        for attr in ("weight", "temperature"):
            x, y = getattr(a, attr), getattr(b, attr)
            if x is not None and x != y:
                factors.append(y / x)
    return len(new.keys() - old.keys()), len(old.keys() - new.keys()), factors


def _revisions(spec, drift, rounds, seeds=range(40)):
    designer = OfflineDesigner(0, drift=drift)
    out = []
    for r in rounds:
        ctx = _revision_ctx(spec, r)
        for s in seeds:
            out += designer.design(ctx, K, s)[0]
    return out


# -- re-asks ----------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["initial", "revision"])
def test_reasks_give_new_samples(kind, tasks, ant_spec):
    """Three asks of the same prompt (seeds as the orchestrator gives them): 3K designs."""
    if kind == "initial":
        requests = [design_request(tasks["ant"], K, seed=s) for s in (11, 12, 13)]
    else:
        requests = [_request(_revision_ctx(ant_spec, 1), s) for s in (11, 12, 13)]
    assert len({json.dumps(r.messages) for r in requests}) == 1  # same prompt
    designer = OfflineDesigner(0)
    prints = [fp for req in requests for fp in _fingerprints(designer.generate(req))]
    assert len(set(prints)) == 3 * K
    if kind == "revision":
        assert BEST.fingerprint() not in prints
    assert designer.seen == set(prints)


def test_same_request_and_seed_on_a_fresh_designer_gives_the_same_replies(ant_spec):
    req = _request(_revision_ctx(ant_spec, 2), seed=7)
    a = [r.text for r in OfflineDesigner(5).generate(req)]
    b = [r.text for r in OfflineDesigner(5).generate(req)]
    assert a == b
    # the same designer asked again does not repeat itself
    designer = OfflineDesigner(5)
    first = designer.generate(req)
    again = designer.generate(req)
    assert [r.text for r in first] == a
    assert not set(_fingerprints(first)) & set(_fingerprints(again))


def test_designs_stored_in_the_run_dir_count_as_written(tmp_path, tasks):
    """A resumed run re-reads its stored replies; a new ask must still bring new designs."""
    req = design_request(tasks["ant"], K, seed=3)
    stored = OfflineDesigner(0).generate(req)
    ask = tmp_path / "rounds" / "b00" / "ask0"
    ask.mkdir(parents=True)
    (ask / "replies.json").write_text(json.dumps([r.to_dict() for r in stored], indent=1))
    (tmp_path / "rounds" / "b01" / "ask0").mkdir(parents=True)
    (tmp_path / "rounds" / "b01" / "ask0" / "replies.json").write_text("{not json")  # ignored
    resumed = make_designer(LLMConfig(), tmp_path, seed=0)
    assert resumed.seen == set(_fingerprints(stored))
    again = resumed.generate(req)
    assert not set(_fingerprints(again)) & set(_fingerprints(stored))
    assert len(set(_fingerprints(again))) == K


# -- first designs ----------------------------------------------------------------------------
def test_first_designs_are_drawn_from_the_library(tasks):
    firsts, sizes = set(), set()
    for seed in range(20):
        replies = OfflineDesigner(0).generate(design_request(tasks["humanoid"], K, seed=seed))
        designs = [parse_design(r.text) for r in replies]
        assert [d.sample for d in designs] == list(range(K))
        assert {d.origin for d in designs} == {"fresh"}
        assert len({d.fingerprint() for d in designs}) == K  # sample k differs by k
        assert all(
            any(c.name in ("progress", "forward_velocity") for c in d.terms) for d in designs
        )
        firsts.add(designs[0].fingerprint())
        sizes |= {len(d.terms) for d in designs}
    assert len(firsts) == 20  # no fixed sample 0: it is drawn by the request seed
    assert {2, 3, 4, 5} <= sizes


# -- revisions at the calibrated drift -------------------------------------------------------
def test_default_revisions_move_as_gpt4o_revisions(ant_spec):
    early = _revisions(ant_spec, DEFAULT_DRIFT, rounds=(1, 2))
    late = _revisions(ant_spec, DEFAULT_DRIFT, rounds=(3, 4, 5))
    stats = {}
    for name, designs in (("early", early), ("late", late)):
        assert {d.origin for d in designs} == {"refine"}
        diffs = [_diff(BEST, d) for d in designs]
        adds = [a for a, _, _ in diffs]
        assert set(adds) <= {0, 1, 2}
        assert sum(dr > 0 for _, dr, _ in diffs) <= 0.10 * len(diffs)  # drops are rare
        assert all(dr <= 1 for _, dr, _ in diffs)
        for _, _, factors in diffs:
            assert 2 <= len(factors) <= 5
            for f in factors:
                assert 0.5 * (1 - 1e-3) <= f <= 2.5 * (1 + 1e-3)
                assert abs(math.log(f)) >= math.log(1.2) - 1e-3  # a real change
        stats[name] = sum(adds) / len(adds)
    assert 0.7 <= stats["early"] <= 1.2  # about one term per revision in rounds 0-1
    assert stats["late"] <= 0.35  # seldom later
    assert stats["early"] > stats["late"] + 0.4


def test_full_rewrite_drift_departs_further(ant_spec):
    def departure(designs):
        """Mean Jaccard distances to BEST: of the term names, of the (term, constants) entries."""
        names, entries = [], []
        for d in designs:
            a, b = set(BEST.names), set(d.names)
            names.append(1 - len(a & b) / len(a | b))
            a, b = set(BEST.fingerprint()), set(d.fingerprint())
            entries.append(1 - len(a & b) / len(a | b))
        return sum(names) / len(names), sum(entries) / len(entries)

    seeds = range(10)
    calm = departure(_revisions(ant_spec, DEFAULT_DRIFT, (1, 3), seeds))
    wild = _revisions(ant_spec, 1.0, (1, 3), seeds)
    assert {d.origin for d in wild} == {"rewrite"}
    full = departure(wild)
    assert full[0] > calm[0] + 0.25 and full[1] > calm[1] + 0.2
    conservative = _revisions(ant_spec, 0.0, (1, 3), seeds)
    for d in conservative:  # drift 0: no term added or dropped, one or two constants re-tuned
        added, dropped, factors = _diff(BEST, d)
        assert added == dropped == 0 and 1 <= len(factors) <= 2
    assert departure(conservative)[1] < calm[1]


def test_rules_still_react_to_the_records(ant_spec):
    """The drift draw leaves the rules' fixes alone: a dominant term is rescaled in every sample."""
    series = dict(HEALTHY, energy=(-40.0, -60.0))
    ctx = DesignContext(
        "ant",
        "run forward",
        ant_spec,
        round_index=1,
        best_code=render_code(BEST, ant_spec),
        feedback=_feedback(series),
    )
    rev = apply_rules(LOCOMOTION, BEST, ctx.feedback)
    assert rev.locked == {"energy"} and not rev.rewrite
    for d in OfflineDesigner(0).design(ctx, K, 1)[0]:
        assert d.term("energy").weight == pytest.approx(0.05 * 0.05)
    assert [r.name for r in RULES] == [
        "near_zero_task_score",
        "flat_terms",
        "dominant_term",
        "kept_terms",
    ]
    untouched = apply_rules(LOCOMOTION, BEST, ctx.feedback, rules=())
    assert untouched.design == BEST and not untouched.notes


# -- the setting ------------------------------------------------------------------------------
def _flat(profile):
    return [x for v in dataclasses.astuple(profile) for x in (v if isinstance(v, tuple) else (v,))]


def test_drift_levels_profiles_and_validation(tmp_path):
    assert resolve_drift("gpt4o") == DEFAULT_DRIFT == LLMConfig().drift == 0.3
    assert resolve_drift("conservative") == 0.0 and resolve_drift("rewrite") == 1.0
    assert resolve_drift(0.7) == 0.7 and resolve_drift("0.5") == 0.5
    for bad in (-0.1, 1.5, "wild", math.nan):
        with pytest.raises(ValueError, match="llm.drift"):
            resolve_drift(bad)
    assert [x for x, _ in ANCHORS] == sorted(DRIFT_LEVELS.values())
    for x, p in ANCHORS:  # the anchors themselves, up to float rounding
        assert _flat(profile_for(x)) == pytest.approx(_flat(p))
    mid = profile_for(0.65)
    assert 0.0 < mid.p_rewrite < 1.0 and ANCHORS[1][1].p_drop < mid.p_drop < ANCHORS[2][1].p_drop
    d = make_designer(LLMConfig(drift=1.0), tmp_path, seed=2)
    assert d.drift == 1.0 and d.run_dir == tmp_path and d.seed == 2
    with pytest.raises(LLMConfigError, match="llm.drift"):
        make_designer(LLMConfig(drift=2.0), None)


def test_the_same_designer_for_every_method(tasks):
    from hydra import compose, initialize_config_dir

    from roska.config import register_configs, to_dataclass

    register_configs()
    texts = {}
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        for method in ("eureka", "roska"):
            cfg = to_dataclass(compose(config_name="config", overrides=[f"method={method}"]))
            designer = make_designer(cfg.llm, None, seed=cfg.seed)
            req = design_request(tasks["ant"], K, seed=4)
            texts[method] = [r.text for r in designer.generate(req)]
    assert texts["eureka"] == texts["roska"]
