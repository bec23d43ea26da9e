# @package _global_
# The pilot of the fitness (issue: "select on signal, not noise"): the CPU study's budgets and
# settings (study/cpu), with the fitness chosen for the default (smoothed, W = 10) and the state
# it scores kept, for eureka and roska on ant and humanoid, 3 seeds. Compared with the
# committed fitness=mts runs of results/cpu/ by the held-out test of the kept policy.
#   python -m roska.main -m +study=cpu_fitness      (resumable; skips what results/ holds)
defaults:
  - override /scale: cpu_${task}
  - override /fitness: smoothed
  - override /hydra/launcher: joblib

policy:
  keep: best
resume: auto
results_dir: results/cpu_fitness
mujoco_threads: 1
torch_threads: 1
progress: false

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      seed: 0,1,2
      task: ant,humanoid
      method: eureka,roska
  sweep:
    dir: studies/cpu_fitness
    subdir: ${task.name}_${roska_row:${method.name},${method.search},${method.alpha}}_seed${seed}
