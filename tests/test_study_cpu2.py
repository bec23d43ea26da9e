"""The pre-registered study's grid (conf/study/cpu2.yaml) and the ``design`` that cuts it."""

import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from roska.config import Config, ConfigError, register_configs, to_dataclass

ROOT = Path(__file__).resolve().parents[1]
register_configs()


def _compose(*overrides, hydra=False):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name="config", overrides=["+study=cpu2", *overrides],
                       return_hydra_config=hydra)


def _jobs():
    """Every job of the sweep as (config, seeds listed), one config per task x method."""
    params = _compose(hydra=True).hydra.sweeper.params
    assert params.seed == "range(0,8)"
    for task in params.task.split(","):
        for method in params.method.split(","):
            yield to_dataclass(_compose(f"task={task}", f"method={method}")), range(8)


def test_the_design_holds_the_registered_grid_and_every_entry_is_a_job_of_the_sweep():
    runs: dict[str, list[int]] = {}
    for cfg, seeds in _jobs():
        for seed in seeds:
            cfg.seed = seed
            if cfg.outside_design() is None:
                runs.setdefault(cfg.design_name(), []).append(seed)
    design = to_dataclass(_compose()).design
    # no entry of the design names a job the sweep lacks (a typo would run nothing)
    assert runs.keys() == design.keys()
    assert {k: len(v) for k, v in runs.items()} == design
    eight = [f"{t}_{m}" for t in ("ant", "humanoid") for m in ("eureka", "roska")]
    assert all(runs[k] == list(range(8)) for k in eight)
    probes = ["ant_roska_tinit_eureka", "ant_roska_bo4x"]
    five = [k for k in runs if k not in eight + probes]
    assert len(five) == 12 and all(runs[k] == list(range(5)) for k in five)
    assert all(runs[k] == [0, 1, 2] for k in probes)
    assert sum(design.values()) == 32 + 60 + 6


def test_every_row_of_the_grid_uses_the_same_fitness_kept_state_and_its_tasks_budgets():
    for cfg, _ in _jobs():
        assert cfg.fitness.name == "smoothed" and cfg.policy.keep == "best"
        assert cfg.scale.name == "cpu" and cfg.results_dir == "results/cpu2"
        t_eureka = {"ant": 300, "humanoid": 150}[cfg.task.name]
        assert cfg.scale.epochs_eureka == t_eureka


def test_the_probes_change_one_budget_of_roskas_row_each():
    roska = to_dataclass(_compose("method=roska"))
    tinit = to_dataclass(_compose("method=roska_tinit_eureka"))
    bo4x = to_dataclass(_compose("method=roska_bo4x"))
    fixed1 = to_dataclass(_compose("method=roska_fixed1"))
    assert tinit.scale.budget(tinit.method.first) == 300 == roska.scale.epochs_eureka
    assert roska.scale.budget(roska.method.first) == 50
    assert bo4x.scale.budget(bo4x.method.search_epochs) == 80
    assert roska.scale.budget(roska.method.search_epochs) == 20
    assert (fixed1.method.name, fixed1.method.search, fixed1.method.alpha) == (
        "roska_fixed", "fixed", 1.0)
    assert fixed1.design_name() == "ant_roska_fixed_alpha1"
    # apart from the budget changed, each probe is roska's row
    for probe, key in ((tinit, "first"), (bo4x, "search_epochs")):
        a, b = vars(probe.method).copy(), vars(roska.method).copy()
        for d in (a, b):
            for k in ("name", "description", key):
                d.pop(k)
        assert a == b


@pytest.mark.parametrize("seed, design, why", [
    (0, {}, None),
    (4, {"ant_roska": 5}, None),
    (5, {"ant_roska": 5}, "ant_roska has seeds 0-4 in the study's design, not 5"),
    (0, {"ant_eureka": 8}, "ant_roska is not in the study's design"),
])
def test_outside_design_names_why_a_job_is_skipped(seed, design, why):
    cfg = Config(seed=seed, design=design)
    cfg.task.name, cfg.method.name = "ant", "roska"
    assert cfg.outside_design() == why


@pytest.mark.parametrize("design, key", [({"ant_roska": 0}, "design.ant_roska"),
                                         ({" ": 3}, "design")])
def test_a_bad_design_fails_at_start_up_naming_its_key(design, key):
    cfg = Config(design=design)
    with pytest.raises(ConfigError, match=key):
        cfg.validate()


def test_every_registered_comparison_names_the_label_a_run_of_the_grid_gets():
    # a misspelt name would find no runs and count in its family as p = 1, silently
    from roska.metrics import method_label
    from roska.report.prereg import Preregistration

    prereg = Preregistration.load(ROOT / "results/cpu2/preregistration.json")
    labels = {(cfg.task.name, method_label(cfg.method)) for cfg, _ in _jobs()
              if cfg.outside_design() is None}
    for family in prereg.families:
        for c in family.comparisons:
            assert {(c.task, c.a), (c.task, c.b)} <= labels, c
    assert prereg.endpoint == "held-out evaluation" and prereg.alpha == 0.05
    assert [len(f.comparisons) for f in prereg.families] == [2, 8]


@pytest.mark.e2e
def test_the_study_pages_results_section_says_what_results_cpu2_holds():
    """The committed records and the page's generated section agree (regenerate with
    ``python -m roska.report results/cpu2 --out docs/results/cpu2/figures --readme
    docs/study-cpu2.md``)."""
    p = subprocess.run(
        [sys.executable, "-m", "roska.report", "results/cpu2", "--out",
         "docs/results/cpu2/figures", "--check", "docs/study-cpu2.md"],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, (p.stdout + p.stderr)[-4000:]
