# Two commands for a newcomer:  `make demo` (set up + run the main job)  and  `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
export LITELLM_LOCAL_MODEL_COST_MAP := True
export MUJOCO_GL ?= egl

.PHONY: demo test lint bench setup clean study

$(VENV)/.installed: pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[dev]'
	touch $@

# the tests also exercise the optional faces: SB3, MP4 video, ONNX export, the joblib and
# submitit launchers, W&B, Ray
$(VENV)/.test-installed: $(VENV)/.installed
	$(PY) -m pip install --quiet -c constraints.txt -e '.[dev,sb3,video,onnx,sweep,wandb,cluster,ray]'
	touch $@

setup: $(VENV)/.installed

demo: $(VENV)/.installed
	$(PY) -m roska.main $(ARGS)

test: $(VENV)/.test-installed
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q $(ARGS)

lint: $(VENV)/.installed
	$(VENV)/bin/ruff check .

$(VENV)/.study-installed: $(VENV)/.installed
	$(PY) -m pip install --quiet -c constraints.txt -e '.[sweep]'
	touch $@

# the CPU study (README): trains what results/cpu/ lacks, then regenerates the README's section
study: $(VENV)/.study-installed
	$(PY) -m roska.main -m +study=cpu $(ARGS)
	$(PY) -m roska.report results/cpu --out results/cpu/figures --readme README.md

$(VENV)/.bench: $(VENV)/.installed benchmarks/requirements.txt
	$(PY) -m pip install --quiet -c constraints.txt -r benchmarks/requirements.txt
	touch $@

bench: $(VENV)/.bench
	$(PY) benchmarks/env_throughput.py
	$(PY) benchmarks/ppo_throughput.py
	$(PY) benchmarks/update_threads.py
	$(PY) benchmarks/coevolution_overhead.py --scale small --override scale.rounds=2 --override scale.samples=3
	$(PY) benchmarks/checkpoint_cost.py --task humanoid

clean:
	rm -rf outputs multirun benchmarks/out
