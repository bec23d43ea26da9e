# @package _global_
# The CPU study (README, "The CPU study"): python -m roska.main -m +study=cpu
# Needs the sweep extra (pip install -e '.[sweep]'): Hydra's joblib launcher, one job per core x
# 1 thread (2 jobs on a 2-core machine). Every run has a fixed directory (studies/cpu/<task>_<method>_seed<seed>,
# a fixed-ratio row with its alpha: ant_roska_fixed_alpha1_seed0)
# that it resumes when the command is run again (resume=auto); a run whose records are already
# in results/cpu/<same name>/ is skipped; a finished run copies its small records there.
# A subset: add overrides of the sweep's keys, e.g. task=ant seed=0 method=eureka,roska.
# On SLURM: add hydra/launcher=submitit_slurm (the cluster extra); candidates on Ray:
# executor.kind=ray (the ray extra).
defaults:
  - override /scale: cpu_${task}
  - override /fitness: mts
  - override /hydra/launcher: joblib

# the study's runs predate the fitness option: the paper's MTS decides, the end state is kept
policy:
  keep: last
resume: auto
results_dir: results/cpu
mujoco_threads: 1
torch_threads: 1
progress: false

# the joblib launcher's own default n_jobs=-1 runs one job per core (2 on 2 cores); it is not
# set here so that another launcher (submitit's has no n_jobs) can replace joblib
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      seed: 0,1,2
      task: ant,humanoid
      method: sparse,human,eureka,roska,roska_frozen,sparse_seq,human_seq,sparse_tts,human_tts
  sweep:
    dir: studies/cpu
    # <task>_<method row>_seed<seed>; a fixed search's row adds its alpha (roska_fixed_alpha1)
    subdir: ${task.name}_${roska_row:${method.name},${method.search},${method.alpha}}_seed${seed}
