# Two commands for a newcomer:  `make demo` (set up + run the main job)  and  `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
export LITELLM_LOCAL_MODEL_COST_MAP := True
export MUJOCO_GL ?= egl

.PHONY: demo test test-all docs lint bench setup clean study

$(VENV)/.installed: pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[dev]'
	touch $@

# the tests also exercise the optional faces: SB3, MP4 video, ONNX export, the joblib and
# submitit launchers, W&B, Ray
$(VENV)/.test-installed: $(VENV)/.installed
	$(PY) -m pip install --quiet -c constraints.txt -e '.[dev,sb3,video,onnx,sweep,wandb,cluster,ray]'
	touch $@

$(VENV)/.docs-installed: $(VENV)/.installed
	$(PY) -m pip install --quiet -c constraints.txt -e '.[docs]'
	touch $@

# the docs site, strictly (a broken link or an unreadable docstring fails), into site/
docs: $(VENV)/.docs-installed
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet

setup: $(VENV)/.installed

demo: $(VENV)/.installed
	$(PY) -m roska.main $(ARGS)

# the fast tier (pytest's default markers in pyproject.toml): a few minutes
test: $(VENV)/.test-installed
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q $(ARGS)

# every tier but `slow`: end-to-end runs, processes, cluster executors (what CI runs)
test-all: $(VENV)/.test-installed
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q -m "not slow" $(ARGS)

# ruff on the tree, mypy on roska/ (its strictness: [tool.mypy] in pyproject.toml); CI runs it
lint: $(VENV)/.installed
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy

$(VENV)/.study-installed: $(VENV)/.installed
	$(PY) -m pip install --quiet -c constraints.txt -e '.[sweep]'
	touch $@

# a CPU study (README): trains what results/$(STUDY)/ lacks, then regenerates its page's
# section. STUDY=cpu2 (default): the pre-registered study (docs/study-cpu2.md); STUDY=cpu: the
# first edition, fitness=mts (docs/study.md)
STUDY ?= cpu2
STUDY_PAGE = $(if $(filter cpu,$(STUDY)),docs/study.md,docs/study-$(STUDY).md)
study: $(VENV)/.study-installed
	$(PY) -m roska.main -m +study=$(STUDY) $(ARGS)
	$(PY) -m roska.report results/$(STUDY) --out docs/results/$(STUDY)/figures --readme $(STUDY_PAGE)

$(VENV)/.bench: $(VENV)/.installed benchmarks/requirements.txt
	$(PY) -m pip install --quiet -c constraints.txt -r benchmarks/requirements.txt
	touch $@

bench: $(VENV)/.bench
	$(PY) benchmarks/env_throughput.py
	$(PY) benchmarks/ppo_throughput.py
	$(PY) benchmarks/train_config_throughput.py
	$(PY) benchmarks/collection_breakdown.py
	$(PY) benchmarks/update_threads.py
	$(PY) benchmarks/coevolution_overhead.py --scale small --override scale.rounds=2 --override scale.samples=3
	$(PY) benchmarks/checkpoint_cost.py --task humanoid

clean:
	rm -rf outputs multirun benchmarks/out site
