# @package _global_
# The pre-registered CPU study (results/cpu2/PREREGISTRATION.md, committed before its first
# run): python -m roska.main -m +study=cpu2   (resumable; skips what results/cpu2/ holds)
# Needs the sweep extra (pip install -e '.[sweep]'). The grid is not a full product: the
# sweep lists every row and seed, and `design` (run name -> seeds 0..n-1) says which jobs the
# study runs; the others are skipped before they write anything. Budgets: conf/scale/cpu_*.yaml,
# as the fitness=mts study (results/cpu/); every row uses the same fitness and kept state.
defaults:
  - override /scale: cpu_${task}
  - override /fitness: smoothed
  - override /hydra/launcher: joblib

policy:
  keep: best
resume: auto
results_dir: results/cpu2
mujoco_threads: 1
torch_threads: 1
progress: false

design:
  # primary: ROSKA - Eureka on each task, 8 seeds
  ant_eureka: 8
  ant_roska: 8
  humanoid_eureka: 8
  humanoid_roska: 8
  # secondary: controls and budget-matched baselines, 5 seeds (sparse and human: HNS)
  ant_roska_frozen: 5
  ant_roska_fixed_alpha1: 5
  ant_sparse: 5
  ant_human: 5
  ant_sparse_tts: 5
  ant_human_tts: 5
  humanoid_roska_frozen: 5
  humanoid_roska_fixed_alpha1: 5
  humanoid_sparse: 5
  humanoid_human: 5
  humanoid_sparse_tts: 5
  humanoid_human_tts: 5
  # probes (exploratory), ant, 3 seeds
  ant_roska_tinit_eureka: 3
  ant_roska_bo4x: 3

# seeds vary slowest: a finished seed adds a pair to every comparison
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      seed: range(0,8)
      task: ant,humanoid
      method: eureka,roska,roska_frozen,roska_fixed1,sparse,human,sparse_tts,human_tts,roska_tinit_eureka,roska_bo4x
  sweep:
    dir: studies/cpu2
    subdir: ${task.name}_${roska_row:${method.name},${method.search},${method.alpha}}_seed${seed}
